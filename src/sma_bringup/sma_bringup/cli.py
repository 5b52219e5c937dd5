"""The `sma` command line."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import errno
import json
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path

from sma_beam_model import catalog
from sma_beam_model.config import parse_assignment
from sma_beam_model.errors import ConfigError, DataError, SmaError

from .describe import describe, render_text
from .errors import BagError


def _overrides(assignments: Sequence[str]) -> dict[str, object]:
    return dict(parse_assignment(text) for text in assignments)


def _raw_assignment(text: str) -> tuple[str, str]:
    """`name=value` checked as YAML, with the value kept as written (it goes on to `-p name:=value`)."""
    name, _ = parse_assignment(text)
    return name, text.partition("=")[2]


def _add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help=f"a shipped scenario ({', '.join(catalog.shipped_scenarios())}) "
                        "or a scenario YAML file")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value, e.g. controller.horizon=20 (repeatable)")


def _describe(args: argparse.Namespace) -> int:
    description = describe(catalog.load_scenario(args.scenario, _overrides(args.overrides)))
    print(json.dumps(description, indent=2) if args.json else render_text(description))
    return 0


@contextlib.contextmanager
def _native_output_to_stderr() -> Iterator[None]:
    """File descriptor 1 points at stderr for the block: what a C library prints goes there, and
    stdout keeps only what the command itself prints (valid JSON with --json)."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _bench(args: argparse.Namespace) -> int:
    from sma_mpc_controller.bench import as_table, bench

    results = []
    with _native_output_to_stderr():  # OSQP 1.1.3 prints "Polishing not needed" from C
        for name in args.scenarios:
            loaded = catalog.load_scenario(name, _overrides(args.overrides))
            for solver in args.solvers:
                print(f"running {name} with {solver} ...", file=sys.stderr, flush=True)
                try:
                    results.append(bench(loaded, solver, args.ticks))
                except ConfigError as error:  # a back end this scenario's model refuses
                    print(f"skipped {name} with {solver}: {error}", file=sys.stderr, flush=True)
    if not results:
        return 2
    print(json.dumps([dataclasses.asdict(r) for r in results], indent=2) if args.json else as_table(results))
    return 0


def _bench_flood(args: argparse.Namespace) -> int:
    from .flood_bench import as_table, bench_flood

    results = bench_flood(args.scenario, args.rate, args.seconds)
    print(as_table(results, catalog.load_scenario(args.scenario).scenario.sample_time_s))
    return 0


def _bench_shield(args: argparse.Namespace) -> int:
    from .shield_bench import as_table, bench_shield

    results = bench_shield(args.scenario)
    period_s = catalog.load_scenario(args.scenario).scenario.sample_time_s
    print(json.dumps([{**dataclasses.asdict(r), "periods": r.delay_s / period_s} for r in results], indent=2)
          if args.json else as_table(results, period_s))
    return 0


def _bench_graph(args: argparse.Namespace) -> int:
    from .graph_bench import as_table, bench_graph

    result = bench_graph(args.seconds)
    print(json.dumps(result, indent=2) if args.json else as_table(result))
    return 0


def _parameters(args: argparse.Namespace) -> int:
    from .parameter_docs import parameter_table

    print(parameter_table(args.scenario), end="")
    return 0


def _run(args: argparse.Namespace) -> int:
    from .run import RunOptions, run

    parameters = dict(_raw_assignment(text) for text in args.mpc_parameters)
    if not args.stall_timeout > 0:
        raise ConfigError("--stall-timeout", f"must be a positive number of seconds, got {args.stall_timeout}")
    run(RunOptions(args.scenario, _overrides(args.overrides), args.out, args.realtime, parameters, args.compression,
                   args.rig, args.calibration, args.rt_priority, args.compose, args.stall_timeout))
    return 0


def _report(args: argparse.Namespace) -> int:
    from .report import summary, write_report

    report = write_report(args.run_dir)
    print(json.dumps(report, indent=2) if args.json else summary(report))
    return 0


def _play(args: argparse.Namespace) -> int:
    import rclpy

    from sma_common.process import ros_process

    from .play import play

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


def _identify(args: argparse.Namespace) -> int:
    from sma_beam_model.identification.identify import Structure

    from .identify import IdentifyOptions, run_identify, summary

    options = IdentifyOptions(args.source, Structure(args.structure), args.ts, args.out, args.min_fit)
    report = run_identify(options, lambda message: print(f"sma identify: {message}", file=sys.stderr, flush=True))
    print(summary(report))
    return 0


def _recover(args: argparse.Namespace) -> int:
    from .recover import bags_of, needs_recovery, recover

    for bag in bags_of(args.source):
        if not needs_recovery(bag):
            print(f"{bag}: finalised and intact, nothing to do")
            continue
        result = recover(bag)
        print(f"{bag}: recovered {result.messages} messages up to stamp {result.last_stamp_ns * 1e-9:.3f} s; "
              f"the unfinished file is kept as {result.partial_file.name}")
    return 0


