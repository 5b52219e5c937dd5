"""The closed loop without ROS: controller core + eq. 29 models as the plant, against the open loop."""

import numpy as np
import pytest
from open_loop import run_open_loop

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import LinearPlant
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.safety import SafetyAction
from sma_mpc_controller.status import SolverStatus


def settling_time_s(trajectory) -> float:
    """Last time |y| exceeds 5 % of its initial value."""
    y = trajectory.deflection_m
    over = np.nonzero(np.abs(y) > 0.05 * abs(y[0]))[0]
    return float(trajectory.time_s[over[-1]]) if over.size else 0.0


# The eq. 29 models as the plant, exactly as the controller knows them.
NOISE_FREE_AT_TS = {"plant.kind": "linear", "plant.step_s": None, "plant.deflection_noise_m": 0.0,
                    "plant.temperature_noise_c": 0.0, "plant.power_noise_w": 0.0}


def run(name: str):
    loaded = load_scenario(name, NOISE_FREE_AT_TS)
    scenario = loaded.scenario
    controller = MpcController(MpcConfig(scenario, loaded.models))
    closed = run_closed_loop(controller, LinearPlant(scenario, loaded.models), scenario.ticks)
    opened = run_open_loop(LinearPlant(scenario, loaded.models), scenario.ticks, scenario.sample_time_s)
    return scenario, closed, opened, controller


@pytest.fixture(scope="module")
def simulation():
    return run("paper-simulation")


def test_paper_simulation_settles_faster_than_open_loop(simulation):
    _, closed, opened, _ = simulation
    assert settling_time_s(closed) < 0.8 * settling_time_s(opened)
    assert np.sum(np.abs(closed.deflection_m)) < np.sum(np.abs(opened.deflection_m))


def test_paper_simulation_first_inputs_saturate_at_8_volts(simulation):
    _, closed, _, _ = simulation
    assert np.all(np.abs(closed.voltage_v[:5]) == pytest.approx(8.0))
    assert np.max(np.abs(closed.voltage_v)) <= 8.0


def test_every_tick_solved_and_applied(simulation):
    _, closed, _, _ = simulation
    assert all(t.status is SolverStatus.SOLVED for t in closed.ticks)
    assert all(t.safety_action in (SafetyAction.NONE, SafetyAction.CLAMPED) for t in closed.ticks)


def test_temperature_and_power_stay_within_limits_wherever_the_slack_is_zero(simulation):
    scenario, closed, _, controller = simulation
    c = scenario.controller
    zero_slack = 0
    for k, tick in enumerate(closed.ticks[:-1]):
        slacks = controller.slacks(tick)
        if slacks.temperature_k > 1e-9 or slacks.power_w > 1e-9:
            continue
        zero_slack += 1
        p = controller.predict(tick)
        assert np.all(p.temperature_c >= c.temperature_min_c - 1e-6)
        assert np.all(p.temperature_c <= c.temperature_max_c + 1e-6)
        assert np.all(p.power_w >= c.power_min_w - 1e-6) and np.all(p.power_w <= c.power_max_w + 1e-6)
        # The plant is the model: the next measured values are the first predicted ones.
        assert c.temperature_min_c - 1e-6 <= closed.temperature_c[k + 1] <= c.temperature_max_c + 1e-6
        assert c.power_min_w - 1e-6 <= closed.power_w[k + 1] <= c.power_max_w + 1e-6
    assert zero_slack > 0.9 * len(closed.ticks)


def test_paper_experiment_settles_faster_than_open_loop():
    _, closed, opened, _ = run("paper-experiment")
    assert settling_time_s(closed) < settling_time_s(opened)
    assert np.max(np.abs(closed.voltage_v)) <= 7.0
