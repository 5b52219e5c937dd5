"""`sma study`: a grid or random sample over scenario settings, each case a lockstep closed loop, on Dask."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "study"
HELP = "many cases of a scenario (mismatch, disturbances, tuning) on a local or remote Dask cluster"
DESCRIPTION = (
    "Runs every case of SPEC (a sma-study/1 file: a scenario, settings every case shares, a grid and/or "
    "random ranges of settings) as a lockstep closed loop of the controller core against the plant, the "
    "same code and commands as `sma run` without the graph, on a local Dask cluster of --workers "
    "processes or on the scheduler --scheduler names. Writes OUT/results.csv (one row per case: its "
    "settings, settling, IAE ratio, max |u|, the mean voltage of the last 5 s, each wire's range and band "
    "violation, over-temperature and fallback ticks, solve p99, or its error), OUT/study.png (a metric over "
    "the two main axes, a panel per value of plot.panels) and OUT/study.yaml. Started again on the same "
    "OUT, it runs only the cases without a row."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", type=Path, help="the study file (sma-study/1 YAML)")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes (default: %(default)s)")
    parser.add_argument("--scheduler", help="an existing Dask scheduler's address, e.g. tcp://127.0.0.1:8786 "
                        "(then --workers is not used)")
    parser.add_argument("--out", type=Path, default=None, help="the results' directory (default: studies/SPEC's name)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.study.plot import PLOT_FILE, plot_study
    from sma_cli.study.runner import RESULTS_FILE, progress_bar, run_study
    from sma_cli.study.spec import load_study

    if args.workers < 1:
        raise SystemExit("sma: error: --workers: must be at least 1")
    spec = load_study(args.spec)
    out = args.out or Path("studies") / args.spec.stem
    rows = run_study(spec, out, args.workers, args.scheduler, progress_bar())
    plot_study(spec, rows, out / PLOT_FILE)
    failed = sum(1 for row in rows if row["error"])
    print(f"{len(rows)} cases ({failed} failed): {out / RESULTS_FILE}, {out / PLOT_FILE}")
    return 0
