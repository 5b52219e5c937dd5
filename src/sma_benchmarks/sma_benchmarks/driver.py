"""What the graph benchmarks do from their own process: spin a while, spin until something holds,
and bring a lifecycle node up (configure, activate) through its services."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from sma_benchmarks.errors import BenchError

STARTUP_TIMEOUT_S = 60.0


def spin_for(executor: EventsExecutor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)


def spin_until(executor: EventsExecutor, condition: Callable[[], bool], failure: str,
               timeout_s: float = STARTUP_TIMEOUT_S) -> None:
    """BenchError saying `failure` when `condition` does not hold within `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise BenchError(f"{failure} in {timeout_s:.0f} s")
        executor.spin_once(timeout_sec=0.01)


def activate(node: Node, executor: EventsExecutor, name: str) -> None:
    """Configure, then activate, the lifecycle node `name`; BenchError when it does not come up."""
    client = node.create_client(ChangeState, f"/{name}/change_state")
    if not client.wait_for_service(timeout_sec=STARTUP_TIMEOUT_S):
        raise BenchError(f"{name} did not come up")
    for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
        future = client.call_async(ChangeState.Request(transition=Transition(id=transition)))
        spin_until(executor, future.done, f"{name}: no answer to transition {transition}")
        result: Any = future.result()
        if result is None or not result.success:
            raise BenchError(f"{name} transition {transition} failed")
    node.destroy_client(client)
