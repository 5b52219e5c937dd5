#!/usr/bin/env bash
# Creates .venv with everything the workspace needs to build, run and test.
#  - With a sourced system ROS 2 Jazzy (ROS_DISTRO=jazzy): a venv that sees the system packages,
#    plus the project's pinned Python dependencies.
#  - Otherwise: ROS 2 Jazzy from PyPI wheels (rclpy, Fast DDS, messages, rosidl/ament build chain)
#    plus the same pinned dependencies, with the wheels' CMake files mended for this interpreter.
# The Makefile calls this only when a requirement file is newer than .venv/.sma-setup.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv="$root/.venv"
python=${PYTHON:-python3}

if [ "${ROS_DISTRO:-}" = jazzy ]; then
  echo "setup: using the sourced system ROS 2 Jazzy; project dependencies into $venv"
  "$python" -m venv --system-site-packages "$venv"
  requirements=(-r "$root/requirements/python.txt")
else
  echo "setup: no sourced ROS 2 Jazzy; installing it from PyPI wheels into $venv"
  "$python" -m venv "$venv"
  requirements=(-r "$root/requirements/ros-jazzy-pypi.txt" -r "$root/requirements/python.txt")
fi
# colcon must not crawl the venv (its share/ holds the wheels' package.xml files).
touch "$venv/COLCON_IGNORE"
"$venv/bin/python" -m pip install --quiet "${requirements[@]}"

if [ "${ROS_DISTRO:-}" != jazzy ]; then
  # The wheels' exported CMake targets name include directories of the machine they were built
  # on; CMake refuses a non-existent path, so point them at this interpreter's and numpy's.
  "$venv/bin/python" - "$venv" <<'PY'
import pathlib, re, sys, sysconfig
import numpy
venv = pathlib.Path(sys.argv[1])
build_python = re.compile(r"/opt/python/cp\d+-cp\d+/include/python[\d.]+")
build_numpy = re.compile(r"/opt/python/cp\d+-cp\d+/lib/python[\d.]+/site-packages/numpy/_core/include")
mended = 0
for path in (venv / "share").rglob("*.cmake"):
    text = path.read_text()
    new = build_numpy.sub(numpy.get_include(), build_python.sub(sysconfig.get_paths()["include"], text))
    if new != text:
        path.write_text(new)
        mended += 1
left = sum("/opt/python/cp" in p.read_text() for p in (venv / "share").rglob("*.cmake"))
print(f"setup: mended {mended} CMake files; {left} still name the wheels' build machine")
sys.exit(1 if left else 0)
PY
fi
touch "$venv/.sma-setup"
echo "setup: done"
