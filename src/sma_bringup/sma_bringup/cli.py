"""The `sma` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from sma_beam_model import catalog
from sma_beam_model.config import parse_assignment
from sma_beam_model.errors import ConfigError

from .describe import describe, render_text


def _overrides(assignments: Sequence[str]) -> dict[str, object]:
    return dict(parse_assignment(text) for text in assignments)


def _add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help=f"a shipped scenario ({', '.join(catalog.shipped_scenarios())}) "
                        "or a scenario YAML file")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value, e.g. controller.horizon=20 (repeatable)")


def _describe(args: argparse.Namespace) -> int:
    description = describe(catalog.load_scenario(args.scenario, _overrides(args.overrides)))
    print(json.dumps(description, indent=2) if args.json else render_text(description))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from sma_mpc_controller.bench import as_dict, as_table, bench

    results = []
    for name in args.scenarios:
        loaded = catalog.load_scenario(name, _overrides(args.overrides))
        for solver in args.solvers:
            if not args.json:
                print(f"running {name} with {solver} ...", file=sys.stderr, flush=True)
            results.append(bench(loaded, solver, args.ticks))
    print(json.dumps([as_dict(r) for r in results], indent=2) if args.json else as_table(results))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sma", description="SMA beam vibration control with MPC.")
    commands = parser.add_subparsers(dest="command", required=True)
    describe_parser = commands.add_parser("describe", help="print a scenario's settings and controller design")
    _add_scenario_arguments(describe_parser)
    describe_parser.add_argument("--json", action="store_true", help="machine-readable output")
    describe_parser.set_defaults(handler=_describe)

    from sma_mpc_controller.solvers import SOLVERS

    bench_parser = commands.add_parser("bench", help="closed-loop benchmark of the controller core")
    bench_parser.add_argument("--scenario", dest="scenarios", action="append", metavar="SCENARIO",
                              help="scenario to run (repeatable; default: paper-simulation and paper-experiment)")
    bench_parser.add_argument("--solver", dest="solvers", action="append", choices=sorted(SOLVERS),
                              help="back end to run (repeatable; default: all)")
    bench_parser.add_argument("--ticks", type=int, help="ticks per run (default: the scenario's duration)")
    bench_parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                              help="override a scenario value (repeatable)")
    bench_parser.add_argument("--json", action="store_true", help="machine-readable output")
    bench_parser.set_defaults(handler=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "bench":
        args.scenarios = args.scenarios or ["paper-simulation", "paper-experiment"]
        args.solvers = args.solvers or ["daqp", "osqp", "reference"]
    try:
        return int(args.handler(args))
    except ConfigError as error:
        print(f"sma: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
