"""The beam's deformation model (eq. 1-3): a point mass on a spring and damper, driven by voltage.

    m q'' + b q' + k q = c_d u,   x_d = [q, q'] ([m, m/s]),  u [V],  y_d = q [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .statespace import StateSpace
from .typed_config import require

DEFLECTION_OUTPUT = np.array([[1.0, 0.0]])


@dataclass(frozen=True)
class BeamParameters:
    """Physical parameters of eq. 1."""

    mass_kg: float  # m, equivalent mass of beam and actuators
    damping_n_s_m: float  # b, equivalent viscous damping
    stiffness_n_m: float  # k, equivalent stiffness
    force_per_volt_n_v: float  # c_d, voltage-to-force coefficient

    def __post_init__(self) -> None:
        require(self.mass_kg > 0, "mass_kg", f"must be positive, got {self.mass_kg}")
        require(self.damping_n_s_m >= 0, "damping_n_s_m", f"must be >= 0, got {self.damping_n_s_m}")
        require(self.stiffness_n_m > 0, "stiffness_n_m", f"must be positive, got {self.stiffness_n_m}")


def deformation_model(p: BeamParameters) -> StateSpace:
    """Continuous state space of eq. 2-3 from the physical parameters."""
    a = [[0.0, 1.0], [-p.stiffness_n_m / p.mass_kg, -p.damping_n_s_m / p.mass_kg]]
    b = [[0.0], [p.force_per_volt_n_v / p.mass_kg]]
    return StateSpace(np.array(a), np.array(b), DEFLECTION_OUTPUT)


@dataclass(frozen=True)
class ModeFigures:
    """Derived figures of a continuous second-order deformation model."""

    natural_frequency_rad_s: float
    natural_frequency_hz: float
    damping_ratio: float
    static_gain_m_v: float  # steady deflection per volt, -C A^-1 B


def mode_figures(model: StateSpace) -> ModeFigures:
    """Natural frequency, damping ratio and static gain of a continuous second-order model.

    From the characteristic polynomial s^2 - tr(A) s + det(A) = s^2 + 2 zeta w s + w^2, so it
    holds for a freely parameterised model too, not only eq. 2's form.
    """
    require(not model.is_discrete, "deformation", "mode figures need the continuous model")
    require(model.n_states == 2, "deformation", "mode figures need a second-order model")
    omega = math.sqrt(float(np.linalg.det(model.A)))
    zeta = -float(np.trace(model.A)) / (2 * omega)
    gain = float((-model.C @ np.linalg.solve(model.A, model.B))[0, 0])
    return ModeFigures(omega, omega / (2 * math.pi), zeta, gain)
