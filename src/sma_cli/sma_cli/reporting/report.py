"""The run report (design: `report.json` beside the bags, and `report.png`), from the bags alone.

A closed-loop run's report compares its two bags; an identification run (a chirp, open loop, one
bag) gets its own: the excitation and how hot it made the wires, against the chirp's wire_limit_c."""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from sma_beam_model.joule import WIRE_NAMES
from sma_beam_model.run_figures import excess_integral, iae, settling_time_5pct_s
from sma_beam_model.scenario import Mode, PlantKind
from sma_beam_model.statespace import Matrix
from sma_cli.replay import recorded_configs
from sma_cli.reporting.wire_temperatures import wire_temperatures_c
from sma_common import topics
from sma_common.published_counts import read_published_counts
from sma_common.timing import Timing
from sma_hardware_bridge.shield import Trip
from sma_recording.bag_format import CLOSED, OPEN
from sma_recording.errors import BagError
from sma_recording.reader import RunBag, Series, read_run

SIM_STATS = "plant_sim_stats.json"  # real-time runs: the simulator's command latencies
RIG_STATS = "rig_stats.json"  # runs on the virtual rig: the timing at the device, alike
RIG_FILE = "rig.json"  # runs through the hardware bridge: which rig, which calibration
PUBLISHED_DIR = "published"  # PHASE/NODE.json: what each node published, per topic (sma run's nodes write it)


def published_counts_path(run_dir: Path, phase: str, node: str) -> Path:
    return run_dir / PUBLISHED_DIR / phase / f"{node}.json"


def _fallbacks_after_the_samples(diagnostics: Series) -> int:
    """The fallback ticks after the last tick that answered a new sample: in real time the MPC's
    silence ticks once the plant has stopped (a command answers the newest sample's stamp, so
    these repeat it), which give 0 V for stale data as they should and say nothing of the loop."""
    stamps = diagnostics.stamp_ns
    new_sample = np.flatnonzero(np.r_[True, np.diff(stamps) != 0])
    return int(np.sum(diagnostics.fields["fallback_active"][new_sample[-1] + 1:])) if stamps.size else 0


def _extent(values: Matrix) -> dict[str, float | None]:
    """min and max; None for a series with no samples."""
    if values.size == 0:
        return {"min": None, "max": None}
    return {"min": float(values.min()), "max": float(values.max())}


def _response(bag: RunBag) -> dict[str, float]:
    deflection = bag.get(topics.TIP_DEFLECTION)
    assert deflection is not None, f"{bag.path}: no tip_deflection"
    ts = bag.scenario.sample_time_s
    y = deflection.fields["deflection"]
    time_s = (deflection.stamp_ns - deflection.stamp_ns[0]) * 1e-9
    return {"settling_time_5pct_s": settling_time_5pct_s(time_s, y), "iae": iae(y, ts)}


