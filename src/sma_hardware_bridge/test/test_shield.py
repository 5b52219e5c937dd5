"""The shield: each trip gives 0 V at once (or, the watchdog, after its periods), and nothing else does."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sma_beam_model.errors import ConfigError
from sma_hardware_bridge.shield import Shield, ShieldLimits, Trip

TS = 0.001


def driving(voltage=5.0, now=10.0):
    shield = Shield(ShieldLimits(voltage_min_v=-6.0, voltage_max_v=6.0), TS)
    assert shield.command(voltage, now, now) is Trip.NONE
    assert shield.output(now) == voltage
    return shield


def test_commands_are_clamped_to_the_rigs_limits():
    shield = driving()
    shield.command(20.0, 10.001, 10.001)
    assert shield.output(10.001) == 6.0 and shield.clamped == 1 and shield.total_trips() == 0


@pytest.mark.parametrize(("voltage", "stamp", "trip"), [
    (math.nan, 10.0005, Trip.NON_FINITE), (math.inf, 10.0005, Trip.NON_FINITE), (1.0, math.nan, Trip.NON_FINITE),
    (1.0, 9.9995, Trip.OUT_OF_ORDER), (1.0, 10.001 - 4 * TS, Trip.OUT_OF_ORDER),
    (1.0, 10.0 + 3 * TS, Trip.FUTURE_STAMP),
])
def test_a_bad_command_gives_zero_at_once(voltage, stamp, trip):
    shield = driving()
    assert shield.command(voltage, stamp, 10.0005) is trip
    assert shield.output(10.0005) == 0.0 and shield.trips == {trip: 1}
    assert shield.command(2.0, 10.0008, 10.0008) is Trip.NONE and shield.output(10.0008) == 2.0  # drives again


def test_a_stale_stamped_command_gives_zero():
    shield = Shield(ShieldLimits(), TS)
    assert shield.command(1.0, 10.0, 10.0 + 3.5 * TS) is Trip.STALE_STAMP and shield.output(10.0035) == 0.0


def test_a_malformed_command_gives_zero():
    shield = driving()
    assert shield.malformed() is Trip.MALFORMED and shield.output(10.0) == 0.0


def test_the_watchdog_gives_zero_after_its_periods_and_counts_once():
    shield = driving()
    assert shield.output(10.0 + 2.99 * TS) == 5.0  # within 3 periods
    assert shield.output(10.0 + 3.01 * TS) == 0.0 and shield.trips == {Trip.WATCHDOG: 1}
    assert shield.output(10.1) == 0.0 and shield.trips == {Trip.WATCHDOG: 1}


def test_over_temperature_latches_until_below_the_reenable_level():
    shield = driving()
    shield.temperature(60.5, 10.0)
    assert shield.output(10.0) == 0.0 and shield.latched and shield.trips == {Trip.OVER_TEMPERATURE: 1}
    shield.command(5.0, 10.0005, 10.0005)
    shield.temperature(57.0, 10.0005)  # between re-enable (55) and cutoff (60): still latched
    assert shield.output(10.0005) == 0.0
    for _ in range(9):  # a run of readings below the re-enable level, one short
        shield.temperature(54.9, 10.0005)
    shield.temperature(300.0, 10.0005)  # an implausible one in between starts the run again
    for _ in range(9):
        shield.temperature(54.9, 10.0005)
    assert shield.latched
    shield.temperature(54.9, 10.0005)
    shield.command(5.0, 10.0006, 10.0006)
    assert shield.output(10.0006) == 5.0 and not shield.latched


def test_a_non_finite_temperature_latches_too():
    shield = driving()
    shield.temperature(math.nan, 10.0)
    assert shield.output(10.0) == 0.0 and shield.latched


def test_limits_are_checked():
    with pytest.raises(ConfigError, match="reenable_c"):
        ShieldLimits(cutoff_c=50.0, reenable_c=55.0)
    with pytest.raises(ConfigError, match="watchdog_periods"):
        ShieldLimits(watchdog_periods=0)


commands = st.tuples(st.floats(allow_nan=True, allow_infinity=True, width=64),
                     st.floats(-1.0, 1.0) | st.just(math.nan), st.floats(0.0, 0.01))


@given(st.lists(commands, max_size=40), st.floats(0.0, 100.0) | st.just(math.nan))
def test_the_output_is_always_within_the_limits_and_zero_while_latched(sequence, temperature):
    shield = Shield(ShieldLimits(voltage_min_v=-6.0, voltage_max_v=4.0), TS)
    now = 10.0
    for voltage, stamp_offset, dt in sequence:
        now += dt
        shield.command(voltage, now + stamp_offset * TS * 5, now)
        shield.temperature(temperature, now)
        out = shield.output(now)
        assert -6.0 <= out <= 4.0
        if shield.latched:
            assert out == 0.0
