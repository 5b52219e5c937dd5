"""What the bridge needs of a rig, whatever its link: the back ends behind one small interface.

A device delivers the rig's sample frames as they come (the rig's clock paces the loop) and
takes command frames. `receive` returns the bytes of one frame, or None when none came within the
timeout; it never decodes: the bridge counts what is malformed. `make_device` chooses the back
end from the bridge's options; a back end's library is imported only when it is chosen.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from .session import RigSession

if TYPE_CHECKING:
    from .calibration import Calibration
    from .options import BridgeOptions


class Device(Protocol):
    @property
    def link_errors(self) -> int:
        """What the link dropped before it made a frame (datagrams from another host, serial bytes
        that failed framing or the CRC)."""
        ...

    def open(self) -> None: ...

    def close(self) -> None: ...

    def receive(self, timeout_s: float) -> bytes | None: ...

    def send(self, frame: bytes) -> None: ...


class DeviceError(OSError):
    """The device cannot be opened or used: the message says which and why."""


def make_device(options: BridgeOptions, calibration: Calibration) -> Device:
    """The back end `options.device` names (validated by BridgeOptions, and against the
    calibration by `check_against`)."""
    if options.device == "nidaqmx":
        from .daq import DaqChannels, DaqDevice

        assert calibration.key is not None, "the bridge keys a DAQ in its own process"
        return DaqDevice(DaqChannels(options.daq_laser_channel, options.daq_voltage_channel,
                                     options.daq_current_channel, options.daq_temperature_channel,
                                     options.daq_power_channel, options.daq_output_channel,
                                     calibration.output_range_v), options.sample_time_s,
                         RigSession(calibration.key, calibration.watchdog_s(options.sample_time_s),
                                    calibration.output_range_v))
    if options.device == "serial":
        from .serial_line import SerialDevice

        return SerialDevice(options.serial_port, options.serial_baudrate)
    from .udp import UdpDevice

    return UdpDevice(options.udp_local_host, options.udp_local_port, options.udp_rig_host, options.udp_rig_port)