def compute_report(closed: RunBag, opened: RunBag, run_dir: Path | None = None) -> dict[str, Any]:
    """Every figure of the design's run report, from the two bags of a run: the limits are those
    the MPC ran with (its recorded settings, where the bag has them)."""
    scenario = recorded_configs(closed)[0][1].scenario
    c = scenario.controller
    settings = closed.get(topics.MPC_SETTINGS)
    configuration = closed.scenario_text + ("" if settings is None else str(settings.fields["parameters_json"][0]))
    ts = scenario.sample_time_s
    temperature = closed.get(topics.WIRE_TEMPERATURE)
    power = closed.get(topics.WIRE_POWER)
    commands = closed.get(topics.VOLTAGE_COMMAND)
    diagnostics = closed.get(topics.MPC_DIAGNOSTICS)
    # A damaged run (a recorder that lost a topic) still gets its report, with those figures empty.
    t_c = np.empty(0) if temperature is None else temperature.fields["temperature"]
    p_w = np.empty(0) if power is None else power.fields["power"]
    closed_response, open_response = _response(closed), _response(opened)
    report: dict[str, Any] = {
        "scenario": scenario.name,
        "config_hash": hashlib.sha256(configuration.encode()).hexdigest()[:16],
        "Ts": ts,
        "duration_s": scenario.duration_s,
        "ticks": len(closed.get(topics.TIP_DEFLECTION) or ()),
        CLOSED: closed_response,
        OPEN: open_response,
        "iae_ratio": closed_response["iae"] / open_response["iae"] if open_response["iae"] else float("nan"),
        "max_abs_voltage_v": float(np.max(np.abs(commands.fields["voltage"]))) if commands else 0.0,
        "temperature_c": _extent(t_c),
        "power_w": _extent(p_w),
        "constraint_violation": {
            "temperature_upper_k_s": excess_integral(t_c, c.temperature_max_c, True, ts),
            "temperature_lower_k_s": excess_integral(t_c, c.temperature_min_c, False, ts),
            "power_upper_w_s": excess_integral(p_w, c.power_max_w, True, ts),
            "power_lower_w_s": excess_integral(p_w, c.power_min_w, False, ts),
        },
        "messages": {CLOSED: closed.message_counts, OPEN: opened.message_counts},
    }
    # Against the ticks the run was to make, not those recorded: a tail lost on every topic alike
    # (a recorder stalled at the end) leaves the recorded counts agreeing with each other.
    lost_at_end = {phase: missing for phase, bag in ((CLOSED, closed), (OPEN, opened))
                   if (missing := messages_lost_at_end(bag, bag.scenario.ticks, _published(run_dir, phase)))}
    report["messages_lost_at_end"] = lost_at_end
    report["dropped_messages"] = (sum(t["dropped"] for bag in (closed, opened) for t in bag.recorder.values())
                                  + sum(n for missing in lost_at_end.values() for n in missing.values()))
    wires = wire_temperatures_c(closed)
    if wires is not None:
        report["wire_temperatures_c"] = {
            name: {**_extent(wires[:, i]),
                   "upper_excess_k_s": excess_integral(wires[:, i], c.temperature_max_c, True, ts),
                   "lower_excess_k_s": excess_integral(wires[:, i], c.temperature_min_c, False, ts)}
            for i, name in enumerate(WIRE_NAMES)}
    if diagnostics is not None:
        statuses = Counter(diagnostics.fields["status_name"].tolist())
        solved = diagnostics.fields["status"] == 0
        report["solver"] = {"name": str(diagnostics.fields["solver_name"][-1]), "status_counts": dict(statuses),
                            "solve_time_us": Timing.of_seconds(diagnostics.fields["solve_time"][solved]).as_dict()}
        report["tick_time_us"] = Timing.of_seconds(diagnostics.fields["tick_time"]).as_dict()
        report["deadline_misses"] = int(diagnostics.fields["deadline_misses"].max())
        report["fallback_ticks"] = int(np.sum(diagnostics.fields["fallback_active"]))
        report["fallback_ticks_after_the_samples"] = _fallbacks_after_the_samples(diagnostics)
        yielded = diagnostics.fields.get("floor_yielded")  # a bag from before the field: none
        report["floor_yielded_ticks"] = 0 if yielded is None else int(np.sum(yielded))
        adaptation = _adaptation(diagnostics)
        if adaptation is not None:
            report["thermal_adaptation"] = adaptation
    on_rig = run_dir is not None and (run_dir / RIG_FILE).is_file()
    if not on_rig and closed.get(topics.SHIELD_STATUS) is not None:
        report["amplifier"] = _amplifier(closed)
    if run_dir is not None:
        for stats in (SIM_STATS, RIG_STATS):
            if (run_dir / stats).is_file():
                figures = json.loads((run_dir / stats).read_text())
                report["realtime"] = figures
                if "wire_guard" in figures:  # its peak, which only the simulator's stats keep
                    report.setdefault("amplifier", {})["wire_guard"] = figures["wire_guard"]
        if on_rig:
            report["rig"] = {**json.loads((run_dir / RIG_FILE).read_text()),
                             **{phase: _shield(bag) for phase, bag in ((CLOSED, closed), (OPEN, opened))}}
    return report


