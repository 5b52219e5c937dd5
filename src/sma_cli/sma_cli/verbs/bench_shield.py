"""`sma bench-shield`: from each shield trip's cause to 0 V at the device."""

from __future__ import annotations

import argparse
import dataclasses
import json

from sma_beam_model import catalog
from sma_cli.arguments import add_json_argument

NAME = "bench-shield"
HELP = "from each shield trip's cause to 0 V at the device (hardware bridge and virtual rig over UDP)"
DESCRIPTION = (
    "Each shield trip (non-finite, malformed, out-of-order, stale, future command, watchdog, over "
    "temperature, several command sources, a forged frame, the host's death; on a Joule-heated "
    "scenario a temperature channel stuck while the wire heats) forced through hardware_bridge_node "
    "and the virtual rig over UDP: the trips counted, the time from the cause to 0 V at the device, "
    "in ms and periods, and the true wire's peak."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper-experiment",
                        help="the virtual rig's scenario, and its period (default: %(default)s)")
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.shield import as_table, bench_shield

    results = bench_shield(args.scenario)
    period_s = catalog.load_scenario(args.scenario).scenario.sample_time_s
    print(json.dumps([{**dataclasses.asdict(r), "periods": r.delay_s / period_s} for r in results], indent=2)
          if args.json else as_table(results, period_s))
    return 0
