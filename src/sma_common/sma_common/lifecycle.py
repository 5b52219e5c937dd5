"""Lifecycle nodes that survive an invalid transition request."""

from __future__ import annotations

from typing import Any

from lifecycle_msgs.srv import ChangeState


def refuse_impossible_transitions(node: Any) -> None:
    """Make `node`'s change_state service refuse, with a reason, a transition its current state does
    not offer: rclpy 7.1.6 raises from the service callback and the process dies (ros2/rclpy#1209,
    fixed upstream by #1319). `node` is an rclpy LifecycleNode."""
    service = node._service_change_state
    unguarded = service.callback

    def change_state(request: ChangeState.Request, response: ChangeState.Response) -> ChangeState.Response:
        transition = request.transition
        offered = {(t[0], t[1]) for t in node._state_machine.available_transitions}
        if not any(transition.id == t_id if not transition.label else transition.label == label
                   for t_id, label in offered):
            state = node._state_machine.current_state[1]
            asked = transition.label or str(transition.id)
            node.get_logger().warning(f"transition {asked!r} refused: not possible from state {state!r} "
                                      f"(possible: {', '.join(sorted(label for _, label in offered))})")
            response.success = False
            return response
        return unguarded(request, response)

    service.callback = change_state
