"""What our bags hold: the recorded topics and their types, and a rosbags type store that knows
the sma_interfaces messages (read from the installed .msg files) beside the standard ones."""

from __future__ import annotations

import struct
from functools import cache
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from sma_common import topics
from sma_common.sensors import SENSOR_TYPES
from sma_common.stamps import NANOSECONDS_PER_SECOND

TOPIC_TYPES = {
    **SENSOR_TYPES,
    topics.VOLTAGE_COMMAND: "sma_interfaces/msg/VoltageCommand",
    topics.MPC_DIAGNOSTICS: "sma_interfaces/msg/MpcDiagnostics",
    topics.MPC_SETTINGS: "sma_interfaces/msg/ControllerSettings",
    topics.SHIELD_STATUS: "sma_interfaces/msg/ShieldStatus",
    topics.CLOCK: "rosgraph_msgs/msg/Clock",
}
# The two bags of a run: the closed loop, and the open-loop (u = 0) reference.
CLOSED, OPEN = "closed_loop", "open_loop"
PHASES = (CLOSED, OPEN)
# Keys of the bag's metadata custom_data (rosbag2 format 9).
SCENARIO_KEY = "sma.scenario"  # the scenario file (YAML) the run was made with
MODEL_KEY = "sma.model"  # its model file (YAML), so that a bag needs nothing beside it
RUN_KEY = "sma.run"  # closed_loop or open_loop
RECORDER_KEY = "sma.recorder"  # JSON: messages received and dropped per topic
# The MCAP metadata record, written first, with the run's own data (scenario, model, phase): under
# the data section's CRC, so it, not metadata.yaml, is what readers believe.
RUN_METADATA = "sma"


@cache
def typestore() -> Typestore:
    """Jazzy's standard types plus sma_interfaces, from the package's installed message files."""
    store = get_typestore(Stores.ROS2_JAZZY)
    message_dir = Path(get_package_share_directory("sma_interfaces")) / "msg"
    types = {}
    for path in sorted(message_dir.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"sma_interfaces/msg/{path.stem}"))
    store.register(types)
    return store


def offered_qos(profile: QoSProfile) -> Qos:
    """An rclpy QoS profile as the bag records a publisher's offered QoS (rosbag2's
    offered_qos_profiles, so that `ros2 bag play` offers it again)."""
    def time(duration: Duration) -> QosTime:
        seconds, nanoseconds = divmod(duration.nanoseconds, NANOSECONDS_PER_SECOND)
        return QosTime(seconds, nanoseconds)

    return Qos(QosHistory(int(profile.history)), profile.depth, QosReliability(int(profile.reliability)),
               QosDurability(int(profile.durability)), time(profile.deadline), time(profile.lifespan),
               QosLiveliness(int(profile.liveliness)), time(profile.liveliness_lease_duration),
               profile.avoid_ros_namespace_conventions)


def stamp_ns(cdr: bytes) -> int:
    """The leading builtin_interfaces/Time of a serialised message (every recorded type starts with
    one: header.stamp, or Clock.clock) in nanoseconds."""
    little_endian = cdr[1] == 1  # CDR encapsulation: 0x0001 little endian, 0x0000 big endian
    sec, nanosec = struct.unpack("<iI" if little_endian else ">iI", cdr[4:12])
    return int(sec) * NANOSECONDS_PER_SECOND + int(nanosec)
