"""report.png: deflection (open vs closed loop) with its 5 % band and settling time, its envelope on
a log scale (the damping visible where the full-scale traces overlap), voltage, power and
temperature with their limits, as in the paper's Fig. 5 and 6; the temperature the MPC predicted
beside the one measured, and on the physical plant each wire's temperature too."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from scipy.ndimage import maximum_filter1d

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from sma_beam_model.deformation import mode_figures
from sma_beam_model.errors import ConfigError
from sma_beam_model.joule import WIRE_NAMES
from sma_beam_model.run_figures import SETTLING_FRACTION, settling_time_5pct_s
from sma_beam_model.scenario import PlantKind
from sma_cli.reporting.wire_temperatures import wire_temperatures_c
from sma_common import topics
from sma_recording.reader import FIRST_PREDICTED_TEMPERATURE, RunBag, Series

LEGEND_OFF_THE_TRACES = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0, "fontsize": 8}


def plot_run(closed: RunBag, opened: RunBag, path: Path) -> None:
    _save(run_figure(closed, opened), path)


def run_figure(closed: RunBag, opened: RunBag) -> Any:
    """The report's figure of a run (its five panels top to bottom)."""
    c = closed.scenario.controller
    fig, axes = plt.subplots(5, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
    _plot_deflection(axes[0], axes[1], closed, opened)
    fig.suptitle(f"{closed.scenario.name}: {closed.scenario.description}", fontsize=10)
    _plot_with_limits(axes[2], closed.get(topics.VOLTAGE_COMMAND), "voltage", (c.voltage_min_v, c.voltage_max_v),
                      "voltage u [V]", color="C1")
    physical = closed.scenario.plant.kind is PlantKind.PHYSICAL
    _plot_with_limits(axes[3], closed.get(topics.WIRE_POWER), "power", (c.power_min_w, c.power_max_w),
                      "power P [W]" if physical else "eq. 5's power state P [W]\n(a model state, not electrical power)")
    _plot_with_limits(axes[4], closed.get(topics.WIRE_TEMPERATURE), "temperature",
                      (c.temperature_min_c, c.temperature_max_c), "temperature T [degC]",
                      label="measured (the hotter wire)" if physical else "measured")
    _plot_predicted_temperature(axes[4], closed)
    _plot_wires(axes[4], closed)
    axes[4].legend(**LEGEND_OFF_THE_TRACES)
    _finish(axes)
    return fig


def _seconds(series: Series) -> np.ndarray:
    return np.asarray((series.stamp_ns - series.stamp_ns[0]) * 1e-9)


def _plot_deflection(ax: Any, envelope_ax: Any, closed: RunBag, opened: RunBag) -> None:
    """The deflection with the band it settles into and when each run enters it for good; below, its
    envelope (the largest |y| within one period of the beam) on a log scale."""
    window = _samples_per_period(closed)
    for bag, label, color in ((opened, "open loop", "0.6"), (closed, "MPC", "C0")):
        y = bag.get(topics.TIP_DEFLECTION)
        if y is None:
            continue
        time_s, deflection_mm = _seconds(y), y.fields["deflection"] * 1e3
        settled_s = settling_time_5pct_s(time_s, deflection_mm)
        ax.plot(time_s, deflection_mm, label=label, linewidth=0.8, color=color)
        envelope_ax.semilogy(time_s, maximum_filter1d(np.abs(deflection_mm), window), label=label, color=color)
        for axis in (ax, envelope_ax):
            axis.axvline(settled_s, color=color, linestyle=":", linewidth=1.0)
        envelope_ax.annotate(f"{label} settles {settled_s:.2f} s", (settled_s, 1.0), xycoords=("data", "axes fraction"),
                             xytext=(3, -12 if bag is closed else -24), textcoords="offset points", fontsize=8,
                             color=color)
        if bag is closed:
            band_mm = SETTLING_FRACTION * abs(deflection_mm[0])
            ax.axhspan(-band_mm, band_mm, color="C0", alpha=0.15, label="5 % band")
            envelope_ax.axhline(band_mm, color="k", linestyle="--", linewidth=0.8, label="5 % band")
    ax.set_ylabel("deflection [mm]")
    ax.legend(**LEGEND_OFF_THE_TRACES)
    envelope_ax.set_ylabel("envelope |y| [mm]")
    envelope_ax.legend(**LEGEND_OFF_THE_TRACES)


def _samples_per_period(bag: RunBag) -> int:
    """One period of the model's beam in samples: the envelope's window (0.25 s where the model is
    not a second-order one)."""
    try:
        period_s = 1.0 / mode_figures(bag.models.deformation).natural_frequency_hz
    except ConfigError:
        period_s = 0.25
    return max(1, round(period_s / bag.scenario.sample_time_s))


def _plot_with_limits(ax: Any, series: Series | None, field: str, limits: tuple[float | None, float | None],
                      ylabel: str, color: str = "C2", label: str | None = None) -> None:
    """One recorded field and its limits (dashed; a limit the scenario does not set is not drawn)."""
    if series is not None:
        ax.plot(_seconds(series), series.fields[field], linewidth=0.6, color=color, label=label)
    for limit in limits:
        if limit is not None:
            ax.axhline(limit, color="k", linestyle="--", linewidth=0.8)
    ax.set_ylabel(ylabel)


def _plot_predicted_temperature(ax: Any, bag: RunBag) -> None:
    """T(k+1) as the MPC predicted it at tick k, drawn at k+1 beside the measurement."""
    diagnostics, measured = bag.get(topics.MPC_DIAGNOSTICS), bag.get(topics.WIRE_TEMPERATURE)
    if diagnostics is None or measured is None or FIRST_PREDICTED_TEMPERATURE not in diagnostics.fields:
        return
    time_s = (diagnostics.stamp_ns - measured.stamp_ns[0]) * 1e-9 + bag.scenario.sample_time_s
    ax.plot(time_s, diagnostics.fields[FIRST_PREDICTED_TEMPERATURE], linewidth=0.8, linestyle="--", color="C6",
            label="MPC's prediction, one sample ahead")


def _plot_wires(ax: Any, closed: RunBag) -> None:
    """Each wire's temperature from the Joule model, where the run has one (the physical plant)."""
    power = closed.get(topics.WIRE_POWER)
    wires = wire_temperatures_c(closed)
    if power is None or wires is None:
        return
    for i, name in enumerate(WIRE_NAMES):
        ax.plot(_seconds(power), wires[:, i], linewidth=0.6, color=f"C{3 + i}", label=f"{name} wire")


def plot_identification(chirp: RunBag, path: Path) -> None:
    """An identification run: the chirp's voltage, and the wires' temperatures against its wire_limit_c."""
    scenario = chirp.scenario
    assert scenario.chirp is not None
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, constrained_layout=True)
    axes[0].set_title(f"{scenario.name}: {scenario.description}")
    _plot_with_limits(axes[0], chirp.get(topics.TIP_DEFLECTION), "deflection", (None, None), "deflection [m]",
                      color="C0")
    _plot_with_limits(axes[1], chirp.get(topics.WIRE_POWER), "voltage", (None, None), "voltage u [V]", color="C1")
    _plot_with_limits(axes[2], chirp.get(topics.WIRE_TEMPERATURE), "temperature", (None, scenario.chirp.wire_limit_c),
                      "temperature T [degC]", label="measured (the hotter wire)")
    _plot_wires(axes[2], chirp)
    axes[2].legend(**LEGEND_OFF_THE_TRACES)
    _finish(axes)
    _save(fig, path)


def _finish(axes: Any) -> None:
    """The time axis labelled under the last panel, every panel gridded."""
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)


def _save(fig: Any, path: Path) -> None:
    fig.savefig(path, dpi=110)
    plt.close(fig)
