"""Plant models: exact integration, seeded noise, and the physical plant's Joule heating."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import LinearPlant, PhysicalPlant, make_plant
from sma_beam_model.scenario import PlantKind, PlantMismatch

QUIET = {"plant.deflection_noise_m": 0.0, "plant.temperature_noise_c": 0.0, "plant.power_noise_w": 0.0}


def scenario(**overrides):
    return load_scenario("paper-simulation", {**QUIET, **overrides})


def test_linear_plant_matches_an_ode_solver_under_held_voltages():
    loaded = scenario()
    plant = LinearPlant(loaded.scenario, loaded.models)
    a_d, b_d = loaded.models.deformation.A, loaded.models.deformation.B[:, 0]
    a_t, b_t = loaded.models.thermal.A, loaded.models.thermal.B[:, 0]
    x = np.concatenate([plant.deformation_state, plant.thermal_state])
    for voltage in (8.0, -8.0, 3.0, 0.0):
        plant.advance(voltage, 0.01)

        def rhs(_t, z, u=voltage):
            return np.concatenate([a_d @ z[:2] + b_d * u, a_t @ z[2:] + b_t * u])

        x = solve_ivp(rhs, (0, 0.01), x, rtol=1e-12, atol=1e-15, method="DOP853").y[:, -1]
        np.testing.assert_allclose(plant.deformation_state, x[:2], rtol=1e-7, atol=1e-12)
        np.testing.assert_allclose(plant.thermal_state, x[2:], rtol=1e-9, atol=1e-12)
    assert plant.time_s == pytest.approx(0.04)


def test_a_finer_plant_step_gives_the_same_exact_trajectory():
    coarse, fine = scenario(**{"plant.step_s": None}), scenario(**{"plant.step_s": 0.001})
    plants = [LinearPlant(s.scenario, s.models) for s in (coarse, fine)]
    for plant in plants:
        for voltage in (8.0, -5.0, 2.0):
            plant.advance(voltage, 0.01)
    np.testing.assert_allclose(plants[0].deformation_state, plants[1].deformation_state, rtol=1e-9)
    np.testing.assert_allclose(plants[0].thermal_state, plants[1].thermal_state, rtol=1e-12)


def test_sensor_noise_is_seeded():
    def readings(seed):
        loaded = load_scenario("paper-simulation", {"plant.seed": seed})
        plant = LinearPlant(loaded.scenario, loaded.models)
        return [plant.measure() for _ in range(5)]

    assert readings(3) == readings(3)
    assert readings(3) != readings(4)
    noisy = readings(3)
    assert np.std([r.deflection_m for r in noisy]) > 0


def test_physical_plant_heats_only_the_wire_on_its_side_by_u_squared_over_r():
    loaded = scenario(**{"plant.kind": "physical"})
    plant = make_plant(loaded.scenario, loaded.models)
    assert isinstance(plant, PhysicalPlant)
    start = plant.wire_temperatures_k.copy()
    plant.advance(8.0, 1.0)
    resistance = 2 / 1.830
    assert plant.measure().power_w == pytest.approx(64 / resistance)
    assert plant.wire_temperatures_k[0] > start[0] and plant.wire_temperatures_k[1] < start[1]
    # First-order step response: T(t) = T0 e^{-ct} + (a P / c)(1 - e^{-ct}) with eq. 29's a and c.
    a, c = 1.004, 0.02909
    expected = start[0] * np.exp(-c) + a * (64 / resistance) / c * (1 - np.exp(-c))
    assert plant.wire_temperatures_k[0] == pytest.approx(expected, rel=1e-9)
    plant.advance(-8.0, 1.0)
    assert plant.measure().temperature_c == pytest.approx(22.0 + max(plant.wire_temperatures_k))


def test_the_plant_refuses_a_non_finite_voltage_and_a_partial_step():
    loaded = scenario()
    plant = LinearPlant(loaded.scenario, loaded.models)
    with pytest.raises(ValueError, match="finite"):
        plant.advance(float("nan"), 0.01)
    with pytest.raises(ValueError, match="whole number"):
        plant.advance(1.0, 0.0015)


def test_make_plant_follows_the_scenario():
    assert isinstance(make_plant(scenario().scenario, scenario().models), LinearPlant)
    assert scenario(**{"plant.kind": "physical"}).scenario.plant.kind is PlantKind.PHYSICAL


PHYSICAL = {**QUIET, "plant.kind": "physical", "initial.deflection_m": 0.0, "initial.temperature_c": None}


def _physical(**overrides):
    loaded = load_scenario("physical-simulation", {**PHYSICAL, **overrides})
    return PhysicalPlant(loaded.scenario, loaded.models), loaded


def test_each_wire_mismatch_changes_that_wire_as_its_parameter_says():
    from sma_beam_model.thermal import thermal_figures

    _, loaded = _physical()
    figures = thermal_figures(loaded.models.thermal)
    for key, value in (("resistance", -0.2), ("heat_capacity", 0.25), ("cooling", -0.3)):
        plant, _ = _physical(**{f"plant.mismatch.negative_wire.{key}": value})
        plant.advance(-4.0, 1.0)  # heats the negative wire only
        resistance = figures.wire_resistance_ohm * (1 + value * (key == "resistance"))
        capacity = figures.heat_capacity_j_k * (1 + value * (key == "heat_capacity"))
        cooling = (1 + value * (key == "cooling")) / figures.time_constant_s
        # An independent closed form: T(t) = P / (h A) (1 - exp(-c t)), h A = c m c_p.
        expected = 16.0 / resistance / (cooling * capacity) * -np.expm1(-cooling * 1.0)
        assert plant.wire_temperatures_k[1] == pytest.approx(expected, rel=1e-9), key
        assert plant.wire_temperatures_k[0] == 0.0  # the positive wire is its own, untouched
        assert plant.measure().power_w == pytest.approx(16.0 / resistance, rel=1e-12)


def test_the_ambient_offset_moves_the_true_ambient():
    plant, loaded = _physical(**{"plant.mismatch.ambient_k": 5.0})
    assert plant.measure().temperature_c == loaded.scenario.ambient_temperature_c + 5.0


def test_the_beam_mismatch_changes_its_gain_frequency_and_damping():
    from sma_beam_model.plant import true_beam

    loaded = scenario()
    model = loaded.models.deformation
    mismatch = PlantMismatch(deformation_gain=0.1, natural_frequency=-0.2, damping=0.5)
    true = true_beam(loaded.models, mismatch)
    def static_gain(m):
        return -m.B[1, 0] / m.A[1, 0]

    def damping_ratio(pole):
        return -pole.real / np.abs(pole)

    poles, true_poles = np.linalg.eigvals(model.A), np.linalg.eigvals(true.A)
    assert static_gain(true) == pytest.approx(1.1 * static_gain(model), rel=1e-12)
    assert np.abs(true_poles[0]) == pytest.approx(0.8 * np.abs(poles[0]), rel=1e-12)  # |pole| = omega_n
    assert damping_ratio(true_poles[0]) == pytest.approx(1.5 * damping_ratio(poles[0]), rel=1e-9)


@pytest.mark.parametrize(("key", "value", "field"), [
    ("plant.mismatch.positive_wire.resistance", -1.0, "plant.mismatch.positive_wire.resistance"),
    ("plant.mismatch.natural_frequency", float("nan"), "plant.mismatch.natural_frequency"),
    ("plant.mismatch.ambient_k", 80.0, "plant.mismatch.ambient_k")])
def test_a_bad_mismatch_is_refused_naming_the_field(key, value, field):
    from sma_beam_model.errors import ConfigError

    with pytest.raises(ConfigError) as error:
        load_scenario("physical-simulation", {key: value})
    assert error.value.field == field


def test_the_linear_plant_refuses_wires_that_differ():
    from sma_beam_model.errors import ConfigError

    with pytest.raises(ConfigError) as error:
        scenario(**{"plant.mismatch.positive_wire.cooling": 0.3})
    assert error.value.field == "plant.mismatch.negative_wire" and "one thermal state" in error.value.problem
    loaded = scenario(**{f"plant.mismatch.{wire}_wire.cooling": 0.3 for wire in ("positive", "negative")})
    plant = LinearPlant(loaded.scenario, loaded.models)
    plant.thermal_state[:] = [0.0, 10.0]
    plant.advance(0.0, 1.0)  # no heating: T decays at the true cooling rate
    cooling = -loaded.models.thermal.A[1, 1] * 1.3
    assert plant.thermal_state[1] == pytest.approx(10.0 * np.exp(-cooling), rel=1e-9)
