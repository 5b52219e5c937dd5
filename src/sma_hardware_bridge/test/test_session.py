"""The authenticated, session-bound link: the handshake, forged and replayed frames of every kind
refused at both ends without moving either window, the rig's own watchdog and clamp, the key file."""

import os
import stat
from itertools import count

import pytest

from sma_beam_model.errors import ConfigError
from sma_hardware_bridge.protocol import Ack, CommandFrame, FrameError, Hello, SampleFrame
from sma_hardware_bridge.session import BridgeSession, RigSession, load_key, session_id, write_key

KEY = bytes(range(32))
OTHER_KEY = bytes(range(1, 33))
WATCHDOG_S = 0.003
RANGE_V = 5.0


def nonces():
    numbers = count(1)
    return lambda: next(numbers).to_bytes(16, "little")


def sample(sequence, watchdog=False):
    return SampleFrame(sequence, sequence * 1000, 1.0, 0.5, 0.25, 2.0, None, watchdog)


@pytest.fixture
def link():
    """A bridge and a rig with a session open at t = 0."""
    bridge, rig = BridgeSession(KEY, WATCHDOG_S, nonces()), RigSession(KEY, WATCHDOG_S, RANGE_V, nonces())
    ack, command = rig.take(bridge.hello(), 0.0)
    assert command is None and bridge.open(ack) is None and bridge.established
    assert bridge.session == rig.session == session_id(KEY, (1).to_bytes(16, "little"), (1).to_bytes(16, "little"))
    assert bridge.rig_watchdog_s == WATCHDOG_S
    return bridge, rig


def test_a_rig_applies_authentic_new_commands_and_the_bridge_reads_its_samples(link):
    bridge, rig = link
    assert rig.output_v(0.0) == 0.0  # a new session starts at 0 V
    _ack, command = rig.take(bridge.seal(7, 2.5), 0.001)
    assert command == CommandFrame(1, 7, 2.5) and rig.output_v(0.002) == 2.5 and rig.answers == 7
    data = rig.seal_sample(sample(8), 0.002)
    assert bridge.open(data) == sample(8)


def test_a_rig_without_a_session_sends_nothing_and_holds_zero():
    rig = RigSession(KEY, WATCHDOG_S, RANGE_V)
    assert rig.seal_sample(sample(1), 0.0) is None and rig.output_v(0.0) == 0.0


def test_the_rig_falls_to_zero_by_itself_when_commands_stop_and_flags_its_samples(link):
    bridge, rig = link
    rig.take(bridge.seal(1, 4.0), 1.0)
    assert rig.output_v(1.0 + WATCHDOG_S) == 4.0 and not bridge.open(rig.seal_sample(sample(2), 1.002)).watchdog
    assert rig.output_v(1.0 + WATCHDOG_S + 1e-6) == 0.0
    assert bridge.open(rig.seal_sample(sample(3), 1.004)).watchdog
    rig.take(bridge.seal(3, 1.0), 1.005)  # the next valid command drives again
    assert rig.output_v(1.005) == 1.0


def test_the_rig_clamps_every_command_to_its_output_range(link):
    bridge, rig = link
    rig.take(bridge.seal(1, 50.0), 0.0)
    assert rig.output_v(0.0) == RANGE_V and rig.clamped == 1
    rig.take(bridge.seal(1, -1e9), 0.0)
    assert rig.output_v(0.0) == -RANGE_V and rig.clamped == 2


def _forged_commands(bridge, rig):
    """Every kind of frame a foreign process could send the rig: (name, bytes, reason)."""
    genuine = bridge.seal(1, 1.0)
    rig.take(genuine, 0.0)
    far_ahead = CommandFrame(2**30, 1, 4.0)
    return [
        ("wrong key", far_ahead.encode(rig.session, OTHER_KEY), "mac"),
        ("flipped bit", genuine[:20] + bytes([genuine[20] ^ 0x40]) + genuine[21:], "mac"),
        ("replayed genuine frame", genuine, "sequence"),
        ("another session", CommandFrame(5, 1, 4.0).encode(rig.session ^ 1, KEY), "session"),
        ("no session", CommandFrame(5, 1, 4.0).encode(0, KEY), "session"),
        ("garbage", b"\x00" * 36, "magic"),
        ("truncated", genuine[:-1], "length"),
    ]


def test_forged_or_replayed_commands_are_never_applied_and_never_move_the_window(link):
    bridge, rig = link
    for name, data, reason in _forged_commands(bridge, rig):
        dropped = dict(rig.dropped)
        _ack, command = rig.take(data, 0.001)
        assert command is None and rig.output_v(0.001) == 1.0, name
        assert rig.dropped.get(reason, 0) == dropped.get(reason, 0) + 1, name
    _ack, command = rig.take(bridge.seal(2, -2.0), 0.002)  # the real peer goes on, its window unmoved
    assert command is not None and rig.output_v(0.002) == -2.0


