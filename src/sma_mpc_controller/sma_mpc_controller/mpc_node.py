"""`mpc_node`: the MPC as a lifecycle node. Thin: messages in, `MpcController.step()`, messages out.

configure builds the QP; only an active node publishes commands; deactivate and shutdown publish
0 V. One tick per new tip_deflection sample, as soon as the wire temperature and power of the
same sample are in too (when thermal limits need them), so that a lockstep run is
deterministic; a repeated deflection stamp gives no tick. A timer at Ts ticks when the data
falls silent after the first sample since activation, so the safety layer can give 0 V for
stale data.
"""

from __future__ import annotations

import math
from array import array
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.duration import Duration
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from sensor_msgs.msg import Temperature

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_common import topics
from sma_common.node_main import run_node
from sma_common.stamps import to_seconds
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower

from .config import MpcConfig
from .controller import MpcController, Prediction, TickResult
from .parameters import (
    MODEL_FILE_DESCRIPTION,
    SCENARIO_DESCRIPTION,
    ParameterSpec,
    ParameterValue,
    config_from_parameters,
    parameter_specs,
)
from .safety import Reading
from .sampling import sample_complete

DEFAULT_SCENARIO = "paper-simulation"
SILENCE_FACTOR = 1.5  # the timer ticks when no deflection came for this many periods
FINAL_COMMAND_ACK_TIMEOUT = Duration(seconds=3.0)


