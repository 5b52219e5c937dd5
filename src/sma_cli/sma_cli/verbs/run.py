"""`sma run`: a scenario closed loop and open loop, recorded, with its report."""

from __future__ import annotations

import argparse
from pathlib import Path

from sma_beam_model.errors import ConfigError
from sma_cli.arguments import add_scenario_arguments, overrides, raw_assignment

NAME = "run"
HELP = "run a scenario closed loop and open loop, record, report"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_arguments(parser)
    parser.add_argument("--out", type=Path, help="output directory (default: runs/SCENARIO-TIME)")
    parser.add_argument("--realtime", action="store_true", help="wall-clock timing instead of lockstep on /clock")
    parser.add_argument("--param", dest="mpc_parameters", action="append", default=[], metavar="NAME=VALUE",
                        help="an mpc_node parameter, e.g. solver=osqp or stale_after_ticks=3 (repeatable); "
                        "recorded in the bag, so replay uses it")
    parser.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd",
                        help="compression of the bags' MCAP chunks (default: %(default)s)")
    parser.add_argument("--rig", metavar="RIG", help="through the hardware bridge and this rig instead of the "
                        "simulator, in real time: virtual-udp, virtual-serial (the virtual rig, started "
                        "with the scenario's plant), udp://HOST:PORT or serial:///dev/ttyX")
    parser.add_argument("--calibration", type=Path, metavar="FILE",
                        help="with --rig: the rig's calibration YAML (required for a real rig)")
    parser.add_argument("--rt-priority", type=int, metavar="N",
                        help="real time: run the simulator or rig, the bridge and the MPC under SCHED_FIFO at "
                        "priority N (1-99), where the system allows it (the recorder is niced in real time)")
    parser.add_argument("--compose", action="store_true",
                        help="the closed loop's simulator (or, with --rig, the bridge) and MPC in one "
                        "process, on one executor (lockstep about twice as fast; the MPC is then not a "
                        "process of its own)")
    parser.add_argument("--stall-timeout", type=float, default=30.0, metavar="SECONDS",
                        help="a simulator whose tick does not move this long ends the run: every node "
                        "stopped (0 V), exit 1, naming a stranger's /clock (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.running.run import RunOptions, run

    parameters = dict(raw_assignment(text) for text in args.mpc_parameters)
    if not args.stall_timeout > 0:
        raise ConfigError("--stall-timeout", f"must be a positive number of seconds, got {args.stall_timeout}")
    run(RunOptions(args.scenario, overrides(args.overrides), args.out, args.realtime, parameters, args.compression,
                   args.rig, args.calibration, args.rt_priority, args.compose, args.stall_timeout))
    return 0
