"""The wire guard: its model against the analytic step response on the hot side of its margins,
each latch and what opens it again."""

import math

import numpy as np
import pytest
from scipy.signal import lsim

from sma_beam_model.catalog import load_model
from sma_beam_model.errors import ConfigError
from sma_beam_model.joule import JouleWires
from sma_beam_model.wire_guard import GuardTrip, WireGuard, WireGuardLimits

AMBIENT_C = 22.0
WIRES = JouleWires.from_eq5(load_model("paper-eq29").thermal, 0.01)


def guard(start_c=AMBIENT_C, **limits):
    return WireGuard(WIRES, AMBIENT_C, start_c, WireGuardLimits(**limits))


def test_the_model_is_the_joule_wire_on_the_hot_side_of_its_margins():
    """4 V held for 20 s, from the ambient: the positive wire follows m c T' = u^2/R - h A T
    (scipy's lsim of the same first-order system) with R, m c and h A each 5 % low and the
    ambient 1 K high; the negative wire stays at the (guard's) ambient."""
    wire = guard(cutoff_c=200.0, reenable_c=150.0)
    for _ in range(2000):
        wire.applied(4.0, 0.01)
    r, c, k = (WIRES.resistance_ohm * 0.95, WIRES.heat_capacity_j_k * 0.95, WIRES.cooling_per_s * 0.95)
    t = np.linspace(0.0, 20.0, 2001)
    _t, rise, _x = lsim(([1.0 / c], [1.0, k]), np.full_like(t, 16.0 / r), t)
    assert wire.modelled_c == pytest.approx(AMBIENT_C + 1.0 + rise[-1], rel=1e-9)
    assert wire.modelled_c > AMBIENT_C + WIRES.steady_temperature_k(4.0)[0] * (1 - math.exp(-WIRES.cooling_per_s * 20))


def test_passing_the_cutoff_latches_zero_until_the_model_has_cooled_below_reenable():
    wire = guard()
    trips = [wire.applied(8.0, 0.01) for _ in range(3000)]
    assert trips.count(GuardTrip.MODEL_OVER_TEMPERATURE) == 1 and wire.latched is GuardTrip.MODEL_OVER_TEMPERATURE
    first = trips.index(GuardTrip.MODEL_OVER_TEMPERATURE)
    assert wire.peak_c > 60.0
    cooling = 0
    while wire.latched is not None:
        wire.applied(0.0, 0.01)
        cooling += 1
    assert wire.modelled_c < 55.0 and cooling > 1 and first > 1


def test_a_stuck_reading_far_below_the_model_latches_after_its_time_and_an_implausible_one_at_once():
    wire = guard(start_c=30.0)
    now = 0.0
    while wire.latched is None:
        now += 0.01
        wire.applied(6.0, 0.01)
        wire.reading(30.0, now)  # stuck (an unplugged thermocouple reads its cold junction)
        assert now < 60.0
    assert wire.latched is GuardTrip.SENSOR_DISAGREES and 40.0 < wire.modelled_c < 60.0  # before the cutoff
    assert guard().reading(60.0 + 50.0 + 1.0, 0.0) is GuardTrip.SENSOR_DISAGREES
    assert guard().reading(math.nan, 0.0) is GuardTrip.SENSOR_DISAGREES


def test_a_reading_hotter_than_the_model_lifts_it_and_a_latch_opens_only_on_a_run_that_agrees():
    wire = guard()
    wire.reading(58.0, 0.0)
    assert wire.modelled_c == pytest.approx(58.0)  # the sensor shows it hotter: believed
    wire.reading(61.0, 0.01)
    assert wire.applied(0.0, 0.01) is GuardTrip.MODEL_OVER_TEMPERATURE
    now = 0.02
    while wire.modelled_c >= 55.0:
        wire.applied(0.0, 0.01)
        now += 0.01
    for k in range(9):
        wire.reading(wire.modelled_c - 1.0, now + k * 0.01)
        assert wire.latched is not None
    wire.reading(wire.modelled_c - 1.0, now + 0.1)
    assert wire.latched is None


def test_limits_are_checked():
    with pytest.raises(ConfigError, match="reenable_c"):
        WireGuardLimits(cutoff_c=55.0, reenable_c=55.0)
    with pytest.raises(ConfigError, match="margin"):
        WireGuardLimits(margin=0.9)
