"""The live view on a real graph: a Foxglove WebSocket client of our own (the protocol is public)
connects, sees every channel with its schema, and receives what the recorder stored; a client that
stops reading loses only its own messages, and the server's memory stays bounded."""

import asyncio
import itertools
import json
import re
import select
import subprocess
import time
from pathlib import Path

import psutil
import pytest
from rosbags.rosbag2 import Reader

from sma_common.executables import executable
from sma_live_view.client import STALLED_RECEIVE_BUFFER, LiveClient, connect, free_port
from sma_live_view.forwarding import LIMITS_TOPIC, SERVED_TOPICS, decimated_topic
from sma_recording.bag_format import stamp_ns, typestore

BAGS = Path(__file__).resolve().parent.parent / "bags"
STARTUP_TIMEOUT_S = 60.0
PLAY_TIMEOUT_S = 120.0
QUIET_S = 3.0  # after the player has gone: no message this long, and everything has arrived
STALLED_PLAYS = 3  # 15 s of 1 kHz: more than the kernel's socket buffers hold


def recorded(bag: Path) -> dict[str, dict[int, list[bytes]]]:
    """topic -> stamp -> the CDR bytes the recorder stored with it (a stop's 0 V shares the last tick's stamp)."""
    messages: dict[str, dict[int, list[bytes]]] = {}
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            messages.setdefault(connection.topic, {}).setdefault(stamp_ns(raw), []).append(raw)
    return messages


@pytest.fixture
def live_view(ros_env):
    """A live_view process on a free port (its first line names it); yields (process, url)."""
    process = subprocess.Popen([executable("sma_live_view", "live_view"), "--ros-args", "-p", "port:=0",
                                "-p", "backlog:=64"], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True)
    try:
        ready, _, _ = select.select([process.stdout], [], [], STARTUP_TIMEOUT_S)
        line = process.stdout.readline() if ready else ""
        match = re.search(r"serving (ws://\S+)", line)
        assert match, f"live_view did not start: {line!r}"
        yield process, match[1]
    finally:
        process.terminate()
        process.wait(timeout=30)


async def receive_until_quiet(client: LiveClient, player) -> dict[str, list[tuple[int, bytes]]]:
    """Every message until the player has exited and nothing came for QUIET_S: topic -> (time, payload)."""
    received: dict[str, list[tuple[int, bytes]]] = {}
    deadline = time.monotonic() + PLAY_TIMEOUT_S
    while True:
        playing = player.returncode is None
        message = await client.next_message(QUIET_S)
        if message is None:
            if not playing:
                return received
            assert time.monotonic() < deadline, "the player never finished"
            continue
        received.setdefault(message.topic, []).append((message.log_time_ns, message.payload))


