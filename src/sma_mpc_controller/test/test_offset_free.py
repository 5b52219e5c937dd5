"""controller.offset_free: a deflection offset estimated, not held off with a DC voltage; and the
plant's disturbances, which the MPC sees only through its sensors."""

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import make_plant
from sma_beam_model.run_figures import settling_time_5pct_s
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.measurements import Measurements

SCENARIO = "physical-simulation"  # Joule wires: a DC voltage heats one of them
OFFSET_M = 1e-4


def run(overrides):
    loaded = load_scenario(SCENARIO, overrides)
    controller = MpcController(MpcConfig(loaded.scenario, loaded.models))
    closed = run_closed_loop(controller, make_plant(loaded.scenario, loaded.models), loaded.scenario.ticks)
    return closed, controller


def steady_voltage(closed):
    """The mean voltage over the run's last 5 s (the beam settled)."""
    return float(np.mean([tick.voltage for tick in closed.ticks[-500:]]))


def test_with_a_sensor_offset_the_steady_voltage_is_zero_only_offset_free():
    offset = {"plant.disturbance.sensor_offset_m": OFFSET_M}
    plain, _ = run(offset)
    free, controller = run({**offset, "controller.offset_free": True})
    assert abs(steady_voltage(plain)) > 0.05  # the offset held off by a DC voltage: 0.12 V
    assert abs(steady_voltage(free)) < 0.01
    assert controller._deformation.offset_m == pytest.approx(OFFSET_M, rel=0.05)


def test_offset_free_does_not_slow_the_damping_of_an_undisturbed_beam():
    settling = [settling_time_5pct_s(closed.time_s, closed.deflection_m)
                for closed, _ in (run({}), run({"controller.offset_free": True}))]
    assert settling[1] <= 1.02 * settling[0]


@pytest.mark.parametrize("key", ["sensor_offset_m", "force_static_m", "impulse_m_s", "extra_deflection_noise_m"])
def test_the_mpc_never_sees_a_disturbance_but_through_the_plant(key):
    value = {"impulse_m_s": 1e-3}.get(key, 1e-5)
    plain = load_scenario(SCENARIO)
    disturbed = load_scenario(SCENARIO, {f"plant.disturbance.{key}": value})
    controllers = [MpcController(MpcConfig(s.scenario, s.models)) for s in (plain, disturbed)]
    np.testing.assert_array_equal(controllers[0].qp.P, controllers[1].qp.P)
    np.testing.assert_array_equal(controllers[0].qp.A, controllers[1].qp.A)
    plant = make_plant(disturbed.scenario, disturbed.models)
    for k in range(50):  # the same readings give the same commands
        sensed = plant.measure()
        now = k * plain.scenario.sample_time_s
        ticks = [c.step(now, Measurements.at(now, sensed.deflection_m, sensed.temperature_c, sensed.power_w))
                 for c in controllers]
        assert ticks[0].voltage == ticks[1].voltage
        plant.advance(ticks[0].voltage, plain.scenario.sample_time_s)
