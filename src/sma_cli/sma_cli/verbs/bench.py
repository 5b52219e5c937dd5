"""`sma bench`: the closed loop of the controller core, per scenario and solver."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from sma_beam_model import catalog
from sma_beam_model.errors import ConfigError
from sma_cli.arguments import add_json_argument, add_overrides_argument, native_output_to_stderr, overrides
from sma_mpc_controller.solvers import SOLVERS

DEFAULT_SCENARIOS = ("paper-simulation", "paper-experiment")

NAME = "bench"
HELP = "closed-loop benchmark of the controller core"
DESCRIPTION = (
    "A closed-loop benchmark of the controller core on the scenario's plant, per back end (one the "
    "scenario's thermal model refuses is skipped, saying why): solve time, whole-tick time and the "
    "tick's work outside the solver (median, p99, max, in microseconds), status counts, and the "
    "largest deviation of the applied voltage from the exact (reference) QP solution, measured on a "
    "second, identical run so that the reference solve does not disturb the timed one."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", dest="scenarios", action="append", metavar="SCENARIO",
                        help=f"scenario to run (repeatable; default: {' and '.join(DEFAULT_SCENARIOS)})")
    parser.add_argument("--solver", dest="solvers", action="append", choices=sorted(SOLVERS),
                        help="back end to run (repeatable; default: all)")
    parser.add_argument("--ticks", type=int, help="ticks per run (default: the scenario's duration)")
    add_overrides_argument(parser)
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_mpc_controller.bench import as_table, bench

    results = []
    with native_output_to_stderr():  # OSQP prints "Polishing not needed" from C
        for name in args.scenarios or DEFAULT_SCENARIOS:
            loaded = catalog.load_scenario(name, overrides(args.overrides))
            for solver in args.solvers or sorted(SOLVERS):
                print(f"running {name} with {solver} ...", file=sys.stderr, flush=True)
                try:
                    results.append(bench(loaded, solver, args.ticks))
                except ConfigError as error:  # a back end this scenario's model refuses
                    print(f"skipped {name} with {solver}: {error}", file=sys.stderr, flush=True)
    if not results:
        return 2
    print(json.dumps([dataclasses.asdict(r) for r in results], indent=2) if args.json else as_table(results))
    return 0
