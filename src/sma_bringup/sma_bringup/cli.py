"""The `sma` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from sma_beam_model.config import parse_assignment
from sma_beam_model.errors import ConfigError

from . import scenarios
from .describe import describe, render_text


def _overrides(assignments: Sequence[str]) -> dict[str, object]:
    return dict(parse_assignment(text) for text in assignments)


def _add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help=f"a shipped scenario ({', '.join(scenarios.shipped_scenarios())}) "
                        "or a scenario YAML file")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value, e.g. controller.horizon=20 (repeatable)")


def _describe(args: argparse.Namespace) -> int:
    description = describe(scenarios.load(args.scenario, _overrides(args.overrides)))
    print(json.dumps(description, indent=2) if args.json else render_text(description))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sma", description="SMA beam vibration control with MPC.")
    commands = parser.add_subparsers(dest="command", required=True)
    describe_parser = commands.add_parser("describe", help="print a scenario's settings and controller design")
    _add_scenario_arguments(describe_parser)
    describe_parser.add_argument("--json", action="store_true", help="machine-readable output")
    describe_parser.set_defaults(handler=_describe)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except ConfigError as error:
        print(f"sma: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