class MpcNode(LifecycleNode):
    def __init__(self, **kwargs: Any) -> None:
        super().__init__("mpc_node", **kwargs)
        # The scenario gives every other parameter its default, so it is declared first.
        scenario = self._declare_text("scenario", DEFAULT_SCENARIO, SCENARIO_DESCRIPTION)
        model_file = self._declare_text("model_file", "", MODEL_FILE_DESCRIPTION)
        loaded = load_scenario(scenario, model=model_file or None)
        self._specs = {spec.name: spec for spec in parameter_specs(loaded, scenario, model_file)}
        for spec in self._specs.values():
            if spec.name not in ("scenario", "model_file"):
                self.declare_parameter(spec.name, spec.default, _descriptor(spec))
        self.config = config_from_parameters(self._values())
        self._pending: MpcConfig | None = None
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.controller: MpcController | None = None
        self._active = False
        self._readings: dict[str, Reading | None] = {"deflection": None, "temperature": None, "power": None}
        self._deflection_stamp: Any = None
        self._ticked_stamp_s = -math.inf  # the deflection stamp of the last tick
        self._measuring = False  # a deflection arrived since activation
        self._last_tick_s = 0.0

    def _declare_text(self, name: str, default: str, description: str) -> str:
        spec = ParameterSpec(name, default, description, read_only=True)
        return str(self.declare_parameter(name, default, _descriptor(spec)).value)

    def _values(self) -> dict[str, ParameterValue]:
        return {name: self.get_parameter(name).value for name in self._specs}

    # -- parameters: validated as a whole; an invalid change is refused and nothing changes --------
    def _check_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        values = self._values()
        values.update({change.name: change.value for change in changes})
        try:
            self._pending = config_from_parameters(values)
        except ConfigError as error:
            self._pending = None
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, _changes: list[Parameter]) -> None:
        if self._pending is None:
            return
        self.config, self._pending = self._pending, None
        if self.controller is not None:
            self.controller.reconfigure(self.config)
            self.get_logger().info("parameters changed: QP rebuilt")

    # -- lifecycle -----------------------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.controller = MpcController(self.config)
        except (ConfigError, ValueError, RuntimeError) as error:
            self.get_logger().error(f"configure failed: {error}")
            return TransitionCallbackReturn.FAILURE
        self._command_pub = self.create_lifecycle_publisher(VoltageCommand, topics.VOLTAGE_COMMAND,
                                                            topics.PUBLISHER_QOS)
        self._diagnostics_pub = self.create_lifecycle_publisher(MpcDiagnostics, topics.MPC_DIAGNOSTICS,
                                                                topics.PUBLISHER_QOS)
        self._measurement_subscriptions = [
            self.create_subscription(TipDeflection, topics.TIP_DEFLECTION, self._on_deflection, topics.SUBSCRIBER_QOS),
            self.create_subscription(Temperature, topics.WIRE_TEMPERATURE, self._on_temperature,
                                     topics.SUBSCRIBER_QOS),
            self.create_subscription(WirePower, topics.WIRE_POWER, self._on_power, topics.SUBSCRIBER_QOS),
        ]
        self._silence_timer = self.create_timer(self.config.scenario.sample_time_s, self._on_silence)
        self.get_logger().info(f"configured: {self.config.scenario.name}, solver {self.config.solver}, "
                               f"np {self.config.scenario.controller.horizon}")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        assert self.controller is not None
        self.controller.reset()
        self._last_tick_s = self._now_s()
        deflection = self._readings["deflection"]
        if deflection is not None:  # a sample from before activation gets no tick
            self._ticked_stamp_s = deflection.stamp_s
        self._active = True
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = self._measuring = False
        self._publish_zero()
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._destroy_entities()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.stop_safely()
        return TransitionCallbackReturn.SUCCESS

    @property
    def finished(self) -> bool:
        return False  # runs until stopped

    def stop_safely(self) -> None:
        """0 V on the wire before the node goes (also from the SIGINT/SIGTERM path), and a wait until
        every subscriber has it: a process that exits at once can take an unsent sample with it."""
        if self._active:
            self._active = self._measuring = False
            self._publish_zero()
            self._command_pub.wait_for_all_acked(FINAL_COMMAND_ACK_TIMEOUT)

    def _destroy_entities(self) -> None:
        if self.controller is None:
            return
        for subscription in self._measurement_subscriptions:
            self.destroy_subscription(subscription)
        self.destroy_timer(self._silence_timer)
        self.destroy_lifecycle_publisher(self._command_pub)
        self.destroy_lifecycle_publisher(self._diagnostics_pub)
        self.controller = None

    # -- ticks ---------------------------------------------------------------------------------------
    def _on_deflection(self, msg: TipDeflection) -> None:
        self._readings["deflection"] = Reading(msg.deflection, to_seconds(msg.header.stamp))
        self._deflection_stamp = msg.header.stamp
        self._measuring = self._active
        self._tick_if_sample_complete()

    def _on_temperature(self, msg: Temperature) -> None:
        self._readings["temperature"] = Reading(msg.temperature, to_seconds(msg.header.stamp))
        self._tick_if_sample_complete()

    def _on_power(self, msg: WirePower) -> None:
        self._readings["power"] = Reading(msg.power, to_seconds(msg.header.stamp))
        self._tick_if_sample_complete()

    def _tick_if_sample_complete(self) -> None:
        r = self._readings
        if sample_complete(r["deflection"], r["temperature"], r["power"], self._ticked_stamp_s,
                           self.config.scenario.controller.has_thermal_limits):
            self._tick()

    def _on_silence(self) -> None:
        now = self._now_s()
        if self._measuring and now - self._last_tick_s > SILENCE_FACTOR * self.config.scenario.sample_time_s:
            self._tick()

    def _tick(self) -> None:
        if not self._active or self.controller is None:
            return
        self._last_tick_s = now = self._now_s()
        if self._readings["deflection"] is not None:
            self._ticked_stamp_s = self._readings["deflection"].stamp_s
        r = self._readings
        result = self.controller.step(now, r["deflection"], r["temperature"], r["power"])
        stamp = self._deflection_stamp or self.get_clock().now().to_msg()
        command = VoltageCommand(voltage=result.voltage)
        command.header.stamp = stamp
        self._command_pub.publish(command)
        self._diagnostics_pub.publish(_diagnostics(result, self.controller.predict(result), self.config.solver, stamp))

    def _publish_zero(self) -> None:
        if self.controller is None:
            return
        command = VoltageCommand(voltage=0.0)
        command.header.stamp = self.get_clock().now().to_msg()
        self._command_pub.publish(command)

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(name=spec.name, description=spec.description, read_only=spec.read_only)
    if spec.range is not None:
        low, high = spec.range
        if isinstance(spec.default, int) and not isinstance(spec.default, bool):
            descriptor.type = ParameterType.PARAMETER_INTEGER
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
        else:
            descriptor.type = ParameterType.PARAMETER_DOUBLE
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high))]
    return descriptor


def _diagnostics(result: TickResult, prediction: Prediction | None, solver: str, stamp: Any) -> MpcDiagnostics:
    msg = MpcDiagnostics(
        status=int(result.status), status_name=result.status.name, solver_name=solver,
        iterations=int(result.iterations), solve_time=result.solve_time_s, tick_time=result.tick_time_s,
        objective=result.objective, slack_temperature=result.slack_temperature_k,
        slack_power=result.slack_power_w, planned_voltage=result.planned_voltage, voltage=result.voltage,
        safety_action=int(result.safety_action), fallback_active=result.fallback_active,
        deadline_misses=result.deadline_misses)
    msg.header.stamp = stamp
    if prediction is not None:
        # array('d') is the generated setters' fast path: no per-element type check.
        msg.predicted_deflection = array("d", prediction.deflection_m.tobytes())
        msg.predicted_temperature = array("d", prediction.temperature_c.tobytes())
        msg.predicted_power = array("d", prediction.power_w.tobytes())
    return msg


def main(args: list[str] | None = None) -> None:
    run_node(MpcNode, args)
