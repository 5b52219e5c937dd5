"""Topic names (relative, so a namespace or remap puts several beams on one graph) and their QoS.

The QoS contract (REP-2003 where it speaks):

- tip_deflection, wire_temperature, wire_power: published reliable, volatile, keep last
  STREAM_DEPTH. The MPC subscribes best effort in real time; in lockstep reliable, and best effort
  as soon as a best-effort (sensor-data) publisher appears (sensor_subscription.py); the recorder
  subscribes reliable.
- voltage_command: published reliable, volatile, keep last STREAM_DEPTH; the plant (simulator,
  bridge) and the recorder subscribe reliable, volatile.
- mpc_diagnostics, /clock: published reliable, volatile, keep last STREAM_DEPTH.
- mpc_settings: published reliable, transient local, keep last 100; the recorder subscribes
  transient local (a late joiner gets every setting).

Streams are volatile: nobody joining late is handed old samples or, above all, old commands. The
depth of a reliable publisher is how far a reliable reader may fall behind before it loses samples:
STREAM_DEPTH lets the recorder, starved of CPU for a few seconds of a fast lockstep run, catch up.
The nodes' own subscriptions keep little history: a controller acts on the newest data only.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

TIP_DEFLECTION = "tip_deflection"
WIRE_TEMPERATURE = "wire_temperature"
WIRE_POWER = "wire_power"
VOLTAGE_COMMAND = "voltage_command"
MPC_DIAGNOSTICS = "mpc_diagnostics"
MPC_SETTINGS = "mpc_settings"
SHIELD_STATUS = "shield_status"
CLOCK = "/clock"

STREAM_DEPTH = 5000  # samples; a few hundred bytes each
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=STREAM_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
SUBSCRIBER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)
# What a best-effort sensor publisher is met with (rclpy's qos_profile_sensor_data, REP-2003).
SENSOR_DATA_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE)
# The MPC's sensor subscriptions in real time: the newest sample matters, a lost one costs a tick.
REALTIME_SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                                 durability=DurabilityPolicy.VOLATILE)
RECORDER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=STREAM_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
# The MPC's settings: rare, and a late subscriber (the recorder) must get every change.
SETTINGS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)


def publisher_qos(topic: str) -> QoSProfile:
    """What a publisher of `topic` (a name of this module, in any namespace) offers."""
    return SETTINGS_QOS if _base(topic) == MPC_SETTINGS else STREAM_QOS


def recorder_qos(topic: str) -> QoSProfile:
    """The recorder's subscription for `topic`: it matches what that topic's publisher offers."""
    return SETTINGS_QOS if _base(topic) == MPC_SETTINGS else RECORDER_QOS


def _base(topic: str) -> str:
    return topic.rsplit("/", 1)[-1]
