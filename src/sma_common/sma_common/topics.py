"""Topic names (relative, so a namespace or remap puts several beams on one graph) and their QoS.

Measurements and commands are reliable: the closed loop and the recorder must see every message
(the recorder counts drops). The writers keep 100 samples for resending, enough for a recorder
that lags a moment behind a fast lockstep run; the recorder's own queue is deeper still. /clock
is the standard ROS clock topic.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TIP_DEFLECTION = "tip_deflection"
WIRE_TEMPERATURE = "wire_temperature"
WIRE_POWER = "wire_power"
VOLTAGE_COMMAND = "voltage_command"
MPC_DIAGNOSTICS = "mpc_diagnostics"
CLOCK = "/clock"

CONTROL_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
DIAGNOSTICS_QOS = CONTROL_QOS
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE)
RECORDER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
