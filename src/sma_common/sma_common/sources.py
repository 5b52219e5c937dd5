"""One source per topic: a topic that must be published by a single node is obeyed only while one
publisher matches its subscription. The plant side (simulator, bridge) counts the publishers of
voltage_command; the MPC counts those of each sensor topic (a second sensor publisher, stamped a
little ahead, would win the MPC's sample gate and feed it a lie).

A second publisher (a rogue process, a forgotten `sma play`, a second MPC or driver) is seen the
moment DDS matches it, through the subscription's matched event, at no cost per message.
Counting publishers was chosen over pinning one by its GID: rclpy's message info carries the
publisher's GID, but pinning the first one would obey whichever came first, a rogue one
included, and a restarted node (a new GID) would then be refused for good.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.event_handler import QoSSubscriptionMatchedInfo, SubscriptionEventCallbacks


class Sources:
    """The publishers matched with one of a node's subscriptions; `on_change(several)` runs (on
    the executor's thread) whenever "more than one" becomes true or false."""

    def __init__(self, node: Any, on_change: Callable[[bool], None]) -> None:
        self._node, self._on_change = node, on_change
        self.count = 0
        self.several = False
        self.several_times = 0  # how often a second source appeared

    def event_callbacks(self) -> SubscriptionEventCallbacks:
        """For `create_subscription(..., event_callbacks=...)` of the topic."""
        return SubscriptionEventCallbacks(matched=self.on_matched)

    def on_matched(self, info: QoSSubscriptionMatchedInfo) -> None:
        """The subscription's matched event (for a subscription with event callbacks of its own)."""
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
