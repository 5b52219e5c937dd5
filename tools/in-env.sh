#!/usr/bin/env bash
# Runs a command inside the workspace environment: .venv, the ROS 2 underlay (system Jazzy when
# sourced, else the PyPI wheels in .venv) and install/setup.bash once the workspace is built.
set -eo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# DDS must not leave loopback unless the user asked for more (see README, "Discovery").
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
# shellcheck disable=SC1091
. "$root/.venv/bin/activate"
if [ "${ROS_DISTRO:-}" != jazzy ]; then
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
  export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
fi
if [ -f "$root/.ros2-tools/install/setup.bash" ]; then
  # The upstream launch and ros2cli, built by `make setup` where ../shared/ros2-tools exists.
  # shellcheck disable=SC1091
  . "$root/.ros2-tools/install/setup.bash"
fi
if [ -f "$root/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  . "$root/install/setup.bash"
fi
exec "$@"