def _adaptation(diagnostics: Series) -> dict[str, Any] | None:
    """The online thermal adaptation's last estimates (None when it was off, or a bag from before it)."""
    fields = diagnostics.fields
    heating = fields.get("wire_heating_factor")
    if heating is None or heating.ndim != 2 or heating.shape[1] != 2:
        return None
    estimated = np.flatnonzero(np.isfinite(heating[:, 0]))
    if not estimated.size:
        return None
    last = int(estimated[-1])
    return {"ambient_offset_k": float(fields["ambient_offset"][last]),
            **{name: {"heating_factor": float(heating[last, i]),
                      "heating_factor_std": float(fields["wire_heating_factor_std"][last, i]),
                      "cooling_factor": float(fields["wire_cooling_factor"][last, i])}
               for i, name in enumerate(WIRE_NAMES)}}


def _amplifier(bag: RunBag) -> dict[str, Any]:
    """What the simulated amplifier did in the closed loop, from its last status (sent when done)."""
    shield = _shield(bag)
    return {"clipped_commands": shield["clamped_commands"],
            "several_sources_trips": shield["trips"].get("SEVERAL_SOURCES", 0), "trips": shield["trips"]}


def _shield(bag: RunBag) -> dict[str, Any]:
    """What the bridge's shield and device did in a phase, from its last status (sent as it stopped)."""
    status = bag.get(topics.SHIELD_STATUS)
    if status is None:
        return {}
    trips = status.fields["trips"][-1]
    return {"samples": int(status.fields["samples"][-1]),
            "trips": {reason.name: int(trips[reason]) for reason in Trip if reason < len(trips) and trips[reason]},
            **{name: int(status.fields[name][-1]) for name in ("clamped_commands", "malformed_frames",
                                                              "sequence_errors", "stale_samples", "device_silences",
                                                              "link_errors", "forged_frames",
                                                              "device_watchdog_trips")}}


# Topics with at least one message per tick of a completed run: the simulator's samples always;
# the MPC's answers in lockstep (with /clock), where it answers every sample exactly once (in real
# time it may skip a late sample, or tick on silence).
SAMPLE_TOPICS = (topics.TIP_DEFLECTION, topics.WIRE_TEMPERATURE, topics.WIRE_POWER)
LOCKSTEP_TOPICS = (topics.CLOCK, topics.MPC_DIAGNOSTICS, topics.VOLTAGE_COMMAND)


def messages_lost_at_end(bag: RunBag, ticks: int, published: dict[str, int] | None = None) -> dict[str, int]:
    """Per recorded topic, how many of a completed run's messages the bag lacks. Sequence numbers
    cannot show a missing tail (nothing after it arrives); what the nodes published can: where they
    wrote their counts (`published`, topic -> messages: `sma run`'s nodes do), the bag must hold
    every message of every topic they published. A bag without them is held to the run's ticks
    (through a rig: the samples the bridge's last recorded status counts)."""
    if published:
        expected = {topic: published[topic] for topic in bag.recorder if topic in published}
    else:
        status = bag.get(topics.SHIELD_STATUS)
        if status is not None:
            ticks = int(status.fields["samples"][-1])
        recorded = {topic.rsplit("/", 1)[-1]: topic for topic in bag.recorder}
        names = SAMPLE_TOPICS + (LOCKSTEP_TOPICS if topics.CLOCK.lstrip("/") in recorded else ())
        expected = {recorded[name.lstrip("/")]: ticks for name in names if name.lstrip("/") in recorded}
    lost = {}
    for topic, count in expected.items():
        # What the bag holds, read, not only what the recorder says it received.
        held = min(bag.recorder[topic]["received"], bag.message_counts.get(topic, 0))
        if held < count:
            lost[topic] = count - held
    return lost


def _published(run_dir: Path | None, phase: str) -> dict[str, int] | None:
    """What the nodes of a run's phase published, per topic; None where they wrote nothing."""
    directory = None if run_dir is None else run_dir / PUBLISHED_DIR / phase
    return read_published_counts(directory) if directory is not None and directory.is_dir() else None


