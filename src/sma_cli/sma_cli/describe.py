"""`sma describe`: a scenario's settings, its controller design and the models' physical figures."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from sma_beam_model.catalog import LoadedScenario
from sma_beam_model.config import to_mapping
from sma_beam_model.constraints import LinearConstraints
from sma_beam_model.deformation import mode_figures
from sma_beam_model.design import mpc_design
from sma_beam_model.statespace import StateSpace
from sma_beam_model.thermal import thermal_figures


def describe(loaded: LoadedScenario) -> dict[str, Any]:
    """The description as plain data (matrices as nested lists)."""
    scenario, models = loaded.scenario, loaded.models
    design = mpc_design(scenario, models)
    cost = design.cost
    figures: dict[str, Any] = {}
    if not models.deformation.is_discrete:
        figures["deformation"] = _floats(dataclasses.asdict(mode_figures(models.deformation)))
    if not models.thermal.is_discrete:
        figures["thermal"] = _floats(dataclasses.asdict(thermal_figures(models.thermal)))
    return {
        "scenario": to_mapping(scenario),
        "scenario_file": str(loaded.path),
        "model": {"name": models.name, "provenance": models.provenance,
                  "deformation_continuous": _model(models.deformation),
                  "thermal_continuous": _model(models.thermal)},
        "physical_figures": figures,
        "discrete": {"sample_time_s": scenario.sample_time_s,
                     "deformation": _model(design.deformation), "thermal": _model(design.thermal)},
        "cost": {"horizon": cost.horizon, "Q": cost.Q.tolist(), "R": cost.R.tolist(),
                 "K": cost.K.tolist(), "P_f": cost.P_f.tolist(), "H": cost.H.tolist(),
                 "G": cost.G.tolist()},
        "constraints": {"input": _constraints(design.input_limits),
                        "thermal": _constraints(design.thermal_limits)},
    }


def _floats(values: dict[str, Any]) -> dict[str, float]:
    return {key: float(value) for key, value in values.items()}


def _model(model: StateSpace) -> dict[str, Any]:
    return {"A": model.A.tolist(), "B": model.B.tolist(), "C": model.C.tolist(),
            "sample_time_s": model.sample_time_s}


def _constraints(limits: LinearConstraints) -> dict[str, Any]:
    """Rows and their groups (-1: a hard row among soft ones); A_aux with the Joule model only."""
    described = {"form": "A u <= b + E x0", "soft": limits.soft, "groups": list(limits.group_names),
                 "row_group": limits.group.tolist(), "A": limits.A.tolist(), "b": limits.b.tolist(),
                 "E": limits.E.tolist()}
    if limits.A_aux.shape[1]:
        described.update(form="A u + A_aux p <= b + E x0", A_aux=limits.A_aux.tolist())
    return described


def render_text(description: dict[str, Any]) -> str:
    """The description for a person: settings, figures, then every matrix."""
    lines: list[str] = []

    def section(title: str) -> None:
        lines.extend(["", f"== {title} =="])

    def settings(mapping: dict[str, Any], indent: str = "") -> None:
        for key, value in mapping.items():
            if isinstance(value, dict):
                lines.append(f"{indent}{key}:")
                settings(value, indent + "  ")
            else:
                lines.append(f"{indent}{key}: {value}")

    def matrix(name: str, value: Any) -> None:
        array = np.array(value, dtype=float)
        if array.size == 0:
            lines.append(f"{name}: (none)")
            return
        text = np.array2string(np.atleast_2d(array), max_line_width=130, threshold=100_000,
                               formatter={"float_kind": lambda x: f"{x: .5e}"})
        lines.append(f"{name} {array.shape}:")
        lines.extend("  " + row for row in text.splitlines())

    scenario = description["scenario"]
    lines.append(f"Scenario {scenario['name']}: {scenario['description']}")
    lines.append(f"(from {description['scenario_file']})")
    section("Settings")
    settings(scenario)
    section(f"Model {description['model']['name']}")
    lines.append(description["model"]["provenance"])
    for part in ("deformation", "thermal"):
        for key in ("A", "B"):
            matrix(f"{part} continuous {key}", description["model"][f"{part}_continuous"][key])
    section("Physical figures")
    settings(description["physical_figures"])
    discrete = description["discrete"]
    section(f"Discrete models (ZOH, Ts = {discrete['sample_time_s']} s)")
    for part in ("deformation", "thermal"):
        for key in ("A", "B", "C"):
            matrix(f"{part} {key}d", discrete[part][key])
    cost = description["cost"]
    section(f"Dual-mode cost (np = {cost['horizon']})")
    for key in ("Q", "R", "K", "P_f", "H", "G"):
        matrix(key, cost[key])
    for kind, limits in description["constraints"].items():
        section(f"{kind.capitalize()} constraints ({limits['form']}, "
                f"{'soft' if limits['soft'] else 'hard'}; groups: {', '.join(limits['groups']) or 'none'})")
        for key in ("A", "A_aux", "b", "E"):
            if key in limits:
                matrix(key, limits[key])
    return "\n".join(lines).lstrip("\n")
