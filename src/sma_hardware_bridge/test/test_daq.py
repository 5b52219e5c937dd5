"""The nidaqmx back end against a stand-in for the nidaqmx package (no card, no NI driver here):
the scans become sample frames on the card's clock, commands reach the analog output, timeouts
are no sample, and without the package selecting it is one clear error."""

import dataclasses
import subprocess
import sys
import types
import typing

import pytest

from sma_beam_model.errors import ConfigError
from sma_hardware_bridge.calibration import Calibration, Linear
from sma_hardware_bridge.devices.base import DeviceError
from sma_hardware_bridge.devices.daq import SAMPLES_NOT_YET_AVAILABLE, DaqChannels, DaqDevice
from sma_hardware_bridge.options import BridgeOptions, make_device
from sma_hardware_bridge.session import BridgeSession, RigSession

TS = 0.001


class DaqError(Exception):
    def __init__(self, message, error_code):
        super().__init__(message)
        self.error_code = error_code


class Channels(list):
    def add_ai_voltage_chan(self, name, min_val, max_val):
        self.append((name, min_val, max_val))

    add_ao_voltage_chan = add_ai_voltage_chan


class FakeTask:
    """What the back end uses of nidaqmx.Task; `scans` is the card's input buffer (per scan, the
    channels' volts), or an exception to raise on the next read."""

    tasks: typing.ClassVar[list["FakeTask"]] = []

    def __init__(self):
        self.ai_channels, self.ao_channels = Channels(), Channels()
        self.timing = types.SimpleNamespace(cfg_samp_clk_timing=self._timing)
        self.in_stream = types.SimpleNamespace(avail_samp_per_chan=0)
        self.scans: list = []
        self.written: list[float] = []
        self.rate = None
        self.started = self.closed = False
        FakeTask.tasks.append(self)

    def _timing(self, rate, sample_mode, samps_per_chan):
        self.rate, self.mode = rate, sample_mode

    def start(self):
        self.started = True

    def read(self, number_of_samples_per_channel, timeout):
        if isinstance(self.scans, Exception):
            error, self.scans = self.scans, []
            raise error
        if not self.scans:
            raise DaqError("Some or all of the samples requested have not yet been acquired.",
                           SAMPLES_NOT_YET_AVAILABLE)
        taken, self.scans = self.scans[:number_of_samples_per_channel], self.scans[number_of_samples_per_channel:]
        self.in_stream.avail_samp_per_chan = len(self.scans)
        return [list(channel) for channel in zip(*taken, strict=True)]  # per channel, as nidaqmx returns

    def write(self, value):
        self.written.append(value)

    def close(self):
        self.closed = True


class FakeWatchdogTask:
    """What the back end uses of nidaqmx.system.watchdog.WatchdogTask: a log of what was done to it."""

    tasks: typing.ClassVar[list["FakeWatchdogTask"]] = []

    def __init__(self, device_name, timeout):
        self.device, self.timeout = device_name, timeout
        self.log: list = []
        FakeWatchdogTask.tasks.append(self)

    def cfg_watchdog_ao_expir_states(self, states):
        self.log.append(("expiration states", [(s.physical_channel, s.expiration_state, s.output_type)
                                               for s in states]))

    def start(self):
        self.log.append("start")

    def clear_expiration(self):
        self.log.append("clear expiration")

    def reset_timer(self):
        self.log.append("reset")

    def close(self):
        self.log.append("close")


@pytest.fixture
def fake_nidaqmx(monkeypatch):
    FakeTask.tasks, FakeWatchdogTask.tasks = [], []
    package = types.ModuleType("nidaqmx")
    package.Task = FakeTask
    constants = types.ModuleType("nidaqmx.constants")
    constants.AcquisitionType = types.SimpleNamespace(CONTINUOUS="continuous")
    constants.WatchdogAOExpirState = types.SimpleNamespace(VOLTAGE="voltage")
    errors = types.ModuleType("nidaqmx.errors")
    errors.DaqError = DaqError
    watchdog = types.ModuleType("nidaqmx.system.watchdog")
    watchdog.WatchdogTask = FakeWatchdogTask
    watchdog.AOExpirationState = lambda physical_channel, expiration_state, output_type: types.SimpleNamespace(
        physical_channel=physical_channel, expiration_state=expiration_state, output_type=output_type)
    for name, module in (("nidaqmx", package), ("nidaqmx.constants", constants), ("nidaqmx.errors", errors),
                         ("nidaqmx.system", types.ModuleType("nidaqmx.system")), ("nidaqmx.system.watchdog", watchdog)):
        monkeypatch.setitem(sys.modules, name, module)
    return FakeTask


def channels(temperature="Dev1/ai3", power=""):
    return DaqChannels("Dev1/ai0", "Dev1/ai1", "Dev1/ai2", temperature, power, "Dev1/ao0", 5.0)


KEY = bytes(32)


def opened(fake, **names):
    """A card with a session open, as the bridge opens it."""
    device = DaqDevice(channels(**names), TS, RigSession(KEY, 3 * TS, 5.0), 3 * TS)
    device.open()
    inputs, output = fake.tasks
    device.send(BRIDGE.hello())
    assert BRIDGE.open(device.receive(0.01)) is None and BRIDGE.established
    return device, inputs, output


BRIDGE = BridgeSession(KEY, 3 * TS)


def test_the_inputs_are_sampled_on_the_cards_clock_and_the_output_starts_at_zero(fake_nidaqmx):
    _device, inputs, output = opened(fake_nidaqmx)
    assert [name for name, _low, _high in inputs.ai_channels] == ["Dev1/ai0", "Dev1/ai1", "Dev1/ai2", "Dev1/ai3"]
    assert inputs.rate == pytest.approx(1000.0) and inputs.mode == "continuous" and inputs.started
    assert output.ao_channels == [("Dev1/ao0", -5.0, 5.0)] and output.written == [0.0]


