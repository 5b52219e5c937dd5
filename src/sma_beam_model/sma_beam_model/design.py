"""Everything the MPC of Sect. 3.5 needs, built once for a scenario and its models."""

from __future__ import annotations

from dataclasses import dataclass

from .constraints import LinearConstraints, input_constraints, state_constraints
from .cost import DualModeCost, dual_mode_cost
from .discretize import at_sample_time
from .joule import JouleLimits, JouleWires
from .model_file import BeamModels
from .prediction import prediction_matrices
from .scenario import Scenario, ThermalKind
from .statespace import Matrix, StateSpace
from .thermal import above_ambient_k

THERMAL_STATE_NAMES = ["P", "T"]


@dataclass(frozen=True)
class MpcDesign:
    """Discrete models, the dual-mode cost and the constraint rows of one controller design."""

    deformation: StateSpace  # discrete at the scenario's Ts
    thermal: StateSpace  # discrete at the scenario's Ts
    cost: DualModeCost  # eq. 12-16, from the deformation model
    deformation_prediction: tuple[Matrix, Matrix]  # M_d, N_d
    thermal_prediction: tuple[Matrix, Matrix]  # M_t, N_t
    voltage_limits: tuple[float, float]  # u_min, u_max [V]
    input_limits: LinearConstraints  # hard, eq. 18 left: the same box as rows
    thermal_limits: LinearConstraints  # soft or hard, eq. 18 right; no rows without limits
    joule: JouleLimits | None  # thermal.kind joule: `thermal_limits` are its rows


def mpc_design(scenario: Scenario, models: BeamModels) -> MpcDesign:
    """Discretise both models at Ts and assemble cost and constraints (eq. 9-19)."""
    ts, c = scenario.sample_time_s, scenario.controller
    deformation = at_sample_time(models.deformation, ts, "deformation")
    thermal = at_sample_time(models.thermal, ts, "thermal")
    q = c.output_weight * deformation.C.T @ deformation.C
    cost = dual_mode_cost(deformation, q, [[c.input_weight]], c.horizon)
    m_t, n_t = prediction_matrices(thermal, c.horizon)
    ambient = scenario.ambient_temperature_c

    def relative(limit: float | None) -> float | None:
        return None if limit is None else above_ambient_k(limit, ambient)

    joule = None
    if scenario.thermal.kind is ThermalKind.JOULE:
        joule = JouleLimits(JouleWires.from_eq5(models.thermal, ts), c.horizon, relative(c.temperature_min_c),
                            relative(c.temperature_max_c), (c.voltage_min_v, c.voltage_max_v))
        thermal_limits = joule.rows(c.soft_state_limits)
    else:
        thermal_limits = state_constraints(
            m_t, n_t,
            lower=[c.power_min_w, relative(c.temperature_min_c)],
            upper=[c.power_max_w, relative(c.temperature_max_c)],
            names=THERMAL_STATE_NAMES,
            soft=c.soft_state_limits,
        )
    inputs = input_constraints(c.horizon, c.voltage_min_v, c.voltage_max_v)
    return MpcDesign(deformation=deformation, thermal=thermal, cost=cost,
                     deformation_prediction=prediction_matrices(deformation, c.horizon),
                     thermal_prediction=(m_t, n_t), voltage_limits=(c.voltage_min_v, c.voltage_max_v),
                     input_limits=inputs, thermal_limits=thermal_limits, joule=joule)

