"""The live_view node in this process: a bad address or a taken port is refused in one line naming
it, before anything is served; a good one serves and says where."""

import socket

import pytest
from rclpy.parameter import Parameter

from sma_common.parameters import NodeConfigError
from sma_live_view.node import LiveViewNode
from sma_testing.graph import graph_fixture

DOMAIN_ID = 36  # this file's graph only

graph = graph_fixture(DOMAIN_ID)


def live_view(graph, **parameters):
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    return graph.add(LiveViewNode(context=graph.context, parameter_overrides=overrides))


def test_a_non_loopback_host_is_refused_without_allow_remote(graph):
    with pytest.raises(NodeConfigError, match=r"live_view: host: 192\.0\.2\.1 is not a loopback address"):
        live_view(graph, host="192.0.2.1", port=0)


def test_a_taken_port_is_refused_naming_it(graph):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(NodeConfigError, match=rf"live_view: port: cannot serve on 127\.0\.0\.1:{port}"):
            live_view(graph, port=port)


def test_a_free_port_is_served_and_printed(graph, capsys):
    node = live_view(graph, port=0)
    try:
        assert node.server.address.port > 0
        assert f"live_view: serving ws://127.0.0.1:{node.server.address.port}" in capsys.readouterr().out
    finally:
        node.stop_safely()
