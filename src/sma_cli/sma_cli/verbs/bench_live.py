"""`sma bench-live`: the 1 kHz loop without a live view, with a reading client and with a stalled one."""

from __future__ import annotations

import argparse

from sma_cli.arguments import add_json_argument, add_seconds_argument, print_result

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
    add_seconds_argument(parser, "run")
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.live import as_table, bench_live

    result = bench_live(args.seconds)
    print_result(result, as_table, args.json)
    return 0
