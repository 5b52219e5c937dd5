"""`sma replay-controller`: a run's measurements through the controller, its commands compared."""

from __future__ import annotations

import argparse
from pathlib import Path

from sma_beam_model.errors import ConfigError

NAME = "replay-controller"
HELP = "feed a run's measurements through the controller, compare commands"
DESCRIPTION = (
    "A closed-loop bag's measurements fed through the controller core, built from the settings the "
    "run recorded, and its commands compared with the recorded ones. Exit 0 only if every one is "
    "identical (a lockstep run is, on the machine that made it), or within --tolerance of it: on "
    "another CPU the last bits may differ, as OpenBLAS picks its kernels by the CPU."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="closed-loop bag directory")
    parser.add_argument("--tolerance", type=float, default=0.0, metavar="V",
                        help="largest difference from a recorded command still agreeing (default 0: "
                        "identical, as a lockstep run is on the machine that made it)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.replay import replay_controller

    if not args.tolerance >= 0:
        raise ConfigError("--tolerance", f"must be zero or positive, got {args.tolerance}")
    result = replay_controller(args.bag)
    print(f"{result.ticks} ticks, {result.compared} with a recorded command; identical: {result.identical}; "
          f"largest difference {result.max_abs_difference_v:.3g} V")
    return 0 if result.agrees(args.tolerance) else 1