def test_forged_or_replayed_samples_are_refused_and_the_real_ones_still_pass(link):
    bridge, rig = link
    genuine = rig.seal_sample(sample(5), 0.0)
    assert bridge.open(genuine) == sample(5, watchdog=True)  # no command yet: the rig holds 0 V
    for data, reason in [(SampleFrame(2**30, 0, 9.0, 0, 0, 5.0).encode(bridge.session, OTHER_KEY), "mac"),
                         (genuine, "sequence"),
                         (sample(6).encode(bridge.session ^ 1, KEY), "session"),
                         (genuine[:40] + bytes([genuine[40] ^ 1]) + genuine[41:], "mac")]:
        with pytest.raises(FrameError) as refused:
            bridge.open(data)
        assert refused.value.reason == reason
    assert bridge.open(rig.seal_sample(sample(6), 0.001)) == sample(6, watchdog=True)


def test_a_replayed_hello_cannot_cut_a_live_session(link):
    bridge, rig = link
    old_hello = Hello((1).to_bytes(16, "little")).encode(KEY)
    rig.take(bridge.seal(1, 3.0), 0.0)
    ack, _command = rig.take(old_hello, 0.001)
    assert ack is None and rig.dropped["hello_while_live"] == 1 and rig.output_v(0.001) == 3.0
    # Once no command keeps the session live, a new Hello opens a new session at 0 V.
    ack, _command = rig.take(old_hello, 1.0)
    assert ack is not None and rig.session != bridge.session and rig.output_v(1.0) == 0.0


def test_an_ack_to_no_hello_of_the_bridges_opens_nothing(link):
    _bridge, rig = link
    stale_ack = Ack(rig.session, (1).to_bytes(16, "little"), (1).to_bytes(16, "little"), 3000).encode(KEY)
    fresh = BridgeSession(KEY, WATCHDOG_S)
    fresh.hello()
    with pytest.raises(FrameError, match="session"):
        fresh.open(stale_ack)
    assert not fresh.established
    with pytest.raises(FrameError, match="mac"):
        fresh.open(Ack(1, b"x" * 16, b"y" * 16, 3000).encode(OTHER_KEY))


def test_a_rig_that_answers_every_hello_that_waited_for_it_opens_the_latest_and_the_rest_are_old():
    """A rig that starts after the bridge finds several Hellos queued: each is answered, and the
    Acks to the earlier ones are old news (counted as sequence), not forgeries."""
    bridge, rig = BridgeSession(KEY, WATCHDOG_S, nonces()), RigSession(KEY, WATCHDOG_S, RANGE_V, nonces())
    hellos = [bridge.hello() for _ in range(3)]
    acks = [rig.take(hello, 0.0)[0] for hello in hellos]
    for ack in acks[:2]:
        with pytest.raises(FrameError) as refused:
            bridge.open(ack)
        assert refused.value.reason == "sequence" and not bridge.established
    assert bridge.open(acks[2]) is None and bridge.session == rig.session


def test_a_rig_whose_watchdog_is_longer_than_the_calibration_allows_is_not_driven():
    bridge = BridgeSession(KEY, WATCHDOG_S)
    rig = RigSession(KEY, 1.0, RANGE_V)
    ack, _command = rig.take(bridge.hello(), 0.0)
    with pytest.raises(FrameError, match="watchdog"):
        bridge.open(ack)
    assert not bridge.established


def test_a_new_key_file_is_private_and_reads_back(tmp_path):
    path = tmp_path / "rig.key"
    key = write_key(path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600 and load_key(path) == key and len(key) == 32


@pytest.mark.parametrize(("mode", "text", "problem"), [
    (0o644, "00" * 32, "chmod 600"), (0o640, "00" * 32, "chmod 600"), (0o602, "00" * 32, "chmod 600"),
    (0o600, "not hex", "hexadecimal"), (0o600, "00" * 15, "at least 16"),
])
def test_a_key_file_others_can_read_or_that_holds_no_key_is_refused(tmp_path, mode, text, problem):
    path = tmp_path / "rig.key"
    path.write_text(text)
    os.chmod(path, mode)
    with pytest.raises(ConfigError, match=problem) as refused:
        load_key(path)
    assert refused.value.field == "key_file" and str(path) in str(refused.value)


@pytest.mark.parametrize("text", ["stuck", "stuck:hot", "lag:0", "lag:-1", "drift:1", "offset:nan"])
def test_a_bad_temperature_fault_for_the_virtual_rig_is_refused_naming_the_option(text):
    from sma_hardware_bridge.virtual_rig import TemperatureFault

    with pytest.raises(ConfigError, match="--temperature-fault"):
        TemperatureFault.parse(text)


def test_a_late_temperature_fault_reads_the_wire_as_it_was():
    from sma_hardware_bridge.virtual_rig import TemperatureFault

    fault = TemperatureFault.parse("lag:2")
    readings = [fault.reading(20.0 + t, float(t)) for t in range(6)]
    assert readings == [20.0, 20.0, 20.0, 21.0, 22.0, 23.0]
    assert TemperatureFault.parse("offset:-15").reading(50.0, 0.0) == 35.0