async def play(bag: Path, env, rate: float):
    """`sma play BAG` once the live view has subscribed to every topic."""
    return await asyncio.create_subprocess_exec("sma", "play", str(bag), "--rate", str(rate), "--wait-for", "1",
                                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_a_client_sees_every_channel_and_receives_what_the_recorder_stored(live_view, ros_env):
    _, url = live_view
    bag = BAGS / "paper-simulation" / "closed_loop"
    whole = ["/tip_deflection", "/voltage_command", "/mpc_diagnostics"]
    wanted = [*whole, decimated_topic("/tip_deflection"), LIMITS_TOPIC]

    async def session():
        client = await connect(url, wanted)
        player = await play(bag, ros_env, rate=10.0)
        received = await receive_until_quiet(client, player)
        assert await player.wait() == 0, (await player.stderr.read()).decode()
        await client.close()
        return client.channels, received

    channels, received = asyncio.run(session())
    store = typestore()
    for topic, msgtype in SERVED_TOPICS.items():  # every graph topic, whole and decimated, with its schema
        for served in (f"/{topic}", *([] if topic == "mpc_settings" else [decimated_topic(f"/{topic}")])):
            channel = channels[served]
            assert (channel["encoding"], channel["schemaName"], channel["schemaEncoding"]) == \
                ("cdr", msgtype, "ros2msg")
            assert channel["schema"] == store.generate_msgdef(msgtype, ros_version=2)[0]
    stored = recorded(bag)
    for topic, field in (("/tip_deflection", "deflection"), ("/voltage_command", "voltage"),
                         ("/mpc_diagnostics", "solve_time")):
        messages = received[topic]
        assert len(messages) >= 0.9 * len(stored[topic]), topic  # best effort at 10x: a few may be lost
        msgtype = SERVED_TOPICS[topic.lstrip("/")]
        for sent_ns, payload in messages:
            assert sent_ns == stamp_ns(payload)
            value = getattr(store.deserialize_cdr(payload, msgtype), field)
            assert value in [getattr(store.deserialize_cdr(raw, msgtype), field) for raw in stored[topic][sent_ns]], \
                (topic, sent_ns)
    decimated = [stamp for stamp, _ in received[decimated_topic("/tip_deflection")]]
    assert len(decimated) >= 0.8 * len(stored["/tip_deflection"]) / 2  # 50 Hz of a 100 Hz stream
    assert all(later - earlier >= 20_000_000 for earlier, later in itertools.pairwise(decimated))
    limits = [json.loads(payload) for _, payload in received[LIMITS_TOPIC]]
    settings = json.loads(store.deserialize_cdr(next(iter(stored["/mpc_settings"].values()))[0],
                                                SERVED_TOPICS["mpc_settings"]).parameters_json)
    first = store.deserialize_cdr(stored["/tip_deflection"][min(stored["/tip_deflection"])][0],
                                  SERVED_TOPICS["tip_deflection"]).deflection
    assert limits[-1]["voltage_max_v"] == settings["voltage_max_v"]
    assert limits[-1]["cutoff_c"] == settings["hard_cutoff_c"]
    assert limits[-1]["settling_band_upper_m"] == pytest.approx(0.05 * abs(first))


def test_a_stalled_client_loses_only_its_own_messages_and_memory_stays_bounded(live_view, ros_env):
    process, url = live_view
    bag = BAGS / "paper-experiment" / "closed_loop"  # 1 kHz, 5 s
    everything = ["/tip_deflection", "/wire_temperature", "/wire_power", "/voltage_command", "/mpc_diagnostics"]
    server = psutil.Process(process.pid)

    async def session():
        stalled = await connect(url, everything, receive_buffer=STALLED_RECEIVE_BUFFER)
        reading = await connect(url, ["/voltage_command"])
        before = server.memory_info().rss
        received = 0
        for _ in range(STALLED_PLAYS):  # the stalled client reads nothing until every play is done
            player = await play(bag, ros_env, rate=1.0)
            received += len((await receive_until_quiet(reading, player))["/voltage_command"])
            assert await player.wait() == 0, (await player.stderr.read()).decode()
        grown = server.memory_info().rss - before
        late = await receive_until_quiet(stalled, player)
        await stalled.close()
        await reading.close()
        return received, late, grown

    received, late, grown = asyncio.run(session())
    stored = recorded(bag)
    published = STALLED_PLAYS * sum(map(len, stored["/voltage_command"].values()))
    assert received >= 0.9 * published  # the reading client was not held up
    # What the server's send buffer in the kernel took before the stall (some 3.5 s here), then the newest.
    kept = sum(len(messages) for messages in late.values())
    assert kept < 0.5 * published * len(everything)  # the stalled client's oldest were dropped ...
    assert late["/voltage_command"][-1][0] == max(stored["/voltage_command"])  # ... its newest kept
    assert grown < 50 * 2**20, f"the server grew by {grown / 2**20:.1f} MB"


def test_sma_run_serves_the_closed_loop_live_and_says_how_to_open_it(ros_env, tmp_path):
    port = free_port()
    result = subprocess.run(["sma", "run", "paper-simulation", "--set", "duration_s=3.0", "--live",
                             f"127.0.0.1:{port}", "--out", str(tmp_path / "run")], env=ros_env,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    layout = re.search(r"live view: ws://127\.0\.0\.1:(\d+); .* import the layout (\S+)", result.stderr)
    assert layout and int(layout[1]) == port and Path(layout[2]).is_file()
    assert f"open {tmp_path / 'run' / 'closed_loop' / 'closed_loop.mcap'} with the layout" in result.stderr
    log = (tmp_path / "run" / "logs" / "closed_loop-live_view.log").read_text()
    assert f"serving ws://127.0.0.1:{port}" in log


def test_sma_run_refuses_a_live_view_on_another_interface_in_one_line(ros_env, tmp_path):
    result = subprocess.run(["sma", "run", "paper-simulation", "--live", "0.0.0.0:8765", "--out", str(tmp_path)],
                            env=ros_env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "--live: 0.0.0.0 is not a loopback address" in result.stderr
    assert not (tmp_path / "closed_loop").exists()