def _replay_controller(args: argparse.Namespace) -> int:
    from .replay import replay_controller

    if not args.tolerance >= 0:
        raise ConfigError("--tolerance", f"must be zero or positive, got {args.tolerance}")
    result = replay_controller(args.bag)
    print(f"{result.ticks} ticks, {result.compared} with a recorded command; identical: {result.identical}; "
          f"largest difference {result.max_abs_difference_v:.3g} V")
    return 0 if result.agrees(args.tolerance) else 1


def _rig_key(args: argparse.Namespace) -> int:
    from sma_hardware_bridge.session import write_key

    try:
        write_key(args.file)
    except FileExistsError:
        raise ConfigError(str(args.file), "exists already: a rig's key is never overwritten") from None
    print(f"{args.file}: a new 256-bit key, readable by you only; flash the same key into the rig and name "
          f"the file as key_file in its calibration")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sma", description="SMA beam vibration control with MPC.")
    commands = parser.add_subparsers(dest="command", required=True)
    describe_parser = commands.add_parser("describe", help="print a scenario's settings and controller design")
    _add_scenario_arguments(describe_parser)
    describe_parser.add_argument("--json", action="store_true", help="machine-readable output")
    describe_parser.set_defaults(handler=_describe)

    from sma_beam_model.identification import DEFAULT_MIN_FIT_PERCENT, PAPER_SAMPLE_TIME_S
    from sma_mpc_controller.solvers import SOLVERS

    bench_parser = commands.add_parser("bench", help="closed-loop benchmark of the controller core")
    bench_parser.add_argument("--scenario", dest="scenarios", action="append", metavar="SCENARIO",
                              help="scenario to run (repeatable; default: paper-simulation and paper-experiment)")
    bench_parser.add_argument("--solver", dest="solvers", action="append", choices=sorted(SOLVERS),
                              help="back end to run (repeatable; default: all)")
    bench_parser.add_argument("--ticks", type=int, help="ticks per run (default: the scenario's duration)")
    bench_parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                              help="override a scenario value (repeatable)")
    bench_parser.add_argument("--json", action="store_true", help="machine-readable output")
    bench_parser.set_defaults(handler=_bench)

    flood_parser = commands.add_parser("bench-flood", help="worst gap between the MPC's commands while an "
                                       "input is flooded (real mpc_node process)")
    flood_parser.add_argument("--scenario", default="paper-simulation",
                              help="scenario of the MPC (default: %(default)s)")
    flood_parser.add_argument("--rate", type=float, default=20_000.0,
                              help="flood messages per second (default: 20000)")
    flood_parser.add_argument("--seconds", type=float, default=10.0, help="seconds per phase (default: 10)")
    flood_parser.set_defaults(handler=_bench_flood)

    shield_parser = commands.add_parser("bench-shield", help="from each shield trip's cause to 0 V at the "
                                        "device (hardware bridge and virtual rig over UDP)")
    shield_parser.add_argument("--scenario", default="paper-experiment",
                               help="the virtual rig's scenario, and its period (default: %(default)s)")
    shield_parser.add_argument("--json", action="store_true", help="machine-readable output")
    shield_parser.set_defaults(handler=_bench_shield)

    graph_parser = commands.add_parser("bench-graph", help="the loop through the graph beside the floor of two "
                                       "bare rclpy processes, measured together")
    graph_parser.add_argument("--seconds", type=float, default=10.0, help="seconds per measurement (default: 10)")
    graph_parser.add_argument("--json", action="store_true", help="machine-readable output")
    graph_parser.set_defaults(handler=_bench_graph)

    parameters_parser = commands.add_parser("parameters", help="every node parameter, as a Markdown table")
    parameters_parser.add_argument("--scenario", default="paper-simulation",
                                   help="scenario whose values are the defaults (default: %(default)s)")
    parameters_parser.set_defaults(handler=_parameters)

    run_parser = commands.add_parser("run", help="run a scenario closed loop and open loop, record, report")
    _add_scenario_arguments(run_parser)
    run_parser.add_argument("--out", type=Path, help="output directory (default: runs/SCENARIO-TIME)")
    run_parser.add_argument("--realtime", action="store_true",
                            help="wall-clock timing instead of lockstep on /clock")
    run_parser.add_argument("--param", dest="mpc_parameters", action="append", default=[], metavar="NAME=VALUE",
                            help="an mpc_node parameter, e.g. solver=osqp or stale_after_ticks=3 (repeatable); "
                            "recorded in the bag, so replay uses it")
    run_parser.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd",
                            help="compression of the bags' MCAP chunks (default: %(default)s)")
    run_parser.add_argument("--rig", metavar="RIG", help="through the hardware bridge and this rig instead of the "
                            "simulator, in real time: virtual-udp, virtual-serial (the virtual rig, started "
                            "with the scenario's plant), udp://HOST:PORT or serial:///dev/ttyX")
    run_parser.add_argument("--calibration", type=Path, metavar="FILE",
                            help="with --rig: the rig's calibration YAML (required for a real rig)")
    run_parser.add_argument("--rt-priority", type=int, metavar="N",
                            help="real time: run the simulator or rig, the bridge and the MPC under SCHED_FIFO at "
                            "priority N (1-99), where the system allows it (the recorder is niced in real time)")
    run_parser.add_argument("--compose", action="store_true",
                            help="the closed loop's simulator (or, with --rig, the bridge) and MPC in one "
                            "process, on one executor (lockstep about twice as fast; the MPC is then not a "
                            "process of its own)")
    run_parser.add_argument("--stall-timeout", type=float, default=30.0, metavar="SECONDS",
                            help="a simulator whose tick does not move this long ends the run: every node "
                            "stopped (0 V), exit 1, naming a stranger's /clock (default: %(default)s)")
    run_parser.set_defaults(handler=_run)

    report_parser = commands.add_parser("report", help="recompute report.json and report.png from a run's bags")
    report_parser.add_argument("run_dir", type=Path, help="directory of a run (holds closed_loop/, open_loop/)")
    report_parser.add_argument("--json", action="store_true", help="print the whole report")
    report_parser.set_defaults(handler=_report)

    play_parser = commands.add_parser("play", help="republish a bag with its original timing")
    play_parser.add_argument("bag", type=Path, help="bag directory")
    play_parser.add_argument("--rate", type=float, default=1.0, help="speed factor (default 1)")
    play_parser.add_argument("--clock", action="store_true", help="also publish /clock with the bag's time")
    play_parser.add_argument("--topic", dest="topics", action="append", help="only this topic (repeatable)")
    play_parser.add_argument("--wait-for", type=int, default=0, metavar="N",
                             help="start once every topic has N subscribers")
    play_parser.set_defaults(handler=_play)

    identify_parser = commands.add_parser("identify", help="fit the deformation and thermal models to a recorded "
                                          "run (paper Sect. 4.1) and write a model file")
    identify_parser.add_argument("source", type=Path, help="a bag directory, or a run directory written by sma run")
    identify_parser.add_argument("--structure", choices=("paper", "free", "both"), default="paper",
                                 help="paper: eq. 2 and eq. 5 (default); free: a free second-order deformation "
                                 "model with eq. 5; both: both files (the free one as NAME-free.yaml)")
    identify_parser.add_argument("--ts", type=float, default=PAPER_SAMPLE_TIME_S, metavar="SECONDS",
                                 help="sample time the fits compare at, a multiple of the recorded one "
                                 "(default: the paper's %(default)s)")
    identify_parser.add_argument("--out", type=Path, metavar="MODEL.yaml",
                                 help="model file to write (default: identified.yaml in the run directory)")
    identify_parser.add_argument("--min-fit", type=float, default=DEFAULT_MIN_FIT_PERCENT, metavar="PERCENT",
                                 help="refuse to write a model that fits the validation data worse "
                                 "(default: %(default)s)")
    identify_parser.set_defaults(handler=_identify)

    recover_parser = commands.add_parser("recover", help="rebuild the bags a killed recorder never finalised")
    recover_parser.add_argument("source", type=Path, help="a run directory or a bag directory")
    recover_parser.set_defaults(handler=_recover)

    replay_parser = commands.add_parser("replay-controller",
                                        help="feed a run's measurements through the controller, compare commands")
    replay_parser.add_argument("bag", type=Path, help="closed-loop bag directory")
    replay_parser.add_argument("--tolerance", type=float, default=0.0, metavar="V",
                               help="largest difference from a recorded command still agreeing (default 0: "
                               "identical, as a lockstep run is on the machine that made it)")
    replay_parser.set_defaults(handler=_replay_controller)

    key_parser = commands.add_parser("rig-key", help="write a new random key for a rig's authenticated link")
    key_parser.add_argument("file", type=Path, help="the key file to create (mode 0600; never overwritten)")
    key_parser.set_defaults(handler=_rig_key)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "bench":
        args.scenarios = args.scenarios or ["paper-simulation", "paper-experiment"]
        args.solvers = args.solvers or ["daqp", "osqp", "reference"]
    try:
        return int(args.handler(args))
    except ConfigError as error:  # the user's settings: usage
        print(f"sma: error: {error}", file=sys.stderr)
        return 2
    except (BagError, DataError) as error:  # the user's bag or its data: usage
        print(f"sma {args.command}: error: {error}", file=sys.stderr)
        return 2
    except SmaError as error:  # the work itself failed (a node died, ...)
        print(f"sma {args.command}: {error}", file=sys.stderr)
        return 1
    except OSError as error:  # a file or directory the user named
        cause = f"disk full: {error.filename}" if error.errno == errno.ENOSPC else str(error)
        print(f"sma {args.command}: error: {cause}", file=sys.stderr)
        return 2

if __name__ == "__main__":
    sys.exit(main())
