"""`sma bench-live`: the 1 kHz loop without a live view, with a reading client and with a stalled one."""

from __future__ import annotations

import argparse
import json

from sma_cli.arguments import add_json_argument

NAME = "bench-live"
HELP = "the 1 kHz loop's latency without a live view and with Foxglove clients: reading, decimated, stalled"
DESCRIPTION = (
    "Does the live view disturb the loop? In one sitting, `sma run paper-experiment --realtime` "
    "(composed, then in two processes) without --live, with --live and a client reading every topic, "
    "with one reading only the 50 Hz /decimated/... copies, and with one that subscribes and never "
    "reads; each run's command latency, late commands, stale-data fallbacks and lost messages, and "
    "what each reading client received."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seconds", type=float, default=10.0, help="seconds per run (default: 10)")
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.live import as_table, bench_live

    result = bench_live(args.seconds)
    print(json.dumps(result, indent=2) if args.json else as_table(result))
    return 0
