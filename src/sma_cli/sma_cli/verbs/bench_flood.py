"""`sma bench-flood`: the worst gap between the MPC's commands while an input is flooded."""

from __future__ import annotations

import argparse

from sma_beam_model import catalog
from sma_cli.arguments import add_seconds_argument

NAME = "bench-flood"
HELP = "worst gap between the MPC's commands while an input is flooded (real mpc_node process)"
DESCRIPTION = (
    "The real mpc_node process fed samples at Ts while a third process floods tip_deflection (none, "
    "one repeated stamp, new valid stamps): the worst gap between commands, the response from sample "
    "to the next command, the rig's own worst interval, sample-to-command latency and unanswered "
    "samples."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper-simulation", help="scenario of the MPC (default: %(default)s)")
    parser.add_argument("--rate", type=float, default=20_000.0, help="flood messages per second (default: 20000)")
    add_seconds_argument(parser, "phase")


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.flood import as_table, bench_flood

    results = bench_flood(args.scenario, args.rate, args.seconds)
    print(as_table(results, catalog.load_scenario(args.scenario).scenario.sample_time_s))
    return 0
