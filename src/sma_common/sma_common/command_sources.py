"""One command source: the plant side (simulator, bridge) obeys voltage_command only while a
single publisher matches its subscription.

A second publisher (a rogue process, a forgotten `sma play`, a second MPC) is seen the moment DDS
matches it, through the subscription's matched event, at no cost per message. Counting
publishers was chosen over pinning one by its GID: rclpy's message info carries the publisher's
GID, but pinning the first one would obey whichever came first, a rogue one included, and a
restarted MPC (a new GID) would then be refused for good.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.event_handler import QoSSubscriptionMatchedInfo, SubscriptionEventCallbacks


class CommandSources:
    """The publishers matched with a node's voltage_command subscription; `on_change(several)`
    runs (on the executor's thread) whenever "more than one" becomes true or false."""

    def __init__(self, node: Any, on_change: Callable[[bool], None]) -> None:
        self._node, self._on_change = node, on_change
        self.count = 0
        self.several = False
        self.several_times = 0  # how often a second source appeared

    def event_callbacks(self) -> SubscriptionEventCallbacks:
        """For `create_subscription(..., event_callbacks=...)` of voltage_command."""
        return SubscriptionEventCallbacks(matched=self._on_matched)

    def _on_matched(self, info: QoSSubscriptionMatchedInfo) -> None:
        self.count = int(info.current_count)
        several = self.count > 1
        if several != self.several:
            self.several = several
            self.several_times += several
            self._on_change(several)

    def names(self, topic: str) -> list[str]:
        """The nodes publishing `topic` now (resolved name), e.g. ['/mpc_node', '/rogue']."""
        resolved = self._node.resolve_topic_name(topic)
        return sorted(f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                      for info in self._node.get_publishers_info_by_topic(resolved))
