"""`sma identify`: a recorded open-loop run to a model file, its validation figures and plot.

Reads any bag with the deflection, voltage, power and temperature topics (from `sma run`, the
hardware bridge or elsewhere), runs the identification of sma_beam_model.identification, and
writes MODEL.yaml (the model file the MPC loads), MODEL.validation.json and MODEL.validation.png.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from sma_beam_model.identification import DEFAULT_MIN_FIT_PERCENT, PAPER_SAMPLE_TIME_S
from sma_beam_model.identification.identify import AUTO, Identification, Structure, check_fit, identify
from sma_beam_model.identification.recording import SIGNALS, recording_from_signals
from sma_beam_model.model_file import BeamModels, models_to_yaml
from sma_beam_model.scenario import ThermalKind
from sma_beam_model.statespace import StateSpace
from sma_common import topics
from sma_recording.bag_format import MODEL_KEY
from sma_recording.errors import BagError
from sma_recording.reader import read_series

THERMAL_METHODS = {
    ThermalKind.LINEAR_EQ5: "eq. 5 by prediction-error minimisation (output error), power and temperature weighted "
                            "by their noise",
    ThermalKind.JOULE: "Joule heating per wire (use with thermal.kind: joule): resistance by least squares of the "
                       "power on each wire's side, heat capacity, cooling and ambient by prediction-error "
                       "minimisation of the temperature the sensor reads (the hotter wire), both wires alike",
}
TOPIC_FIELDS = {topics.TIP_DEFLECTION: ("deflection",), topics.WIRE_POWER: ("power", "voltage"),
                topics.WIRE_TEMPERATURE: ("temperature",)}


@dataclass(frozen=True)
class IdentifyOptions:
    source: Path  # a bag directory, or a run directory holding open_loop/
    structure: Structure = Structure.PAPER
    sample_time_s: float | None = PAPER_SAMPLE_TIME_S
    out: Path | None = None  # default: identified.yaml in the run directory (or beside the bag)
    min_fit_percent: float = DEFAULT_MIN_FIT_PERCENT
    thermal: str = AUTO  # the thermal structure: auto, linear-eq5 or joule


def bag_of(source: Path) -> Path:
    """The bag to identify from: `source` itself, or the open-loop (else closed-loop) bag of a run."""
    for candidate in (source, source / "open_loop", source / "closed_loop"):
        if (candidate / "metadata.yaml").is_file():
            return candidate
    raise BagError(f"{source}: neither a bag directory nor a run directory with open_loop/ or closed_loop/")


def run_identify(options: IdentifyOptions, progress: Callable[[str], None]) -> dict[str, Any]:
    started = time.monotonic()
    bag = bag_of(options.source)
    progress(f"reading {bag}")
    series = read_series(bag, TOPIC_FIELDS, lambda fraction: progress(f"reading: {fraction:.0%}"))
    signals = {}
    for name in SIGNALS:
        topic, field = name.split(".")
        found = series.get("/" + topic)
        if found is not None:
            signals[name] = (found.stamp_ns, found.fields[field])
    recording = recording_from_signals(signals)
    result = identify(recording, options.sample_time_s, progress, options.thermal)
    check_fit(result, options.min_fit_percent, options.structure)
    out = options.out or (options.source if bag != options.source else bag.parent) / "identified.yaml"
    report = _report(result, bag, options, time.monotonic() - started)
    written = _write_models(result, report, options.structure, out)
    report["model_files"] = [str(path) for path in written]
    report["reference_model"] = _against_recorded_model(bag, result)
    out.with_suffix(".validation.json").write_text(json.dumps(report, indent=2) + "\n")
    plot_validation(result, out.with_suffix(".validation.png"))
    return report


def _write_models(result: Identification, report: dict[str, Any], structure: Structure, out: Path) -> list[Path]:
    fits = result.validation_fit_percent
    start, end = report["time_span_s"]
    common = (f"sma identify from {report['bag']}, t = {start:.3f} to {end:.3f} s ({report['samples']} samples at "
              f"{report['recorded_sample_time_s']:g} s); "
              f"thermal model: {THERMAL_METHODS[result.thermal_kind]}, validation fit power "
              f"{fits['power']:.1f} %, temperature {fits['temperature']:.1f} %; ")
    errors = "; ".join(f"{k} {e['value']:.6g} +- {e['standard_error']:.2g} {e['unit']}"
                       for part in ("deformation", "thermal") for k, e in report["parameters"][part].items())
    paper = BeamModels(out.stem, common + "deformation model: eq. 2 by prediction-error minimisation, validation "
                       f"fit {fits['deflection_paper']:.1f} %. Standard errors: " + errors,
                       result.deformation.model, result.thermal.model)
    free = BeamModels(out.stem + "-free", common + "deformation model: free second-order, subspace identification "
                      f"(PO-MOESP) at the recorded rate, validation fit {fits['deflection_free']:.1f} %",
                      result.free_deformation.model, result.thermal.model)
    comment = "Identified by `sma identify`; figures in the .validation.json beside this file."
    targets = {Structure.PAPER: [(out, paper)], Structure.FREE: [(out, free)],
               Structure.BOTH: [(out, paper), (out.with_name(out.stem + "-free.yaml"), free)]}[structure]
    out.parent.mkdir(parents=True, exist_ok=True)
    for path, models in targets:
        path.write_text(models_to_yaml(models, comment))
    return [path for path, _ in targets]


def _report(result: Identification, bag: Path, options: IdentifyOptions, elapsed_s: float) -> dict[str, Any]:
    recording = result.recording
    return {
        "bag": str(bag),
        "time_span_s": [recording.start_s, recording.start_s + recording.duration_s],
        "samples": recording.samples,
        "recorded_sample_time_s": recording.sample_time_s,
        "fit_sample_time_s": result.grid.sample_time_s,
        "structure": options.structure.value,
        "method": {"deformation": "eq. 2, prediction-error minimisation (output error), started from the free model",
                   "free_deformation": "PO-MOESP subspace identification at the recorded rate, B and x0 by "
                                       "least squares, made continuous (matrix logarithm)",
                   "thermal": THERMAL_METHODS[result.thermal_kind],
                   "validation": "every fifth block of about 3 s kept out of every fit"},
        "thermal_kind": result.thermal_kind.value,
        "thermal_candidates": result.thermal_candidates,
        "parameters": {"deformation": {k: e.as_dict() for k, e in result.deformation.parameters.items()},
                       "thermal": {k: e.as_dict() for k, e in result.thermal.parameters.items()}},
        **({} if result.joule is None else {"joule": {
            "wires": {k: e.as_dict() for k, e in result.joule.per_wire.items()},
            "hotter_share": result.joule.hotter_share, "structure": result.joule.structure,
            "bic": result.joule.bic}}),
        "free_deformation": {**_matrices(result.free_deformation.model), **_figures(result.free_deformation.model)},
        "validation_fit_percent": result.validation_fit_percent,
        "estimation_fit_percent": result.estimation_fit_percent,
        "excited_band_hz": list(result.excited_band_hz),
        "repaired_samples": recording.repaired,
        "warnings": result.warnings,
        "elapsed_s": elapsed_s,
    }


def _matrices(model: StateSpace) -> dict[str, Any]:
    return {key: getattr(model, key).tolist() for key in "ABC"}


def _figures(model: StateSpace) -> dict[str, float]:
    omega = math.sqrt(float(np.linalg.det(model.A)))
    return {"natural_frequency_hz": omega / (2 * math.pi), "damping_ratio": -float(np.trace(model.A)) / (2 * omega)}


def _against_recorded_model(bag: Path, result: Identification) -> dict[str, Any] | None:
    """The relative error of each eq. 29 entry against the model a simulated bag was made with."""
    custom = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"].get("custom_data")
    if not custom or MODEL_KEY not in custom:
        return None
    from sma_beam_model.model_file import parse_models

    recorded = parse_models(yaml.safe_load(custom[MODEL_KEY]))
    if recorded.deformation.is_discrete or recorded.thermal.is_discrete:
        return None
    truth = {"stiffness_per_mass": -recorded.deformation.A[1, 0], "damping_per_mass": -recorded.deformation.A[1, 1],
             "gain_per_mass": recorded.deformation.B[1, 0], "power_rate_per_volt": recorded.thermal.B[0, 0],
             "inverse_heat_capacity": recorded.thermal.A[1, 0], "cooling_rate": -recorded.thermal.A[1, 1]}
    estimates = result.deformation.parameters | result.thermal.parameters
    return {"name": recorded.name,
            "relative_error": {k: estimates[k].value / float(v) - 1 for k, v in truth.items()}}


def plot_validation(result: Identification, path: Path) -> None:
    """Measured against modelled deflection (whole record and around its peak) and temperature, like Fig. 4."""
    times = np.arange(result.deformation.measured.shape[1]) * result.grid.sample_time_s
    validation = result.grid.resampled_validation
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), constrained_layout=True)
    peak = int(np.argmax(np.abs(result.deformation.measured[0])))
    window = slice(max(peak - int(1.0 / result.grid.sample_time_s), 0), peak + int(1.0 / result.grid.sample_time_s))
    for ax, part in ((axes[0], slice(None)), (axes[1], window)):
        ax.plot(times[part], 1e3 * result.deformation.measured[0, part], color="0.6", label="measured")
        ax.plot(times[part], 1e3 * result.deformation.simulated[0, part], color="C0", lw=0.8,
                label=f"eq. 2 model ({result.validation_fit_percent['deflection_paper']:.1f} %)")
        ax.plot(times[part], 1e3 * result.free_deformation.simulated[0, part], color="C1", lw=0.8, ls="--",
                label=f"free model ({result.validation_fit_percent['deflection_free']:.1f} %)")
        ax.set_ylabel("deflection [mm]")
    axes[0].legend(loc="upper right", fontsize="small")
    axes[0].set_title("fit % on the validation blocks (shaded)")
    ax = axes[2]
    ax.plot(times, result.thermal.measured[1], color="0.6", label="measured")
    ax.plot(times, result.thermal.simulated[1], color="C3", lw=0.8,
            label=f"{result.thermal_kind.value} model ({result.validation_fit_percent['temperature']:.1f} %)")
    ax.set_ylabel("temperature [degC]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize="small")
    for ax in (axes[0], axes[2]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], validation.astype(np.int8), [0]])))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            ax.axvspan(times[a], times[b - 1], color="C2", alpha=0.1, lw=0)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary(report: dict[str, Any]) -> str:
    lines = [f"identified from {report['bag']}: {report['samples']} samples at {report['recorded_sample_time_s']:g} s "
             f"in {report['elapsed_s']:.1f} s"]
    reference = report.get("reference_model") or {}
    for part in ("deformation", "thermal"):
        lines.append(f"{part}:")
        for name, e in report["parameters"][part].items():
            error = reference.get("relative_error", {}).get(name)
            against = "" if error is None else f"   ({error:+.3%} against {reference['name']})"
            lines.append(f"  {name:24s} {e['value']:12.6g} +- {e['standard_error']:.2g} {e['unit']}{against}")
    tried = ", ".join(f"{k} {v:.1f} %" if isinstance(v, float) else f"{k}: {v}"
                      for k, v in report["thermal_candidates"].items())
    lines.append(f"thermal structure: {report['thermal_kind']} (validation temperature fit: {tried})")
    if "joule" in report:
        joule = report["joule"]
        shares = ", ".join(f"{name} {share:.0%}" for name, share in joule["hotter_share"].items())
        decided = (f"{joule['structure']}, decided by the BIC: shared {joule['bic']['shared']:.0f}, per wire "
                   f"{joule['bic']['per_wire']:.0f}" if "per_wire" in joule["bic"] else
                   "shared: a wire the sensor hardly reads cannot be told apart")
        lines.append(f"  per wire (the hotter, as the sensor reads it: {shares}; {decided}):")
        lines += [f"    {name:22s} {e['value']:12.6g} +- {e['standard_error']:.2g} {e['unit']}"
                  for name, e in joule["wires"].items()]
    fits = ", ".join(f"{k} {v:.1f} %" for k, v in report["validation_fit_percent"].items())
    lines.append(f"validation fit: {fits}")
    lines += [f"warning: {w}" for w in report["warnings"]]
    lines += [f"wrote {path}" for path in report["model_files"]]
    return "\n".join(lines)
