"""`sma bench-study`: cases per second of `sma study` on 1 and 2 workers, against `sma run`."""

from __future__ import annotations

import argparse

NAME = "bench-study"
HELP = "cases per second of sma study on 1 and 2 local workers, against sma run one case after another"
DESCRIPTION = (
    "A study of paper-simulation cases (30 s each; a grid over the beam's gain and frequency errors) on a "
    "local Dask cluster of 1, then 2 workers, and the first --sma-runs of the same cases with `sma run`, in "
    "the same sitting: wall time, cases per second, the speed-up per added worker and Dask's overhead "
    "per case."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--cases", type=int, default=200, help="cases in the study (default: %(default)s)")
    parser.add_argument("--sma-runs", type=int, default=3, help="cases run with sma run (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.study.bench import as_table, bench_study

    print(as_table(bench_study(args.cases, args.sma_runs)))
    return 0
