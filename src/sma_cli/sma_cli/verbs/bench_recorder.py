"""`sma bench-recorder`: the recorder's bag writer over a long run, its memory."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict

NAME = "bench-recorder"
HELP = "the recorder's memory growth over a long 1 kHz run (no ROS)"
DESCRIPTION = (
    "A 1 kHz lockstep closed loop's six topics written for SECONDS of bag time through the recorder's "
    "own bag writer (50 ms chunks, zstd, CRCs): its memory at a few moments, the growth per second of "
    "bag time (the summary's chunk index, one entry a chunk)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seconds", type=int, default=300, help="seconds of bag time (default: %(default)s)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")


def main(args: argparse.Namespace) -> int:
    from sma_beam_model.errors import ConfigError
    from sma_benchmarks.recorder import as_table, bench_recorder

    if args.seconds < 20:
        raise ConfigError("--seconds", f"must be at least 20 (the growth is measured after the first 10), "
                          f"got {args.seconds}")
    result = bench_recorder(args.seconds)
    print(json.dumps(asdict(result), indent=2) if args.json else as_table(result))
    return 0
