"""`sma describe`: a scenario's settings and controller design."""

from __future__ import annotations

import argparse

from sma_beam_model import catalog
from sma_cli.arguments import add_json_argument, add_scenario_arguments, overrides, print_result
from sma_cli.describe import describe, render_text

NAME = "describe"
HELP = "print a scenario's settings and controller design"
DESCRIPTION = (
    "The scenario's settings, the ZOH-discretised models, the LQ gain K, the terminal weight P_f, the "
    "condensed H and G, the input and thermal constraint rows A u <= b + E x0, and the physical "
    "figures (natural frequency, damping ratio, thermal time constant, wire resistance)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_arguments(parser)
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    description = describe(catalog.load_scenario(args.scenario, overrides(args.overrides)))
    print_result(description, render_text, args.json)
    return 0
