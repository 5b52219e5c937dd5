"""The study file: which scenario, what every case shares, and what varies (a grid, random samples).

    format: sma-study/1
    scenario: paper-simulation        # shipped name or scenario file (relative to the study file)
    set: {duration_s: 10.0}           # every case
    grid:                             # every combination of these values
      plant.mismatch.deformation_gain: [-0.2, 0.0, 0.2]
      controller.offset_free: [false, true]
    random:                           # and, for each grid point, samples drawn uniformly
      samples: 20
      seed: 1
      ranges: {plant.mismatch.natural_frequency: [-0.2, 0.2]}
    plot: {x: plant.mismatch.deformation_gain, y: plant.mismatch.natural_frequency,
           panels: controller.offset_free, metric: settling_s}   # a heat map per panels value

Every case's settings are checked (the scenario loaded with them) before anything runs, so a bad
key or value is refused naming the case and the field.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.typed_config import require

FORMAT = "sma-study/1"
METRICS = ("settling_s", "iae_ratio", "max_abs_voltage_v", "final_mean_voltage_v", "band_violation_k_s",
           "over_temperature_ticks", "fallback_ticks", "solve_p99_us")


@dataclass(frozen=True)
class Case:
    index: int
    settings: dict[str, object]  # the varied keys' values (the shared `set` not repeated)


@dataclass(frozen=True)
class StudySpec:
    scenario: str
    shared: dict[str, object] = field(default_factory=dict)
    grid: dict[str, list[object]] = field(default_factory=dict)
    samples: int = 0
    seed: int = 0
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    plot: dict[str, str] = field(default_factory=dict)

    @property
    def keys(self) -> list[str]:
        """The varied settings, grid first."""
        return [*self.grid, *self.ranges]

    def cases(self) -> list[Case]:
        """Every case: each grid point, with each random sample when there are any."""
        points = [dict(zip(self.grid, values, strict=True)) for values in itertools.product(*self.grid.values())]
        draws: list[dict[str, object]] = [{}]
        if self.ranges:
            rng = np.random.default_rng(self.seed)
            draws = [{key: float(rng.uniform(lo, hi)) for key, (lo, hi) in self.ranges.items()}
                     for _ in range(self.samples)]
        return [Case(i, {**point, **draw}) for i, (point, draw) in enumerate(itertools.product(points, draws))]

    def overrides(self, case: Case) -> dict[str, object]:
        return {**self.shared, **case.settings}

    def check(self) -> None:
        """Load the scenario with every case's settings: a bad one is refused by case and field."""
        for case in self.cases():
            try:
                load_scenario(self.scenario, self.overrides(case))
            except ConfigError as error:
                raise ConfigError(f"case {case.index} {error.field}", error.problem) from None

    def as_dict(self) -> dict[str, object]:
        """The spec as its file has it (resolved), kept beside the results to resume them."""
        out: dict[str, object] = {"format": FORMAT, "scenario": self.scenario, "set": self.shared,
                                  "grid": self.grid}
        if self.ranges:
            out["random"] = {"samples": self.samples, "seed": self.seed,
                             "ranges": {k: list(v) for k, v in self.ranges.items()}}
        if self.plot:
            out["plot"] = self.plot
        return out


def parse_study(data: Mapping[str, object], relative_to: Path | None = None) -> StudySpec:
    """A study from its file's mapping; a bad entry is refused naming it."""
    require(data.get("format") == FORMAT, "format", f"must be {FORMAT}, got {data.get('format')!r}")
    unknown = set(data) - {"format", "scenario", "set", "grid", "random", "plot"}
    require(not unknown, sorted(unknown)[0] if unknown else "", "is not a study key")
    scenario = data.get("scenario")
    require(isinstance(scenario, str) and bool(scenario), "scenario", "must name a scenario")
    assert isinstance(scenario, str)
    if relative_to is not None and (relative_to / scenario).is_file():
        scenario = str(relative_to / scenario)
    shared = _mapping(data, "set")
    grid: dict[str, list[object]] = {}
    for key, values in _mapping(data, "grid").items():
        require(isinstance(values, list) and len(values) > 0, f"grid.{key}", "must be a non-empty list of values")
        assert isinstance(values, list)
        grid[key] = values
    random = _mapping(data, "random")
    unknown = set(random) - {"samples", "seed", "ranges"}
    require(not unknown, f"random.{sorted(unknown)[0]}" if unknown else "", "is not a random-sampling key")
    ranges: dict[str, tuple[float, float]] = {}
    for key, bounds in _mapping(random, "ranges", "random.ranges").items():
        ok = isinstance(bounds, list) and len(bounds) == 2 and all(isinstance(b, int | float) for b in bounds)
        require(ok, f"random.ranges.{key}", "must be [low, high]")
        assert isinstance(bounds, list)
        low, high = float(bounds[0]), float(bounds[1])
        require(low <= high, f"random.ranges.{key}", f"must be [low, high], low first (got {bounds})")
        ranges[key] = (low, high)
    samples, seed = random.get("samples", 0), random.get("seed", 0)
    require(isinstance(samples, int) and (samples >= 1 if ranges else samples >= 0), "random.samples",
             "must be a whole number of samples, at least 1 with ranges")
    require(isinstance(seed, int) and seed >= 0, "random.seed", "must be a whole number >= 0")
    assert isinstance(samples, int) and isinstance(seed, int)
    overlap = (set(grid) & set(ranges)) | ((set(grid) | set(ranges)) & set(shared))
    require(not overlap, sorted(overlap)[0] if overlap else "", "is set in more than one of set, grid, random")
    require(bool(grid) or bool(ranges), "grid", "a study varies something: give a grid or random ranges")
    plot = {str(k): str(v) for k, v in _mapping(data, "plot").items()}
    keys = [*grid, *ranges]
    unknown = set(plot) - {"x", "y", "metric", "panels"}
    require(not unknown, f"plot.{sorted(unknown)[0]}" if unknown else "", "is not a plot key (x, y, metric, panels)")
    for axis in ("x", "y", "panels"):
        require(axis not in plot or plot[axis] in keys, f"plot.{axis}", f"must be one of the varied keys {keys}")
    require(plot.get("metric", METRICS[0]) in METRICS, "plot.metric", f"must be one of {', '.join(METRICS)}")
    return StudySpec(scenario, shared, grid, samples, seed, ranges, plot)


def load_study(path: Path) -> StudySpec:
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError(str(path), f"cannot read the study: {' '.join(str(error).split())}") from None
    require(isinstance(data, dict), str(path), "a study file is a mapping")
    return parse_study(data, path.parent)


def _mapping(data: Mapping[str, object], key: str, name: str | None = None) -> dict[str, object]:
    value = data.get(key, {})
    require(isinstance(value, dict), name or key, "must be a mapping")
    assert isinstance(value, dict)
    return {str(k): v for k, v in value.items()}