def compute_identification_report(chirp: RunBag, run_dir: Path | None = None) -> dict[str, Any]:
    """What an identification run's chirp applied and how hot the wires got: the sensor's reading
    (the hotter wire) and, on the physical plant, each wire from the voltage applied, with the
    time spent above the chirp's wire_limit_c."""
    scenario = chirp.scenario
    assert scenario.chirp is not None, f"{chirp.path}: not an identification run"
    ts = scenario.sample_time_s
    power = chirp.get(topics.WIRE_POWER)
    temperature = chirp.get(topics.WIRE_TEMPERATURE)
    voltage = np.empty(0) if power is None else power.fields["voltage"]
    limit_c = scenario.chirp.wire_limit_c
    lost = messages_lost_at_end(chirp, scenario.ticks, _published(run_dir, OPEN))
    report: dict[str, Any] = {
        "scenario": scenario.name,
        "mode": Mode.CHIRP.value,
        "config_hash": hashlib.sha256(chirp.scenario_text.encode()).hexdigest()[:16],
        "Ts": ts,
        "duration_s": scenario.duration_s,
        "ticks": len(chirp.get(topics.TIP_DEFLECTION) or ()),
        "chirp": {"amplitude_v": scenario.chirp.amplitude_v, "start_hz": scenario.chirp.start_hz,
                  "end_hz": scenario.chirp.end_hz, "wire_limit_c": limit_c,
                  "shaped": scenario.plant.kind is PlantKind.PHYSICAL},
        "max_abs_voltage_v": float(np.max(np.abs(voltage))) if voltage.size else 0.0,
        "temperature_c": _extent(np.empty(0) if temperature is None else temperature.fields["temperature"]),
        "messages": {OPEN: chirp.message_counts},
        "messages_lost_at_end": {OPEN: lost} if lost else {},
        "dropped_messages": sum(t["dropped"] for t in chirp.recorder.values()) + sum(lost.values()),
    }
    wires = wire_temperatures_c(chirp)
    if wires is not None:
        report["wire_temperatures_c"] = {
            name: {**_extent(wires[:, i]), "above_limit_k_s": excess_integral(wires[:, i], limit_c, True, ts)}
            for i, name in enumerate(WIRE_NAMES)}
    if chirp.get(topics.SHIELD_STATUS) is not None:
        report["amplifier"] = _amplifier(chirp)
    return report


def write_report(run_dir: Path) -> dict[str, Any]:
    """report.json and report.png in `run_dir`, from its bags: the closed-loop report from both,
    an identification run's (no closed_loop bag, a chirp) from its one."""
    from sma_cli.reporting.plot import plot_identification, plot_run

    if (run_dir / CLOSED).exists() or not (run_dir / OPEN).exists():
        closed, opened = read_run(run_dir / CLOSED), read_run(run_dir / OPEN)
        report = compute_report(closed, opened, run_dir)
        plot_run(closed, opened, run_dir / "report.png")
    else:
        chirp = read_run(run_dir / OPEN)
        if chirp.scenario.mode is not Mode.CHIRP:
            raise BagError(f"{run_dir / CLOSED}: missing: a closed-loop run's report needs both its bags")
        report = compute_identification_report(chirp, run_dir)
        plot_identification(chirp, run_dir / "report.png")
    (run_dir / "report.json").write_text(json.dumps(report, indent=2))
    return report


def _range(extent: dict[str, float | None], decimals: int) -> str:
    low, high = extent["min"], extent["max"]
    return "none recorded" if low is None or high is None else f"{low:.{decimals}f} .. {high:.{decimals}f}"


