"""The `serial` back end: the same frames over a serial line (a microcontroller, a USB-serial
adapter), each wrapped as SYNC, length, payload, CRC-32 (`protocol.encode_serial`). pyserial is
imported only when this back end is opened."""

from __future__ import annotations

import time
from collections import deque
from typing import TYPE_CHECKING, Any

from sma_hardware_bridge.protocol import ACK_BYTES, SAMPLE_BYTES, SerialDecoder, encode_serial

from .base import DeviceError

if TYPE_CHECKING:
    from sma_hardware_bridge.calibration import Calibration
    from sma_hardware_bridge.options import BridgeOptions


class SerialDevice:
    """Samples are split out of the byte stream by `SerialDecoder`: bytes that make no frame
    (garbage, a wrong length, a failed CRC) are skipped and counted in `link_errors`."""

    def __init__(self, port: str, baudrate: int) -> None:
        self._port, self._baudrate = port, baudrate
        self._serial: Any = None
        self._decoder = SerialDecoder((SAMPLE_BYTES, ACK_BYTES))
        self._frames: deque[bytes] = deque()

    @property
    def link_errors(self) -> int:
        return sum(self._decoder.errors.values())

    def open(self) -> None:
        try:
            import serial
        except ImportError:
            raise DeviceError("serial: the pyserial package is not installed") from None
        try:
            self._serial = serial.Serial(self._port, self._baudrate, timeout=0)
        except (serial.SerialException, ValueError) as error:
            raise DeviceError(f"serial: cannot open {self._port} at {self._baudrate} baud: {error}") from None

    def close(self) -> None:
        if self._serial is not None:
            self._serial.close()
            self._serial = None

    def receive(self, timeout_s: float) -> bytes | None:
        assert self._serial is not None, "receive on a closed device"
        deadline = time.monotonic() + timeout_s
        while not self._frames:
            remaining = deadline - time.monotonic()
            waiting = self._serial.in_waiting
            if remaining <= 0.0 and not waiting:
                return None
            self._serial.timeout = max(remaining, 0.0)
            self._frames.extend(self._decoder.feed(self._serial.read(max(1, waiting))))
        return self._frames.popleft()

    def send(self, frame: bytes) -> None:
        assert self._serial is not None, "send on a closed device"
        self._serial.write(encode_serial(frame))


def from_options(options: BridgeOptions, _calibration: Calibration) -> SerialDevice:
    return SerialDevice(options.serial_port, options.serial_baudrate)
