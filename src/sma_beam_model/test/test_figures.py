"""Physical parameters build eq. 2 and eq. 5, and the derived figures recover them."""

import math

import pytest

from sma_beam_model.deformation import BeamParameters, deformation_model, mode_figures
from sma_beam_model.errors import ConfigError
from sma_beam_model.thermal import (
    WireParameters,
    above_ambient_k,
    temperature_c,
    thermal_figures,
    thermal_model,
)

BEAM = BeamParameters(mass_kg=0.4, damping_n_s_m=0.109, stiffness_n_m=1061.2, force_per_volt_n_v=3.59e-4)
WIRE = WireParameters(mass_kg=8.0e-5, specific_heat_j_kg_k=837.0, convection_w_m2_k=150.0,
                      surface_area_m2=7.85e-5, resistance_ohm=1.1)


def test_deformation_model_has_eq2_entries():
    model = deformation_model(BEAM)
    assert model.A[1, 0] == pytest.approx(-BEAM.stiffness_n_m / BEAM.mass_kg)
    assert model.A[1, 1] == pytest.approx(-BEAM.damping_n_s_m / BEAM.mass_kg)
    assert model.B[1, 0] == pytest.approx(BEAM.force_per_volt_n_v / BEAM.mass_kg)


def test_mode_figures_recover_the_physical_parameters():
    figures = mode_figures(deformation_model(BEAM))
    omega = math.sqrt(BEAM.stiffness_n_m / BEAM.mass_kg)
    assert figures.natural_frequency_rad_s == pytest.approx(omega)
    assert figures.natural_frequency_hz == pytest.approx(omega / (2 * math.pi))
    zeta = BEAM.damping_n_s_m / (2 * math.sqrt(BEAM.stiffness_n_m * BEAM.mass_kg))
    assert figures.damping_ratio == pytest.approx(zeta)
    assert figures.static_gain_m_v == pytest.approx(BEAM.force_per_volt_n_v / BEAM.stiffness_n_m)


def test_thermal_figures_recover_the_physical_parameters():
    figures = thermal_figures(thermal_model(WIRE))
    capacity = WIRE.mass_kg * WIRE.specific_heat_j_kg_k
    assert figures.heat_capacity_j_k == pytest.approx(capacity)
    assert figures.time_constant_s == pytest.approx(capacity / (WIRE.convection_w_m2_k * WIRE.surface_area_m2))
    assert figures.wire_resistance_ohm == pytest.approx(WIRE.resistance_ohm)


def test_paper_eq29_figures(paper):
    # sqrt(2653) rad/s, 0.2727 / (2 sqrt(2653)), 1 / 0.02909 s, 2 / 1.830 ohm (eq. 29).
    deformation, thermal = mode_figures(paper.deformation), thermal_figures(paper.thermal)
    assert deformation.natural_frequency_hz == pytest.approx(8.1976, abs=1e-4)
    assert deformation.damping_ratio == pytest.approx(2.6472e-3, rel=1e-4)
    assert thermal.time_constant_s == pytest.approx(34.376, abs=1e-3)
    assert thermal.wire_resistance_ohm == pytest.approx(1.0929, abs=1e-4)


def test_degc_conversion_round_trips():
    assert above_ambient_k(50.0, 22.0) == 28.0
    assert above_ambient_k(55.0, 22.0) == 33.0
    assert temperature_c(28.0, 22.0) == 50.0


@pytest.mark.parametrize("field", ["mass_kg", "stiffness_n_m"])
def test_non_physical_beam_parameters_are_refused(field):
    values = {"mass_kg": 1.0, "damping_n_s_m": 0.1, "stiffness_n_m": 100.0, "force_per_volt_n_v": 1e-3}
    values[field] = -1.0
    with pytest.raises(ConfigError) as error:
        BeamParameters(**values)
    assert error.value.field == field
