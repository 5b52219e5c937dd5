"""Where the live view may listen: loopback by default, anything else only when allowed."""

import pytest

from sma_beam_model.errors import ConfigError
from sma_live_view.address import DEFAULT_HOST, DEFAULT_PORT, Address, check_bind, parse_address


@pytest.mark.parametrize(("text", "address"), [
    ("127.0.0.1:9000", Address("127.0.0.1", 9000)),
    ("localhost", Address("localhost", DEFAULT_PORT)),
    (":0", Address(DEFAULT_HOST, 0)),
    ("[::1]:9001", Address("::1", 9001)),
    ("::1", Address("::1", DEFAULT_PORT)),
])
def test_an_address_is_read_with_its_defaults(text, address):
    assert parse_address(text) == address


@pytest.mark.parametrize("text", ["127.0.0.1:http", "127.0.0.1:70000", "127.0.0.1:"])
def test_a_bad_port_is_refused_naming_the_option(text):
    with pytest.raises(ConfigError, match=r"--live: .*the port must be a number"):
        parse_address(text)


@pytest.mark.parametrize("host", ["127.0.0.1", "127.0.0.2", "::1", "localhost"])
def test_loopback_is_served_without_asking(host):
    check_bind(Address(host, 8765), allow_remote=False)


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.5", "::", "robot.local"])
def test_another_interface_is_refused_unless_allowed(host):
    with pytest.raises(ConfigError, match=r"not a loopback address.*no authentication.*allow_remote"):
        check_bind(Address(host, 8765), allow_remote=False)
    check_bind(Address(host, 8765), allow_remote=True)


def test_an_address_prints_as_it_is_given_back():
    assert str(Address("::1", 9001)) == "[::1]:9001"
    assert Address("127.0.0.1", 8765).url == "ws://127.0.0.1:8765"
    assert parse_address(str(Address("::1", 9001))) == Address("::1", 9001)