def test_each_scan_is_a_sample_frame_numbered_and_timed_by_the_card(fake_nidaqmx):
    device, inputs, _output = opened(fake_nidaqmx)
    inputs.scans = [(1.0, 2.0, 0.5, 5.1), (1.5, 2.5, 0.6, 5.2), (2.0, 3.0, 0.7, 5.3)]
    inputs.in_stream.avail_samp_per_chan = 3  # a host that fell behind reads them all, in order
    frames = [BRIDGE.open(device.receive(0.01)) for _ in range(3)]
    assert [f.sequence for f in frames] == [0, 1, 2]
    assert [f.device_time_ns for f in frames] == [0, 1_000_000, 2_000_000]
    assert (frames[1].laser_v, frames[1].voltage_monitor_v, frames[1].current_monitor_v) == (1.5, 2.5, 0.6)
    assert frames[2].temperature_v == 5.3 and frames[2].power_v is None


def test_the_optional_channels_follow_the_names_given(fake_nidaqmx):
    device, inputs, _output = opened(fake_nidaqmx, temperature="", power="Dev1/ai4")
    assert [name for name, _low, _high in inputs.ai_channels][-1] == "Dev1/ai4"
    inputs.scans = [(1.0, 2.0, 0.5, 0.9)]
    frame = BRIDGE.open(device.receive(0.01))
    assert frame.temperature_v is None and frame.power_v == 0.9


def test_a_read_timeout_is_no_sample_and_another_daq_error_is_a_link_error(fake_nidaqmx):
    device, inputs, _output = opened(fake_nidaqmx)
    assert device.receive(0.01) is None and device.link_errors == 0
    inputs.scans = DaqError("overflow", -200279)
    assert device.receive(0.01) is None and device.link_errors == 1


def test_a_command_is_written_to_the_analog_output_and_close_releases_both_tasks(fake_nidaqmx):
    device, inputs, output = opened(fake_nidaqmx)
    device.send(BRIDGE.seal(0, 2.5))
    device.send(BRIDGE.seal(0, 99.0))  # beyond the card's range: clamped
    assert output.written == [0.0, 2.5, 5.0]
    device.close()
    assert inputs.closed and output.closed


def test_the_cards_own_watchdog_gives_zero_volts_unless_each_applied_command_resets_it(fake_nidaqmx):
    """A dead host stops the resets: the card, not the bridge's process, then sets 0 V at the output."""
    device, _inputs, _output = opened(fake_nidaqmx)
    (watchdog,) = FakeWatchdogTask.tasks
    assert (watchdog.device, watchdog.timeout) == ("Dev1", pytest.approx(3 * TS))
    assert watchdog.log == [("expiration states", [("Dev1/ao0", 0.0, "voltage")]), "start", "clear expiration"]
    genuine = BRIDGE.seal(0, 2.5)
    device.send(genuine)
    device.send(genuine)  # replayed: never applied, so no reset
    device.send(BRIDGE.seal(0, 1.0))
    assert watchdog.log[3:] == ["reset", "reset"]
    device.close()
    assert watchdog.log[-1] == "close"


def test_a_card_that_cannot_be_set_up_is_one_clear_error(fake_nidaqmx, monkeypatch):
    def refuse(self, name, min_val, max_val):
        raise DaqError(f"Device identifier is invalid: {name}", -200220)

    monkeypatch.setattr(Channels, "add_ai_voltage_chan", refuse)
    with pytest.raises(DeviceError, match=r"nidaqmx: cannot set up Dev1/ai0.*Device identifier is invalid"):
        DaqDevice(channels(), TS, RigSession(KEY, 3 * TS, 5.0), 3 * TS).open()


def calibration(temperature=True, power=False):
    unit = Linear(1.0, 0.0)
    return Calibration(unit, unit, unit, unit if temperature else None, unit if power else None, 2.0, 5.0, KEY)


def test_without_the_nidaqmx_package_choosing_it_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "nidaqmx", None)  # as if not installed
    options = BridgeOptions(device="nidaqmx", daq_temperature_channel="Dev1/ai3")
    with pytest.raises(DeviceError, match="the nidaqmx package is not installed"):
        make_device(options, calibration()).open()


def test_the_daq_channels_must_match_the_calibration_naming_the_field():
    BridgeOptions(device="nidaqmx", daq_temperature_channel="Dev1/ai3").check_against(calibration())
    with pytest.raises(ConfigError, match="daq_temperature_channel: empty, but the calibration has a temperature"):
        BridgeOptions(device="nidaqmx").check_against(calibration())
    with pytest.raises(ConfigError, match="daq_power_channel: Dev1/ai4, but the calibration has no power entry"):
        BridgeOptions(device="nidaqmx", daq_temperature_channel="Dev1/ai3",
                      daq_power_channel="Dev1/ai4").check_against(calibration())
    BridgeOptions(device="udp").check_against(calibration(temperature=False))  # only a DAQ names channels
    with pytest.raises(ConfigError, match="key_file"):  # and a link to a rig needs a key
        BridgeOptions(device="udp").check_against(dataclasses.replace(calibration(), key=None))


def test_nothing_but_the_nidaqmx_back_end_imports_nidaqmx():
    code = ("import sys, sma_hardware_bridge.hardware_bridge_node, sma_hardware_bridge.virtual_rig, "
            "sma_hardware_bridge.devices.daq; assert 'nidaqmx' not in sys.modules, 'imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
