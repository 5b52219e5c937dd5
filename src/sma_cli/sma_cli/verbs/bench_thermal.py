"""`sma bench-thermal`: the wires' band held on a plant that is not the MPC's model."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from sma_cli.arguments import add_json_argument, add_overrides_argument, overrides

NAME = "bench-thermal"
HELP = "the wires' band on a plant that differs from the MPC's model (resistance, cooling, heat capacity, ambient)"
DESCRIPTION = (
    "A Joule scenario (physical-simulation by default) in lockstep, the controller core against the "
    "simulated plant, once per plant.mismatch case: each wire's resistance +-20 %, cooling +-30 %, "
    "heat capacity +-20 %, the ambient +-5 K, one at a time and the four worst together; the MPC "
    "keeps the scenario's model, adapted online (--adaptation off: as it is). Per case: settling time, "
    "IAE ratio, each wire's range, the band violation in K s, whether the cutoff was reached."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="physical-simulation", help="a Joule scenario (default: %(default)s)")
    add_overrides_argument(parser, "override a scenario value in every case, e.g. plant.temperature_noise_c=0 "
                           "(repeatable)")
    parser.add_argument("--adaptation", choices=("on", "off"), default="on",
                        help="the MPC's online thermal adaptation (default: %(default)s)")
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.thermal import as_table, bench_thermal

    def progress(case: str) -> None:
        print(f"bench-thermal: {case}", file=sys.stderr, flush=True)

    results = bench_thermal(args.scenario, overrides(args.overrides), progress=progress,
                            adaptation=args.adaptation == "on")
    print(json.dumps([dataclasses.asdict(r) for r in results], indent=2) if args.json else as_table(results))
    return 0
