"""`sma parameters`: every node parameter, as a Markdown table."""

from __future__ import annotations

import argparse

NAME = "parameters"
HELP = "every node parameter, as a Markdown table"
DESCRIPTION = (
    "Every parameter of mpc_node, plant_sim_node, hardware_bridge_node and live_view as a Markdown table "
    "(default, range, live or fixed, description), generated from the settings' declarations; "
    "docs/parameters.md is its output."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper-simulation",
                        help="scenario whose values are the defaults (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.parameter_docs import parameter_table

    print(parameter_table(args.scenario), end="")
    return 0
