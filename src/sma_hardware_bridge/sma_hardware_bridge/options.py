"""How `hardware_bridge_node` is run: its parameters, each declared once. No ROS here.

The shield's limits (`shield.ShieldLimits`) are parameters too, read only: the rig's own limits
are fixed when the bridge starts, whatever the controller is told later.
"""

from __future__ import annotations

from dataclasses import dataclass

from sma_beam_model.errors import ConfigError
from sma_beam_model.settings import check_ranges, setting
from sma_common import published_counts

from .calibration import Calibration
from .devices import DEVICES, backend
from .devices.base import Device


@dataclass(frozen=True, kw_only=True)
class BridgeOptions:
    device: str = setting("udp", f"Device back end: {', '.join(DEVICES)}", read_only=True)
    calibration_file: str = setting("", "The rig's calibration YAML (raw channels to SI); required", read_only=True)
    sample_time_s: float = setting(0.001, "The rig's sample period", unit="s", low=1e-5, high=10.0, read_only=True)
    device_timeout_periods: int = setting(5, "No sample for this many periods: the device is silent (reported, "
                                          "nothing published, 0 V)", low=1, high=100000, read_only=True)
    udp_local_host: str = setting("0.0.0.0", "udp: address to receive the rig's samples on", read_only=True)
    udp_local_port: int = setting(5005, "udp: port to receive the rig's samples on (0: any free port)",
                                  low=0, high=65535, read_only=True)
    udp_rig_host: str = setting("127.0.0.1", "udp: the rig's address, where commands go", read_only=True)
    udp_rig_port: int = setting(5006, "udp: the rig's port, where commands go", low=1, high=65535, read_only=True)
    serial_port: str = setting("/dev/ttyUSB0", "serial: the rig's serial device", read_only=True)
    serial_baudrate: int = setting(921600, "serial: line speed (a 1 kHz rig needs about 67 kB/s of samples)",
                                   low=50, high=20_000_000, read_only=True)
    daq_laser_channel: str = setting("Dev1/ai0", "nidaqmx: the laser sensor's analog input", read_only=True)
    daq_voltage_channel: str = setting("Dev1/ai1", "nidaqmx: the amplifier's voltage monitor input", read_only=True)
    daq_current_channel: str = setting("Dev1/ai2", "nidaqmx: the amplifier's current monitor input", read_only=True)
    daq_temperature_channel: str = setting("", "nidaqmx: the wire temperature input, if the rig has one (then the "
                                           "calibration has a temperature entry); empty: none", read_only=True)
    daq_power_channel: str = setting("", "nidaqmx: a power transducer's input (calibration: power); empty: none",
                                     read_only=True)
    daq_output_channel: str = setting("Dev1/ao0", "nidaqmx: the analog output driving the amplifier", read_only=True)
    published_counts_file: str = setting("", published_counts.DESCRIPTION, read_only=True)
    wire_model_file: str = setting("", "Model YAML (or a shipped model) of the rig's Joule-heated wires: the shield's "
                                   "thermal limit that does not trust the temperature channel; empty: none",
                                   read_only=True)
    wire_ambient_c: float = setting(22.0, "The wires' ambient, for the wire model", unit="degC", low=-50.0,
                                    high=100.0, read_only=True)
    wire_start_c: float = setting(22.0, "The wires' temperature when the bridge starts (cold: the ambient), where "
                                  "the wire model starts; a hotter reading lifts it, a colder one cannot lower it",
                                  unit="degC", low=-50.0, high=200.0, read_only=True)

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.device not in DEVICES:
            raise ConfigError("device", f"{self.device!r} is not a device back end (known: {', '.join(DEVICES)})")

    def check_against(self, calibration: Calibration) -> None:
        """A link to a rig is authenticated; a DAQ's optional channels are those its calibration has."""
        if self.device != "nidaqmx":
            if calibration.key is None:
                raise ConfigError("key_file", f"the calibration names none: a {self.device} rig's link is "
                                  "authenticated with a pre-shared key (sma rig-key FILE makes one)")
            return
        for field, channel, entry in (("daq_temperature_channel", self.daq_temperature_channel, "temperature"),
                                      ("daq_power_channel", self.daq_power_channel, "power")):
            calibrated = getattr(calibration, entry) is not None
            if bool(channel) != calibrated:
                has = "has a" if calibrated else "has no"
                raise ConfigError(field, f"{channel or 'empty'}, but the calibration {has} {entry} entry: "
                                  "name the channel exactly when the calibration has it")


def make_device(options: BridgeOptions, calibration: Calibration) -> Device:
    """The back end `options.device` names (validated by BridgeOptions, and against the
    calibration by `check_against`)."""
    device: Device = backend(options.device).from_options(options, calibration)
    return device
