"""`sma run`: a scenario closed loop and open loop, recorded, with its report."""

from __future__ import annotations

import argparse
from pathlib import Path

from sma_beam_model.errors import ConfigError
from sma_cli.arguments import add_scenario_arguments, overrides, raw_assignment
from sma_live_view.address import DEFAULT_HOST, DEFAULT_PORT, Address

NAME = "run"
HELP = "run a scenario closed loop and open loop, record, report"
DESCRIPTION = (
    "The closed loop and the open-loop reference, each recorded into a bag, then report.json, "
    "report.png and a summary. Lockstep on /clock by default (deterministic, as fast as the machine); "
    "--realtime uses wall-clock timers; --rig goes through hardware_bridge_node and a rig instead of "
    "the simulator, in real time. A bad option or value is refused before anything starts (exit 2); a "
    "node that dies stops the run, naming it, and what was recorded is kept (exit 1); Ctrl-C stops "
    "the nodes (0 V) and finalises the bags. An identification scenario records only its open-loop "
    "chirp. The MPC's whole configuration is recorded (mpc_settings), so replay and report use what "
    "the run really ran with. --compose runs the simulator (or the bridge) and the MPC in one "
    "process: samples and commands pass by direct call while every message is still published, and "
    "the commands are the same. --live serves the closed loop to Foxglove as it runs (sma_live_view)."
)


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
    parser.add_argument("--live", nargs="?", const=str(Address(DEFAULT_HOST, DEFAULT_PORT)), metavar="HOST:PORT",
                        help="serve the closed loop live over the Foxglove WebSocket protocol (default "
                        f"{Address(DEFAULT_HOST, DEFAULT_PORT)}; a loopback address unless --live-remote)")
    parser.add_argument("--live-remote", action="store_true",
                        help="allow --live on an address other machines reach (the protocol has no "
                        "authentication: they see the whole graph)")
    parser.add_argument("--stall-timeout", type=float, default=30.0, metavar="SECONDS",
                        help="a simulator whose tick does not move this long ends the run: every node "
                        "stopped (0 V), exit 1, naming a stranger's /clock (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from sma_cli.running.run import RunOptions, run

    parameters = dict(raw_assignment(text) for text in args.mpc_parameters)
    if not args.stall_timeout > 0:
        raise ConfigError("--stall-timeout", f"must be a positive number of seconds, got {args.stall_timeout}")
    run(RunOptions(args.scenario, overrides(args.overrides), args.out, args.realtime, parameters, args.compression,
                   args.rig, args.calibration, args.rt_priority, args.compose, args.stall_timeout, args.live,
                   args.live_remote))
    return 0
