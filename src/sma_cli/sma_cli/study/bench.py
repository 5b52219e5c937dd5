"""`sma bench-study`: how fast `sma study` runs cases, against `sma run` one case after another.

A study of `cases` paper-simulation cases (30 s each, a grid over the beam's gain and natural
frequency errors) on a local Dask cluster of 1 and then 2 workers, and `sma_runs` of the same
cases run with `sma run` in the same sitting. Per layout: wall time and cases per second; the
speed-up from 1 to 2 workers; Dask's overhead per case (the wall time per case on one worker less
the time the case itself took, its `wall_s`). The wall time includes what every study pays once
(checking every case's settings, starting the cluster, each worker's first imports); the steady
rate, from the first case's row to the last, is what an added worker buys on a long study.
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .runner import run_study
from .spec import StudySpec


def bench_spec(cases: int) -> StudySpec:
    """`cases` cases: a grid of gain errors by as many frequency errors as make it up."""
    gains: list[object] = [-0.2, -0.1, 0.0, 0.1, 0.2] if cases >= 5 else [0.0]
    frequencies = np.linspace(-0.2, 0.2, max(cases // len(gains), 1))
    return StudySpec("paper-simulation", {}, {"plant.mismatch.deformation_gain": gains,
                                              "plant.mismatch.natural_frequency": [float(f) for f in frequencies]})


@dataclass(frozen=True)
class StudySpeed:
    layout: str
    cases: int
    wall_s: float
    overhead_per_case_s: float  # wall time per case less the case's own; NaN for sma run
    steady_cases_per_s: float  # from the first row to the last; NaN for sma run

    @property
    def cases_per_s(self) -> float:
        return self.cases / self.wall_s


def bench_study(cases: int = 200, sma_runs: int = 3) -> list[StudySpeed]:
    spec = bench_spec(cases)
    results = []
    with tempfile.TemporaryDirectory() as scratch:
        for workers in (1, 2):
            rows_at: list[float] = []  # when each row came
            start = time.perf_counter()
            rows = run_study(spec, Path(scratch) / f"workers-{workers}", workers=workers,
                             progress=lambda *_, rows_at=rows_at: rows_at.append(time.perf_counter()))
            wall = time.perf_counter() - start
            own = float(np.sum([float(row["wall_s"]) for row in rows]))
            results.append(StudySpeed(f"sma study --workers {workers}", len(rows), wall,
                                      (wall * workers - own) / len(rows),
                                      (len(rows_at) - 1) / (rows_at[-1] - rows_at[0])))
        if sma_runs:
            start = time.perf_counter()
            for case in spec.cases()[:sma_runs]:
                settings = [f"--set={key}={value!r}" for key, value in spec.overrides(case).items()]
                out = Path(scratch) / f"run-{case.index}"
                subprocess.run(["sma", "run", spec.scenario, *settings, "--out", str(out)], check=True,
                               capture_output=True)
            results.append(StudySpeed("sma run, one after another", sma_runs, time.perf_counter() - start,
                                      float("nan"), float("nan")))
    return results


def as_table(results: list[StudySpeed]) -> str:
    lines = ["| layout | cases | wall [s] | cases/s | steady cases/s | Dask overhead per case [s] |",
             "|---|---|---|---|---|---|"]
    for r in results:
        overhead = "-" if np.isnan(r.overhead_per_case_s) else f"{r.overhead_per_case_s:.3f}"
        steady = "-" if np.isnan(r.steady_cases_per_s) else f"{r.steady_cases_per_s:.3f}"
        lines.append(f"| {r.layout} | {r.cases} | {r.wall_s:.1f} | {r.cases_per_s:.3f} | {steady} | {overhead} |")
    study = {r.layout: r for r in results}
    one, two = study.get("sma study --workers 1"), study.get("sma study --workers 2")
    runs = study.get("sma run, one after another")
    if one and two:
        lines.append(f"\nspeed-up from 1 to 2 workers: {two.cases_per_s / one.cases_per_s:.2f}x over the wall time, "
                     f"{two.steady_cases_per_s / one.steady_cases_per_s:.2f}x steady")
    if one and runs:
        lines.append(f"one worker against sma run: {one.cases_per_s / runs.cases_per_s:.1f}x the cases per second")
    return "\n".join(lines)
