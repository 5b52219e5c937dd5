"""Where a package's executable is installed (lib/PACKAGE/NAME, where `ros2 run` finds it)."""

from pathlib import Path

from ament_index_python.packages import get_package_prefix


def executable(package: str, name: str) -> str:
    return str(Path(get_package_prefix(package)) / "lib" / package / name)
