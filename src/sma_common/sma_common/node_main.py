"""The `main()` of every node: init, spin on the EventsExecutor, a safe stop on SIGINT and SIGTERM."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Protocol, runtime_checkable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from .parameters import NodeConfigError
from .process import ros_process


@runtime_checkable
class SafeStop(Protocol):
    """A node with something to do before it goes (publish 0 V, write its statistics), and that
    may finish its job by itself (a simulation run that reached its end)."""

    @property
    def finished(self) -> bool: ...

    def stop_safely(self) -> None: ...


def run_node(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> None:
    """Spin the node made by `make_node` until Ctrl-C, SIGTERM or an external shutdown.

    rclpy's own signal handler would shut the context down before the node could publish its
    last message, so this one only asks the spin loop to stop; `stop_safely()` then runs with the
    middleware still up. The EventsExecutor handles about ten times the messages per second of
    the default executor (docs/performance.md, "The loop").
    """
    run_nodes([make_node], args)


def run_nodes(makers: Sequence[Callable[[], Node]], args: Sequence[str] | None = None,
              connect: Callable[[list[Node]], None] | None = None) -> None:
    """`run_node` for several nodes in one process, on one executor, made in the order given (then
    handed to `connect`, on their executor): the process ends when any of them has finished its
    job, each stopped safely, the last made first. A node that refuses its configuration ends
    the process with that one line, exit code 2 (as `sma` does for a configuration error)."""
    try:
        _spin_nodes(makers, args, connect)
    except NodeConfigError as error:
        print(error, file=sys.stderr)
        raise SystemExit(2) from None


def _spin_nodes(makers: Sequence[Callable[[], Node]], args: Sequence[str] | None,
                connect: Callable[[list[Node]], None] | None) -> None:
    with ros_process(args, exiting=True) as stop:
        nodes: list[Node] = []
        executor = EventsExecutor()
        try:
            for make_node in makers:
                nodes.append(make_node())
                executor.add_node(nodes[-1])
            if connect is not None:
                connect(nodes)
            # Checked once: a runtime Protocol check costs microseconds, and the loop runs per event.
            stoppable = [node for node in nodes if isinstance(node, SafeStop)]
            # spin_once with a timeout, so that the signal handler runs between calls.
            while not stop.is_set() and not any(node.finished for node in stoppable) and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            for node in reversed(nodes):
                if isinstance(node, SafeStop) and rclpy.ok():
                    node.stop_safely()
            executor.shutdown()
            for node in reversed(nodes):
                node.destroy_node()
