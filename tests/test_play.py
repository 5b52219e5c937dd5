"""`sma play` republishes a bag in order with its original timing, scaled by --rate."""

import subprocess
import time
from pathlib import Path

import pytest
import rclpy
from rosgraph_msgs.msg import Clock

from sma_common import topics
from sma_interfaces.msg import TipDeflection, WirePower
from sma_testing.graph import ros_graph

BAG = Path(__file__).resolve().parent.parent / "bags" / "paper-simulation" / "closed_loop"
RATE = 10.0  # the 30 s recording in 3 s


@pytest.mark.parametrize("topic", ["tip_deflection", "/tip_deflection"])
def test_play_republishes_the_recorded_deflections_in_order_at_the_rate(ros_env, topic):
    received: list[tuple[float, int]] = []
    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as (context, executor, add):
        node = rclpy.create_node("listener", context=context)
        node.create_subscription(TipDeflection, topics.TIP_DEFLECTION,
                                 lambda msg: received.append((time.monotonic(), msg.header.stamp.nanosec
                                                              + msg.header.stamp.sec * 1_000_000_000)),
                                 topics.RECORDER_QOS)  # deep, as the recorder: a slow listener loses none
        add(node)
        player = subprocess.Popen(["sma", "play", str(BAG), "--rate", str(RATE), "--topic", topic,
                                   "--wait-for", "1"], env=ros_env, stdout=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 120
            while player.poll() is None or len(received) < 3000:
                executor.spin_once(timeout_sec=0.05)
                if time.monotonic() > deadline or (player.poll() is not None and player.returncode != 0):
                    break
        finally:
            player.wait(timeout=60)
    assert player.returncode == 0
    assert "3000 messages" in player.stdout.read()
    stamps = [stamp for _, stamp in received]
    assert len(stamps) == 3000 and stamps == sorted(stamps)
    wall = received[-1][0] - received[0][0]
    assert 0.8 * 29.99 / RATE < wall < 3 * 29.99 / RATE  # paced, not dumped at once


def test_a_topic_the_bag_does_not_have_is_a_one_line_error(ros_env):
    result = subprocess.run(["sma", "play", str(BAG), "--topic", "/no_such_topic"], env=ros_env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "--topic: no recorded topic matches" in result.stderr and "/tip_deflection" in result.stderr
    assert "Traceback" not in result.stderr


def test_play_with_clock_publishes_the_bag_time_once_per_time_step(ros_env):
    """paper-simulation's closed loop holds 3000 time steps of 7 messages: /clock ticks 3000 times,
    forward only, not once per message."""
    clock_stamps: list[int] = []
    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as (context, executor, add):
        node = rclpy.create_node("clock_listener", context=context)
        node.create_subscription(Clock, topics.CLOCK, lambda msg: clock_stamps.append(
            msg.clock.sec * 1_000_000_000 + msg.clock.nanosec), topics.RECORDER_QOS)
        for msg_type, topic in ((TipDeflection, topics.TIP_DEFLECTION), (WirePower, topics.WIRE_POWER)):
            node.create_subscription(msg_type, topic, lambda _msg: None, topics.RECORDER_QOS)
        add(node)
        player = subprocess.Popen(["sma", "play", str(BAG), "--rate", str(RATE), "--clock", "--wait-for", "1",
                                   "--topic", "tip_deflection", "--topic", "wire_power"],
                                  env=ros_env, stdout=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 120
            while (player.poll() is None or len(clock_stamps) < 3000) and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
                if player.poll() not in (None, 0):
                    break
        finally:
            player.wait(timeout=60)
    assert player.returncode == 0
    assert len(clock_stamps) == 3000 and clock_stamps == sorted(set(clock_stamps))
