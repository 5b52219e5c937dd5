"""`sma describe`: a scenario's settings, its controller design and the models' physical figures."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from sma_beam_model.catalog import LoadedScenario
from sma_beam_model.constraints import LinearConstraints
from sma_beam_model.deformation import mode_figures
from sma_beam_model.design import mpc_design
from sma_beam_model.statespace import StateSpace
from sma_beam_model.thermal import thermal_figures
from sma_beam_model.typed_config import to_mapping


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
    scenario = description["scenario"]
    model = description["model"]
    discrete = description["discrete"]
    cost = description["cost"]
    lines = [f"Scenario {scenario['name']}: {scenario['description']}", f"(from {description['scenario_file']})",
             *_section("Settings"), *_settings_lines(scenario),
             *_section(f"Model {model['name']}"), model["provenance"]]
    for part in ("deformation", "thermal"):
        for key in ("A", "B"):
            lines += _matrix_lines(f"{part} continuous {key}", model[f"{part}_continuous"][key])
    lines += [*_section("Physical figures"), *_settings_lines(description["physical_figures"]),
              *_section(f"Discrete models (ZOH, Ts = {discrete['sample_time_s']} s)")]
    for part in ("deformation", "thermal"):
        for key in ("A", "B", "C"):
            lines += _matrix_lines(f"{part} {key}d", discrete[part][key])
    lines += _section(f"Dual-mode cost (np = {cost['horizon']})")
    for key in ("Q", "R", "K", "P_f", "H", "G"):
        lines += _matrix_lines(key, cost[key])
    for kind, limits in description["constraints"].items():
        lines += _section(f"{kind.capitalize()} constraints ({limits['form']}, "
                          f"{'soft' if limits['soft'] else 'hard'}; groups: {', '.join(limits['groups']) or 'none'})")
        for key in ("A", "A_aux", "b", "E"):
            if key in limits:
                lines += _matrix_lines(key, limits[key])
    return "\n".join(lines)


def _section(title: str) -> list[str]:
    return ["", f"== {title} =="]


def _settings_lines(mapping: dict[str, Any], indent: str = "") -> list[str]:
    """`key: value` lines, nested mappings indented under their key."""
    lines: list[str] = []
    for key, value in mapping.items():
        if isinstance(value, dict):
            lines += [f"{indent}{key}:", *_settings_lines(value, indent + "  ")]
        else:
            lines.append(f"{indent}{key}: {value}")
    return lines


def _matrix_lines(name: str, value: Any) -> list[str]:
    """`name (shape):` and the matrix's rows, or `name: (none)` for an empty one."""
    array = np.array(value, dtype=float)
    if array.size == 0:
        return [f"{name}: (none)"]
    text = np.array2string(np.atleast_2d(array), max_line_width=130, threshold=100_000,
                           formatter={"float_kind": lambda x: f"{x: .5e}"})
    return [f"{name} {array.shape}:", *("  " + row for row in text.splitlines())]
