"""`sma report`: report.json and report.png recomputed from a run's bags."""

from __future__ import annotations

import argparse
from pathlib import Path

from sma_cli.arguments import add_json_argument, print_result

NAME = "report"
HELP = "recompute report.json and report.png from a run's bags"
DESCRIPTION = (
    "report.json and report.png recomputed from the run's two bags alone (their metadata carries the "
    "scenario and the recorder's counts); for an identification run, from its chirp's one bag: the "
    "excitation and the peak wire temperatures."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, help="directory of a run (holds closed_loop/ and open_loop/; "
                        "an identification run, open_loop/ only)")
    add_json_argument(parser, "print the whole report")


def main(args: argparse.Namespace) -> int:
    from sma_cli.reporting.report import summary, write_report

    report = write_report(args.run_dir)
    print_result(report, summary, args.json)
    return 0
