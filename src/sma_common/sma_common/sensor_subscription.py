"""A sensor subscription that meets both kinds of sensor publisher (REP-2003), and reads each
message's stamp and value straight from its bytes (`cdr.py`: a flood costs about half the CPU).

In real time it subscribes best effort, which matches every publisher: a lost sample costs one
tick, while a reliable reader holds every later sample of a publisher back until a lost one is
sent again (docs/performance.md, "Messages and bytes"; `sma bench-flood`).

In lockstep (`every_sample`) it starts reliable, so that a reliable publisher (our simulator, the
bridge) delivers every sample and the run stays deterministic. A reliable subscription cannot
match a best-effort publisher (a driver with rclpy's sensor-data QoS), so the first time one
appears the middleware reports the incompatibility and the subscription is made again best
effort, which matches both.

Its publishers are counted (`sources.Sources`): `on_several(True)` runs when a second one
matches, `on_several(False)` when one is left.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSPolicyKind
from rclpy.subscription import Subscription

from . import topics
from .cdr import stamped_value
from .sources import Sources

# on_reading(header.stamp.sec, header.stamp.nanosec, value)
ReadingCallback = Callable[[int, int, float], None]


class SensorSubscription:
    """`msg_type` begins with a std_msgs/Header followed by the float64 the callback is given."""

    def __init__(self, node: Node, msg_type: Any, topic: str, on_reading: ReadingCallback,
                 every_sample: bool, on_several: Callable[[bool], None]) -> None:
        self._node, self._msg_type, self._topic, self._on_reading = node, msg_type, topic, on_reading
        self.sources = Sources(node, on_several)
        self.best_effort = not every_sample
        self.malformed = 0  # messages dropped because their bytes are not a well-formed message
        self._switch_timer: Any = None
        self.subscription = self._subscribe(topics.REALTIME_SENSOR_QOS if self.best_effort else topics.SUBSCRIBER_QOS)

    def _subscribe(self, qos: Any) -> Subscription:
        events = SubscriptionEventCallbacks(incompatible_qos=self._on_incompatible_qos, matched=self.sources.on_matched)
        return self._node.create_subscription(self._msg_type, self._topic, self._on_bytes, qos,
                                              event_callbacks=events, raw=True)

    def _on_bytes(self, data: bytes) -> None:
        reading = stamped_value(data)
        if reading is None:
            self.malformed += 1
        else:
            self._on_reading(*reading)

    def _on_incompatible_qos(self, status: Any) -> None:
        if self.best_effort or self._switch_timer is not None:
            return
        if QoSPolicyKind(status.last_policy_kind) is not QoSPolicyKind.RELIABILITY:
            self._node.get_logger().warning(f"{self._topic}: a publisher's QoS is incompatible "
                                            f"({QoSPolicyKind(status.last_policy_kind).name})")
            return
        # Not from inside the subscription's own event: replace it on the next turn of the executor.
        self._switch_timer = self._node.create_timer(0.0, self._switch_to_best_effort)

    def _switch_to_best_effort(self) -> None:
        self._node.destroy_timer(self._switch_timer)
        self._switch_timer = None
        self._node.destroy_subscription(self.subscription)
        self.subscription = self._subscribe(topics.SENSOR_DATA_QOS)
        self.best_effort = True
        self._node.get_logger().info(f"{self.subscription.topic_name}: a best-effort publisher appeared; "
                                     "subscribed best effort (sensor data)")

    def destroy(self) -> None:
        if self._switch_timer is not None:
            self._node.destroy_timer(self._switch_timer)
        self._node.destroy_subscription(self.subscription)
