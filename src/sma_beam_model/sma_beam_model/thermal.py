"""The SMA wire's thermal model (eq. 4-6): Joule heating against convective cooling.

    m_w c_p T' = P - h_c A_c T,   P' = (2/R) u   (the paper's linearisation of P = u^2 / R),
    x_t = [P, T] ([W, K]) with T the wire temperature above ambient,  u [V].

Messages and parameters give temperatures in degC; `above_ambient_k` and `temperature_c` are the
one place where the conversion to and from "above ambient" happens.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .statespace import Matrix, StateSpace
from .typed_config import require

POWER, TEMPERATURE = 0, 1  # indices into the thermal state


@dataclass(frozen=True)
class WireParameters:
    """Physical parameters of eq. 4-5."""

    mass_kg: float  # m_w, mass of the heated wire
    specific_heat_j_kg_k: float  # c_p
    convection_w_m2_k: float  # h_c, heat convection coefficient
    surface_area_m2: float  # A_c, surface of the heated wire
    resistance_ohm: float  # R, taken as constant

    def __post_init__(self) -> None:
        for name in ("mass_kg", "specific_heat_j_kg_k", "surface_area_m2", "resistance_ohm"):
            require(getattr(self, name) > 0, name, f"must be positive, got {getattr(self, name)}")
        require(self.convection_w_m2_k >= 0, "convection_w_m2_k", "must be >= 0")


def thermal_model(p: WireParameters) -> StateSpace:
    """Continuous state space of eq. 5-6 from the physical parameters."""
    capacity = p.mass_kg * p.specific_heat_j_kg_k
    return eq5_model(p.resistance_ohm, capacity, p.convection_w_m2_k * p.surface_area_m2 / capacity)


def eq5_model(resistance_ohm: float, heat_capacity_j_k: float, cooling_per_s: float) -> StateSpace:
    """Eq. 5 of a wire of this resistance, heat capacity m_w c_p and cooling rate h_c A_c / (m_w c_p)."""
    a = [[0.0, 0.0], [1.0 / heat_capacity_j_k, -cooling_per_s]]
    b = [[2.0 / resistance_ohm], [0.0]]
    return StateSpace(np.array(a), np.array(b), np.eye(2))


@dataclass(frozen=True)
class ThermalFigures:
    """Derived figures of a continuous thermal model in the structure of eq. 5."""

    heat_capacity_j_k: float  # m_w c_p
    time_constant_s: float  # m_w c_p / (h_c A_c)
    wire_resistance_ohm: float  # R, from P' = (2/R) u
    steady_temperature_rise_k_w: float  # T/P at equilibrium, 1 / (h_c A_c)


def thermal_figures(model: StateSpace) -> ThermalFigures:
    """Heat capacity, time constant and resistance read off eq. 5's entries."""
    require(not model.is_discrete, "thermal", "thermal figures need the continuous model")
    a, b = model.A, model.B
    require(a[POWER, POWER] == 0 and a[POWER, TEMPERATURE] == 0 and b[TEMPERATURE, 0] == 0,
            "thermal", "thermal figures need eq. 5's structure (P' = (2/R) u, T' = a P - c T)")
    capacity = 1.0 / a[TEMPERATURE, POWER]
    cooling = -a[TEMPERATURE, TEMPERATURE]  # h_c A_c / (m_w c_p)
    return ThermalFigures(capacity, 1.0 / cooling, 2.0 / b[POWER, 0], 1.0 / (cooling * capacity))


def above_ambient_k(temperature_c: float, ambient_c: float) -> float:
    """The thermal model's temperature (above ambient) from a temperature in degC."""
    return temperature_c - ambient_c


def temperature_c(temperature_above_ambient_k: float | Matrix, ambient_c: float) -> float | Matrix:
    """Temperature in degC from the thermal model's temperature above ambient."""
    return temperature_above_ambient_k + ambient_c
