"""plant.disturbance: each disturbance against a closed form on the plant, and refused by name
when it is bad."""

import math

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.plant import make_plant

NOISY = "physical-simulation"  # seeded sensor noise on all three readings


def plants(scenario, **disturbance):
    """The scenario's plant without and with the disturbances (the same seed)."""
    loaded = [load_scenario(scenario, {f"plant.disturbance.{k}": v for k, v in given.items()})
              for given in ({}, disturbance)]
    return [make_plant(s.scenario, s.models) for s in loaded], loaded[0]


def readings(plant, ticks, ts=0.01, voltage=0.0):
    out = []
    for _ in range(ticks):
        sensed = plant.measure()
        out.append((sensed.deflection_m, sensed.temperature_c, sensed.power_w))
        plant.advance(voltage, ts)
    return np.array(out)


def test_a_sensor_offset_adds_to_every_deflection_reading_and_nothing_else():
    (plain, offset), _ = plants(NOISY, sensor_offset_m=1e-4)
    clean, shifted = readings(plain, 200, voltage=1.0), readings(offset, 200, voltage=1.0)
    np.testing.assert_allclose(shifted[:, 0] - clean[:, 0], 1e-4, rtol=1e-9)
    np.testing.assert_array_equal(shifted[:, 1:], clean[:, 1:])


def test_a_constant_force_settles_the_beam_at_its_static_deflection():
    (_, forced), _ = plants("paper-simulation", force_static_m=2e-6)
    forced._beam.state[:] = 0.0
    forced.advance(0.0, 100.0)  # 14 of the beam's decay times (damping ratio 0.0026 at 8.2 Hz: 7.3 s)
    assert forced._beam.state[0] == pytest.approx(2e-6, rel=1e-6)


def test_a_step_force_acts_from_its_start_only():
    (plain, stepped), _ = plants("paper-simulation", force_static_m=1e-5, force_start_s=0.5)
    for plant in (plain, stepped):
        plant.advance(0.0, 0.5)
    np.testing.assert_array_equal(plain._beam.state, stepped._beam.state)
    for plant in (plain, stepped):
        plant.advance(0.0, 0.01)
    assert not np.array_equal(plain._beam.state, stepped._beam.state)


def test_an_impulse_adds_the_damped_oscillators_free_response_from_its_time():
    (plain, kicked), loaded = plants("paper-simulation", impulse_m_s=1e-3, impulse_time_s=0.3)
    a = loaded.models.deformation.A  # q'' = -k q - d q': omega_n^2 = k, 2 zeta omega_n = d
    omega, zeta = math.sqrt(-a[1, 0]), -a[1, 1] / (2 * math.sqrt(-a[1, 0]))
    damped = omega * math.sqrt(1 - zeta**2)
    for plant in (plain, kicked):
        plant.advance(0.0, 0.3)
    np.testing.assert_array_equal(plain._beam.state, kicked._beam.state)
    for step in range(1, 51):
        for plant in (plain, kicked):
            plant.advance(0.0, 0.01)
        t = 0.01 * step
        expected = 1e-3 / damped * math.exp(-zeta * omega * t) * math.sin(damped * t)
        assert kicked._beam.state[0] - plain._beam.state[0] == pytest.approx(expected, rel=1e-6, abs=1e-12)


def test_extra_noise_is_added_to_the_sensors_own_noise_which_stays_the_same():
    (plain, noisy), _ = plants(NOISY, extra_deflection_noise_m=1e-5, extra_temperature_noise_c=0.1)
    clean, extra = readings(plain, 4000), readings(noisy, 4000)
    added = extra - clean
    assert np.std(added[:, 0]) == pytest.approx(1e-5, rel=0.05)
    assert np.std(added[:, 1]) == pytest.approx(0.1, rel=0.05)
    assert abs(np.corrcoef(added[:, 0], added[:, 1])[0, 1]) < 0.05
    np.testing.assert_array_equal(added[:, 2], 0.0)


@pytest.mark.parametrize(("key", "value"), [
    ("sensor_offset_m", 1.0), ("force_static_m", float("nan")), ("impulse_m_s", 50.0),
    ("impulse_time_s", -1.0), ("force_start_s", float("inf")), ("extra_deflection_noise_m", -1e-6)])
def test_a_bad_disturbance_is_refused_naming_the_field(key, value):
    with pytest.raises(ConfigError) as error:
        load_scenario(NOISY, {f"plant.disturbance.{key}": value})
    assert error.value.field == f"plant.disturbance.{key}"
