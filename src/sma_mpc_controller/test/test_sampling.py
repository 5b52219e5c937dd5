"""The sample gate: a tick per complete sample, at most one per half period, bad stamps refused on arrival."""

import math

import pytest

from sma_mpc_controller.measurements import Reading
from sma_mpc_controller.sampling import SampleGate

TS = 0.01


def gate(thermal_needed=True):
    return SampleGate(TS, future_tolerance_s=2 * TS, thermal_needed=thermal_needed)


def offer(g, stamp, now=None, sensors=("temperature", "power", "deflection")):
    now = stamp if now is None else now
    return [g.receive(name, Reading(1.0, stamp), now) for name in sensors]


def test_a_tick_waits_for_the_whole_sample_and_never_repeats_one():
    g = gate()
    offer(g, 2.0, sensors=("deflection",))
    assert not g.tick_due()  # this sample's T and P are not in yet
    offer(g, 2.0, sensors=("temperature",))
    assert not g.tick_due()
    offer(g, 2.0, sensors=("power",))
    assert g.tick_due()
    g.mark_ticked()
    assert not g.tick_due()  # ticked already
    offer(g, 2.0)  # the same stamps again
    assert not g.tick_due()
    offer(g, 2.0 + TS, sensors=("deflection", "temperature"))
    assert not g.tick_due()  # the power held is the previous sample's
    offer(g, 2.0 + TS, sensors=("power",))
    assert g.tick_due()


def test_without_thermal_limits_the_deflection_alone_makes_a_sample():
    g = gate(thermal_needed=False)
    offer(g, 1.0, sensors=("deflection",))
    assert g.tick_due()


def test_a_flood_of_new_stamps_ticks_at_most_once_per_half_period():
    g = gate()
    ticks = 0
    for k in range(1000):  # 1000 samples 1/100 of a period apart, all within the future tolerance
        offer(g, 1.0 + k * TS / 100, now=1.0 + k * TS / 100)
        if g.tick_due():
            ticks += 1
            g.mark_ticked()
    assert ticks == pytest.approx(1000 / 100 / 0.5, abs=1)


def test_a_flood_of_new_deflection_stamps_ticks_once_per_sample_of_the_thermal_sensors():
    g = gate()
    ticks = 0
    for k in range(1000):  # the plant samples every period, a flood sends 25 deflections per period
        now = 1.0 + k * TS / 25
        sensors = ("temperature", "power", "deflection") if k % 25 == 0 else ("deflection",)
        offer(g, now, sensors=sensors)
        if g.tick_due():
            ticks += 1
            g.mark_ticked()
    assert ticks == 1000 // 25


def test_a_tick_between_a_samples_thermal_readings_and_its_deflection_does_not_delay_the_next():
    g = gate()
    offer(g, 1.0)
    g.mark_ticked()
    offer(g, 1.0 + TS, sensors=("temperature", "power"))
    g.mark_ticked()  # e.g. the silence timer, before this sample's deflection came
    offer(g, 1.0 + TS, sensors=("deflection",))
    assert g.tick_due()


@pytest.mark.parametrize("bad_stamp", [1.0 + 2 * TS + 1e-6, 2.1e9, math.nan, math.inf, -math.inf])
def test_a_future_or_non_finite_stamp_is_refused_and_does_not_hide_later_samples(bad_stamp):
    g = gate()
    offer(g, 1.0)
    g.mark_ticked()
    assert offer(g, bad_stamp, now=1.0) == [False, False, False]
    assert g.rejected_stamps == (0 if bad_stamp < 1.0 else 3)  # -inf: merely older than what is held
    assert not g.tick_due()
    offer(g, 1.0 + TS)  # the next good sample
    assert g.tick_due()
    assert g.measurements.deflection == Reading(1.0, 1.0 + TS)


def test_a_stamp_within_the_tolerance_is_accepted():
    g = gate()
    assert offer(g, 1.0 + 2 * TS, now=1.0) == [True, True, True]  # e.g. /clock not yet processed


def test_a_reading_no_newer_than_the_held_one_is_dropped_and_cannot_replace_it():
    g = gate()
    offer(g, 2.0)
    assert offer(g, 2.0) == [False, False, False]  # repeats
    assert offer(g, 1.5, now=2.0) == [False, False, False]  # late
    assert g.measurements.deflection == Reading(1.0, 2.0) and g.rejected_stamps == 0


def test_reset_forgets_what_was_held():
    g = gate()
    offer(g, 2.0)
    g.mark_ticked()
    g.reset()
    assert g.measurements.deflection is None
    offer(g, 1.0)  # time restarted (a new run): ticks again
    assert g.tick_due()
