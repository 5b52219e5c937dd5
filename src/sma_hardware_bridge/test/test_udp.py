"""The udp back end over real loopback sockets: only the rig's own address and port are heard."""

import socket

import pytest

from sma_hardware_bridge.devices.udp import UdpDevice


@pytest.fixture
def rig_and_device():
    rig = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rig.bind(("127.0.0.1", 0))
    device = UdpDevice("127.0.0.1", 0, "127.0.0.1", rig.getsockname()[1])
    device.open()
    yield rig, device
    device.close()
    rig.close()


def test_the_rigs_datagrams_are_received_and_commands_go_to_it(rig_and_device):
    rig, device = rig_and_device
    rig.sendto(b"sample", ("127.0.0.1", device.local_port))
    assert device.receive(5.0) == b"sample" and device.link_errors == 0
    device.send(b"command")
    assert rig.recv(64) == b"command"


def test_a_datagram_from_another_port_of_the_rigs_host_is_dropped_and_counted(rig_and_device):
    _rig, device = rig_and_device
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as stranger:
        stranger.bind(("127.0.0.1", 0))
        stranger.sendto(b"forged sample", ("127.0.0.1", device.local_port))
        assert device.receive(5.0) is None and device.link_errors == 1
