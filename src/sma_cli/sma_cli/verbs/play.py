"""`sma play`: a bag republished with its original timing."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "play"
HELP = "republish a bag with its original timing"
DESCRIPTION = (
    "A bag republished with its original timing (scaled by --rate), optionally with /clock from the "
    "bag's time."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="bag directory")
    parser.add_argument("--rate", type=float, default=1.0, help="speed factor (default 1)")
    parser.add_argument("--clock", action="store_true", help="also publish /clock with the bag's time")
    parser.add_argument("--topic", dest="topics", action="append", help="only this topic (repeatable)")
    parser.add_argument("--wait-for", type=int, default=0, metavar="N",
                        help="start once every topic (and /clock, with --clock) has N subscribers")


def main(args: argparse.Namespace) -> int:
    import rclpy

    from sma_common.process import ros_process
    from sma_recording.play import play

    with ros_process(interrupt=True):
        node = rclpy.create_node("sma_play")
        try:
            sent = play(node, args.bag, args.rate, args.clock, args.topics, args.wait_for)
        except KeyboardInterrupt:
            return 130
        finally:
            node.destroy_node()
    print(f"sma play: {sent} messages from {args.bag}")
    return 0
