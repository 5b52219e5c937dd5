"""The serial back end over a real pseudo-terminal: whole frames out of the stream, bad bytes counted."""

import os
import tty

import pytest

from sma_hardware_bridge.devices.base import DeviceError
from sma_hardware_bridge.devices.serial_line import SerialDevice
from sma_hardware_bridge.protocol import COMMAND_BYTES, CommandFrame, SampleFrame, SerialDecoder, encode_serial

KEY, SESSION = bytes(32), 7


@pytest.fixture
def line():
    rig, follower = os.openpty()
    tty.setraw(follower)
    device = SerialDevice(os.ttyname(follower), 921600)
    device.open()
    yield rig, device
    device.close()
    os.close(rig)
    os.close(follower)


def test_samples_come_whole_through_garbage_and_a_corrupt_frame(line):
    rig, device = line
    first, second = (SampleFrame(k, k * 1000, 0.1 * k, 0.2, 0.3, None, 0.5).encode(SESSION, KEY) for k in (1, 2))
    corrupt = bytearray(encode_serial(first))
    corrupt[20] ^= 0x01
    os.write(rig, b"\x00noise" + encode_serial(first) + bytes(corrupt) + encode_serial(second)[:17])
    assert device.receive(1.0) == first
    os.write(rig, encode_serial(second)[17:])
    assert device.receive(1.0) == second
    assert device.receive(0.05) is None
    assert device.link_errors >= 2  # the noise and the failed CRC at least


def test_commands_go_out_framed(line):
    rig, device = line
    command = CommandFrame(3, 2, -1.25).encode(SESSION, KEY)
    device.send(command)
    assert SerialDecoder((COMMAND_BYTES,)).feed(os.read(rig, 4096)) == [command]


def test_a_missing_port_is_one_clear_error():
    with pytest.raises(DeviceError, match="serial: cannot open /dev/nonexistent-rig"):
        SerialDevice("/dev/nonexistent-rig", 921600).open()
