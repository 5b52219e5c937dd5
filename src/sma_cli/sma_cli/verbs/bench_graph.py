"""`sma bench-graph`: the loop through the graph beside the floor of two bare rclpy processes."""

from __future__ import annotations

import argparse

from sma_cli.arguments import add_json_argument, add_seconds_argument, print_result

NAME = "bench-graph"
HELP = "the loop through the graph beside the floor of two bare rclpy processes, measured together"
DESCRIPTION = (
    "The loop through the graph beside its floor, measured in one sitting. The floor is two bare "
    "rclpy processes on the EventsExecutor with this project's QoS, sending a sample every 1 ms and "
    "answering at once, then ping-pong; the design's floor is the same pair carrying the design's six "
    "messages per tick, each also to a third process subscribed to all of them as the recorder is. "
    "The loop is `sma run paper-experiment` in real time (command latency, late commands) and in "
    "lockstep (ticks/s), in two processes and composed; then the rig's path, `sma run --rig "
    "virtual-udp` in real time with the bridge and the MPC apart and composed, latency at the device. "
    "Each loop's stale-data fallbacks and lost messages, and the ratios of each layout to each floor, "
    "are printed."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_seconds_argument(parser, "measurement")
    add_json_argument(parser)


def main(args: argparse.Namespace) -> int:
    from sma_benchmarks.graph import as_table, bench_graph

    result = bench_graph(args.seconds)
    print_result(result, as_table, args.json)
    return 0
