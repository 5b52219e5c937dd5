"""What the launch files share: resolving a beam's settings when the launch file runs, so that it
works included under a GroupAction and PushRosNamespace, whose launch configurations and pushed
namespace are gone by the time a lifecycle event starts a node or evaluates a condition."""

from __future__ import annotations

from launch.launch_context import LaunchContext
from launch.substitutions import LaunchConfiguration


def effective_namespace(context: LaunchContext) -> str:
    """This beam's absolute namespace: the `namespace` argument under whatever namespace an
    including launch file pushed (an absolute argument stands alone)."""
    own = argument(context, "namespace")
    if own.startswith("/"):
        return "/" + own.strip("/")
    pushed = str(context.launch_configurations.get("ros_namespace", "") or "")
    return "/" + "/".join(part for part in (pushed.strip("/"), own.strip("/")) if part)


def argument(context: LaunchContext, name: str) -> str:
    """A launch argument's value now."""
    return str(LaunchConfiguration(name).perform(context))


def flag(context: LaunchContext, name: str) -> bool:
    return argument(context, name).lower() == "true"
