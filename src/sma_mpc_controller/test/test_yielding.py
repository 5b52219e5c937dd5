"""A temperature floor out of reach yields to the damping for a while, then is tried again; an
upper limit never yields."""

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.design import mpc_design
from sma_beam_model.plant import make_plant
from sma_beam_model.run_figures import iae, settling_time_5pct_s
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.qp import INFINITY, MpcQp, QpSettings
from sma_mpc_controller.yielding import RETRY_AFTER_S, UNMET_K, YIELD_AFTER_S, FloorYield

TS = 0.01


def test_the_floor_yields_after_being_unmet_for_a_while_and_is_tried_again():
    floor = FloorYield(TS)
    ticks_to_yield = round(YIELD_AFTER_S / TS)
    assert not any(floor.observe(2 * UNMET_K) for _ in range(ticks_to_yield - 1))
    assert floor.observe(2 * UNMET_K) and floor.yields == 1  # unmet for YIELD_AFTER_S
    held = [floor.observe(0.0) for _ in range(round(RETRY_AFTER_S / TS))]
    assert all(held[:-1]) and not held[-1]  # tried again after RETRY_AFTER_S
    assert not floor.observe(2 * UNMET_K)  # and given the full time again before it yields


def test_a_floor_met_now_and_then_never_yields():
    floor = FloorYield(TS)
    ticks_to_yield = round(YIELD_AFTER_S / TS)
    for k in range(10 * ticks_to_yield):
        assert not floor.observe(2 * UNMET_K if k % ticks_to_yield else 0.0)
    assert floor.yields == 0


def test_only_the_floors_rows_are_lifted():
    loaded = load_scenario("paper-simulation")
    qp = MpcQp(mpc_design(loaded.scenario, loaded.models), QpSettings())
    groups = np.array(qp.slack_groups)[qp._slack_of_row]
    state = (np.array([1e-3, 0.0]), np.array([0.8, 28.0]))
    qp.update(*state)
    before = qp.row_upper.copy()
    qp.floor_yielded = True
    qp.update(*state)
    lifted = qp.row_upper == INFINITY
    assert np.all(lifted == (groups == "T lower")) and lifted.any()
    np.testing.assert_array_equal(qp.row_upper[~lifted], before[~lifted])  # T upper, P upper and lower kept


def _run(overrides):
    loaded = load_scenario("paper-simulation", overrides)
    scenario = loaded.scenario
    controller = MpcController(MpcConfig(scenario, loaded.models))
    closed = run_closed_loop(controller, make_plant(scenario, loaded.models), scenario.ticks)
    return scenario, closed


def test_a_wire_that_cools_30_percent_faster_than_eq5_is_still_damped():
    faster = {f"plant.mismatch.{wire}_wire.cooling": 0.3 for wire in ("positive", "negative")}
    scenario, closed = _run(faster)
    _, nominal = _run({})
    yielded = sum(tick.floor_yielded for tick in closed.ticks)
    assert yielded > 0.5 * scenario.ticks and not any(tick.floor_yielded for tick in nominal.ticks)
    # Before the floor could yield this case settled in 21.77 s with an IAE ratio of 0.999: no damping.
    settling = settling_time_5pct_s(closed.time_s, closed.deflection_m)
    assert settling < 16.0 and settling == pytest.approx(
        settling_time_5pct_s(nominal.time_s, nominal.deflection_m), abs=1.0)
    assert iae(closed.deflection_m, TS) < 1.05 * iae(nominal.deflection_m, TS)
    c = scenario.controller
    assert closed.temperature_c.max() <= c.temperature_max_c + 0.1  # the upper limits held
    assert closed.power_w.max() <= c.power_max_w + 0.02
