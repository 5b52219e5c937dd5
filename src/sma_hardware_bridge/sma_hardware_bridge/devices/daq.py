"""The `nidaqmx` back end: an NI DAQ card read and written through NI-DAQmx (the `nidaqmx` package
and NI's driver; imported only when this back end is opened).

The analog inputs (laser sensor, amplifier voltage and current monitors, and the optional
temperature and power channels) are sampled on the card's own clock at the bridge's period, as
the paper's rig sampled them; each scan becomes a sample frame (sequence = scan index, device time
= scan index x period), so the bridge treats the card exactly as it treats a UDP or serial rig.
A host that falls behind reads the scans that queued up in order; the bridge drops the stale ones.
The analog output is written on demand with each command (the amplifier input, held by the DAC).
The card speaks protocol 2 through a `RigSession` in this process, so the bridge treats it as it
treats any rig. That session's watchdog runs only when the bridge reads or writes, so it is no
protection against a dead host: the card's own watchdog timer is, and it is armed at `open` with
the rig's watchdog timeout. Each command the session applies resets it; when none comes in time
(the bridge's process died, stalled or lost the session) the card itself sets the analog output
to 0 V, and holds it there until the next `open` clears the expiration.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sma_hardware_bridge.protocol import SampleFrame
from sma_hardware_bridge.session import RigSession

from .base import DeviceError

if TYPE_CHECKING:
    from sma_hardware_bridge.calibration import Calibration
    from sma_hardware_bridge.options import BridgeOptions

BUFFER_SCANS = 10_000  # the card's input buffer: seconds of scans at 1 kHz
ADC_RANGE_V = 10.0
SAMPLES_NOT_YET_AVAILABLE = -200284  # DAQmx error: the read timed out before a scan came


@dataclass(frozen=True)
class DaqChannels:
    laser: str
    voltage_monitor: str
    current_monitor: str
    temperature: str  # empty: the rig has no temperature channel
    power: str  # empty: no power transducer
    output: str
    output_range_v: float


class DaqDevice:
    def __init__(self, channels: DaqChannels, sample_time_s: float, rig: RigSession, watchdog_s: float) -> None:
        self._channels, self._period_s, self._rig, self._watchdog_s = channels, sample_time_s, rig, watchdog_s
        self._inputs: Any = None
        self._output: Any = None
        self._watchdog: Any = None  # the card's watchdog timer task
        self._scans = 0
        self._frames: deque[bytes] = deque()
        self._timeout_code = SAMPLES_NOT_YET_AVAILABLE
        self._daq_error: type[Exception] = Exception
        self.link_errors = 0  # reads that failed with another DAQmx error than a timeout

    def open(self) -> None:
        try:
            import nidaqmx
            from nidaqmx.constants import AcquisitionType, WatchdogAOExpirState
            from nidaqmx.errors import DaqError
            from nidaqmx.system.watchdog import AOExpirationState, WatchdogTask
        except ImportError:
            raise DeviceError("nidaqmx: the nidaqmx package is not installed (pip install nidaqmx; it needs "
                              "NI's NI-DAQmx driver)") from None
        self._daq_error = DaqError
        c = self._channels
        names = [c.laser, c.voltage_monitor, c.current_monitor] + [n for n in (c.temperature, c.power) if n]
        try:
            self._inputs = nidaqmx.Task()
            for name in names:
                self._inputs.ai_channels.add_ai_voltage_chan(name, min_val=-ADC_RANGE_V, max_val=ADC_RANGE_V)
            self._inputs.timing.cfg_samp_clk_timing(1.0 / self._period_s, sample_mode=AcquisitionType.CONTINUOUS,
                                                    samps_per_chan=BUFFER_SCANS)
            self._output = nidaqmx.Task()
            self._output.ao_channels.add_ao_voltage_chan(c.output, min_val=-c.output_range_v,
                                                         max_val=c.output_range_v)
            self._output.write(0.0)
            # The card's own watchdog: 0 V at the output when no command resets it in time.
            self._watchdog = WatchdogTask(c.output.split("/")[0], timeout=self._watchdog_s)
            self._watchdog.cfg_watchdog_ao_expir_states([AOExpirationState(
                physical_channel=c.output, expiration_state=0.0, output_type=WatchdogAOExpirState.VOLTAGE)])
            self._watchdog.start()
            self._watchdog.clear_expiration()  # an expiry of an earlier process: this one writes again
            self._inputs.start()
        except DaqError as error:
            self.close()
            raise DeviceError(f"nidaqmx: cannot set up {', '.join(names)} -> {c.output}: {error}") from None
        self._scans = 0

    def close(self) -> None:
        for task in (self._inputs, self._output, self._watchdog):
            if task is not None:
                task.close()
        self._inputs = self._output = self._watchdog = None

    def receive(self, timeout_s: float) -> bytes | None:
        assert self._inputs is not None, "receive on a closed device"
        if not self._frames:
            try:
                scans = self._inputs.read(number_of_samples_per_channel=max(1, self._available()), timeout=timeout_s)
            except self._daq_error as error:
                if getattr(error, "error_code", None) != self._timeout_code:
                    self.link_errors += 1
                return None
            for values in zip(*scans, strict=True):  # per channel -> per scan
                frame = self._frame(values)
                if frame is not None:
                    self._frames.append(frame)
            if not self._frames:
                return None
        return self._frames.popleft()

    def _available(self) -> int:
        return int(self._inputs.in_stream.avail_samp_per_chan)

    def _frame(self, values: tuple[float, ...]) -> bytes | None:
        laser, voltage, current, *optional = values
        temperature = optional.pop(0) if self._channels.temperature else None
        power = optional.pop(0) if self._channels.power else None
        frame = SampleFrame(self._scans, round(self._scans * self._period_s * 1e9), laser, voltage, current,
                            temperature, power)
        self._scans += 1
        return self._rig.seal_sample(frame, time.monotonic())

    def send(self, frame: bytes) -> None:
        assert self._output is not None, "send on a closed device"
        now_s = time.monotonic()
        ack, command = self._rig.take(frame, now_s)
        if ack is not None:
            self._frames.append(ack)
        if command is not None:
            self._watchdog.reset_timer()
            self._output.write(self._rig.output_v(now_s))


def from_options(options: BridgeOptions, calibration: Calibration) -> DaqDevice:
    """A DAQ is the rig's own hardware: the bridge keys its session in this process."""
    assert calibration.key is not None, "the bridge keys a DAQ in its own process"
    watchdog_s = calibration.watchdog_s(options.sample_time_s)
    return DaqDevice(DaqChannels(options.daq_laser_channel, options.daq_voltage_channel, options.daq_current_channel,
                                 options.daq_temperature_channel, options.daq_power_channel,
                                 options.daq_output_channel, calibration.output_range_v), options.sample_time_s,
                     RigSession(calibration.key, watchdog_s, calibration.output_range_v), watchdog_s)
