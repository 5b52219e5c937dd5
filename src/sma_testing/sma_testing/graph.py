"""One test's rclpy graph: its own context on its own domain (so that graphs of tests run in
parallel never meet), an executor, and the nodes added to it, all destroyed however the test ends."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from typing import Any, NamedTuple, TypeVar

import pytest
import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor

NodeT = TypeVar("NodeT")


class Graph(NamedTuple):
    context: Any  # rclpy.Context
    executor: Any  # the executor class asked for, on `context`
    add: Callable[[Any], Any]  # adds a node to the executor, destroyed with the graph; returns it


@contextlib.contextmanager
def ros_graph(domain_id: int, executor_class: type[Executor] = SingleThreadedExecutor) -> Iterator[Graph]:
    """A context on `domain_id` with an `executor_class` on it; discovery on loopback unless the
    environment says otherwise."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = executor_class(context=context)
    nodes: list[Any] = []

    def add(node: NodeT) -> NodeT:
        nodes.append(node)
        executor.add_node(node)
        return node

    try:
        yield Graph(context, executor, add)
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.shutdown(context=context)


def graph_fixture(domain_id: int, executor_class: type[Executor] = SingleThreadedExecutor) -> Any:
    """A pytest fixture `graph` of `ros_graph(domain_id, executor_class)`: in a test module,
    `graph = graph_fixture(DOMAIN_ID)`."""

    @pytest.fixture
    def graph() -> Iterator[Graph]:
        with ros_graph(domain_id, executor_class) as made:
            yield made

    return graph
