"""Topic names (relative, so a namespace or remap puts several beams on one graph) and their QoS.

Everything is reliable: the closed loop and the recorder must see every message (the recorder
counts drops). Publishers keep their last HISTORY_DEPTH samples as transient-local history: a
subscriber matched a moment late (the recorder, while discovery completes) still gets a run's
first samples, and a recorder starved of CPU for a while (seconds of a fast lockstep run) catches
up instead of losing them. The nodes' own subscriptions are volatile, so a controller that joins
late never acts on old measurements. /clock is the standard ROS clock topic.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TIP_DEFLECTION = "tip_deflection"
WIRE_TEMPERATURE = "wire_temperature"
WIRE_POWER = "wire_power"
VOLTAGE_COMMAND = "voltage_command"
MPC_DIAGNOSTICS = "mpc_diagnostics"
MPC_SETTINGS = "mpc_settings"
CLOCK = "/clock"

HISTORY_DEPTH = 5000  # samples; a few hundred bytes each
PUBLISHER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=HISTORY_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
SUBSCRIBER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)
RECORDER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=HISTORY_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The MPC's settings: rare, and a late subscriber (the recorder) must get every change.
SETTINGS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
