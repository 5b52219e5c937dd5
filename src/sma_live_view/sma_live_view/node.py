"""live_view: the graph's topics (in this node's namespace) over the Foxglove WebSocket protocol.

    ros2 run sma_live_view live_view [--ros-args -p port:=8765 -p decimated_rate_hz:=50.0]

Then open ws://127.0.0.1:8765 in Foxglove (Open connection, Foxglove WebSocket) with the layout
share/sma_live_view/foxglove/sma_beam.json. The view only reads: it subscribes best effort to the
streams (a view that falls behind loses samples, never slows a publisher) and transient local to
mpc_settings, and forwards each message as the middleware hands it over. Run it niced beside a
real-time loop, as `sma run --live` does (a launch file: prefix="nice -n 10").
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from sma_beam_model.errors import ConfigError
from sma_common import topics
from sma_common.message_types import message_class
from sma_common.node_main import run_node
from sma_common.parameters import NodeConfigError, declare
from sma_live_view.address import Address, check_bind
from sma_live_view.forwarding import SERVED_TOPICS
from sma_live_view.parameters import NODE_NAME, PARAMETERS
from sma_live_view.server import LiveServer

# A view: the newest samples matter, and it must never hold a publisher back.
VIEW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


class LiveViewNode(Node):
    def __init__(self, name: str = NODE_NAME, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        try:
            values = declare(self, PARAMETERS)
            address = Address(str(values["host"]), int(values["port"]))
            check_bind(address, bool(values["allow_remote"]))
            self.server = LiveServer(address, float(values["decimated_rate_hz"]), int(values["backlog"]))
        except ConfigError as error:
            raise NodeConfigError(NODE_NAME, error) from None
        except RuntimeError as error:  # the port is taken, or the address is not this machine's
            raise NodeConfigError(NODE_NAME, ConfigError("port", f"cannot serve on {address}: {error}")) from None
        for name, msgtype in SERVED_TOPICS.items():
            qos = topics.SETTINGS_QOS if name == topics.MPC_SETTINGS else VIEW_QOS
            served = self.server.add_topic(self.resolve_topic_name(name), msgtype)
            self.create_subscription(message_class(msgtype), name,
                                     lambda data, served=served: self.server.forward(served, data), qos, raw=True)
        print(f"live_view: serving {self.server.address.url} (Foxglove: Open connection, Foxglove WebSocket)",
              flush=True)

    @property
    def finished(self) -> bool:
        return False

    def stop_safely(self) -> None:
        self.server.close()


def main(args: Sequence[str] | None = None) -> None:
    run_node(LiveViewNode, sys.argv if args is None else args)