def summary(report: dict[str, Any]) -> str:
    """A few lines for the terminal."""
    if report.get("mode") == Mode.CHIRP.value:
        return _identification_summary(report)
    lines = [
        f"scenario {report['scenario']} ({report['ticks']} ticks at Ts = {report['Ts']} s)",
        *([_rig_line(report["rig"])] if "rig" in report else []),
        f"settling time (5 %): closed loop {report[CLOSED]['settling_time_5pct_s']:.2f} s, "
        f"open loop {report[OPEN]['settling_time_5pct_s']:.2f} s",
        f"IAE: closed/open = {report['iae_ratio']:.3f}; max |u| = {report['max_abs_voltage_v']:.2f} V",
        f"temperature {_range(report['temperature_c'], 2)} degC, power {_range(report['power_w'], 3)} W",
        *[f"{name} wire (from the voltage applied): {_range(extent, 2)} degC"
          for name, extent in report.get("wire_temperatures_c", {}).items()],
    ]
    if "solver" in report:
        solve = report["solver"]["solve_time_us"]
        lines.append(f"solver {report['solver']['name']}: {report['solver']['status_counts']}, solve median "
                     f"{solve['median']:.1f} us, p99 {solve['p99']:.1f} us; fallback ticks "
                     f"{report['fallback_ticks']} ({report['fallback_ticks_after_the_samples']} after the last "
                     f"sample); deadline misses {report['deadline_misses']}"
                     + (f"; the temperature floor out of reach, lifted {report['floor_yielded_ticks']} ticks"
                        if report.get("floor_yielded_ticks") else ""))
    lines += _messages_and_amplifier(report)
    realtime = report.get("realtime", {})
    if "command_latency_us" in realtime:
        latency = realtime["command_latency_us"]
        where = " at the device" if "rig" in report else ""
        unanswered = (f"; samples unanswered {realtime['unanswered_samples']}" if "unanswered_samples" in realtime
                      else "")
        lines.append(f"command latency{where}: median {latency['median']:.0f} us, p99 {latency['p99']:.0f} us, max "
                     f"{latency['max']:.0f} us; late commands {realtime['late_commands']} of {latency['count']}"
                     + unanswered)
    if "plant_period_jitter_us" in realtime:  # the simulator's timer, or the rig's sample clock
        jitter = realtime["plant_period_jitter_us"]
        lines.append(f"plant timer jitter: median {jitter['median']:.0f} us, p99 {jitter['p99']:.0f} us, max "
                     f"{jitter['max']:.0f} us")
    return "\n".join(lines)


def _identification_summary(report: dict[str, Any]) -> str:
    chirp = report["chirp"]
    shaped = (f", its amplitude scheduled to keep the wires below {chirp['wire_limit_c']:g} degC" if chirp["shaped"]
              else " (the paper's, on the linear plant)")
    lines = [
        f"scenario {report['scenario']}: identification chirp ({report['ticks']} ticks at Ts = {report['Ts']} s)",
        f"chirp {chirp['start_hz']:g} to {chirp['end_hz']:g} Hz, max |u| = {report['max_abs_voltage_v']:.2f} V of "
        f"{chirp['amplitude_v']:g} V{shaped}",
        f"peak wire temperature: sensor (the hotter wire) {_range(report['temperature_c'], 2)} degC",
        *[f"{name} wire (from the voltage applied): {_range(extent, 2)} degC, "
          f"{extent['above_limit_k_s']:.3f} K s above {chirp['wire_limit_c']:g} degC"
          for name, extent in report.get("wire_temperatures_c", {}).items()],
        *_messages_and_amplifier(report),
    ]
    return "\n".join(lines)


def _messages_and_amplifier(report: dict[str, Any]) -> list[str]:
    lines = [f"messages dropped: {report['dropped_messages']}" + (
        f" (lost at the end: {report['messages_lost_at_end']})" if report["messages_lost_at_end"] else "")]
    amplifier = report.get("amplifier", {})
    if amplifier:
        guard = amplifier.get("wire_guard")
        lines.append(f"amplifier: {amplifier.get('clipped_commands', 0)} commands clipped, "
                     f"{amplifier.get('several_sources_trips', 0)} times a second command source, trips "
                     f"{amplifier.get('trips') or 'none'}"
                     + (f"; wire model peak {guard['peak_modelled_c']:.1f} degC" if guard else ""))
    return lines


def _rig_line(rig: dict[str, Any]) -> str:
    closed = rig.get(CLOSED, {})
    trips = {name: n for name, n in closed.get("trips", {}).items() if name != "STOPPED"}
    return (f"plant: rig {rig['rig']} through the hardware bridge; closed loop: {closed.get('samples', 0)} samples, "
            f"shield trips {trips or 'none'} (besides the stop), {closed.get('clamped_commands', 0)} commands clamped, "
            f"{closed.get('malformed_frames', 0)} malformed frames, {closed.get('link_errors', 0)} link errors, "
            f"{closed.get('forged_frames', 0)} forged frames, the rig's own watchdog "
            f"{closed.get('device_watchdog_trips', 0)} times")
