"""report.png: deflection (open vs closed loop), voltage, power and temperature with their limits,
as in the paper's Fig. 5 and 6; on the physical plant each wire's temperature too."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from sma_beam_model.joule import WIRE_NAMES
from sma_cli.reporting.wire_temperatures import wire_temperatures_c
from sma_common import topics
from sma_recording.reader import RunBag, Series


def plot_run(closed: RunBag, opened: RunBag, path: Path) -> None:
    c = closed.scenario.controller
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, constrained_layout=True)
    _plot_deflection(axes[0], closed, opened)
    axes[0].set_title(f"{closed.scenario.name}: {closed.scenario.description}")
    _plot_with_limits(axes[1], closed.get(topics.VOLTAGE_COMMAND), "voltage", (c.voltage_min_v, c.voltage_max_v),
                      "voltage u [V]", color="C1")
    _plot_with_limits(axes[2], closed.get(topics.WIRE_POWER), "power", (c.power_min_w, c.power_max_w),
                      "power P [W]")
    _plot_with_limits(axes[3], closed.get(topics.WIRE_TEMPERATURE), "temperature",
                      (c.temperature_min_c, c.temperature_max_c), "temperature T [degC]")
    _plot_wires(axes[3], closed)
    _save(fig, axes, path)


def _seconds(series: Series) -> np.ndarray:
    return np.asarray((series.stamp_ns - series.stamp_ns[0]) * 1e-9)


def _plot_deflection(ax: Any, closed: RunBag, opened: RunBag) -> None:
    for bag, label, color in ((opened, "open loop", "0.6"), (closed, "MPC", "C0")):
        y = bag.get(topics.TIP_DEFLECTION)
        if y is not None:
            ax.plot(_seconds(y), y.fields["deflection"] * 1e3, label=label, linewidth=0.8, color=color)
    ax.set_ylabel("deflection [mm]")
    ax.legend(loc="upper right")


def _plot_with_limits(ax: Any, series: Series | None, field: str, limits: tuple[float | None, float | None],
                      label: str, color: str = "C2") -> None:
    """One recorded field and its limits (dashed; a limit the scenario does not set is not drawn)."""
    if series is not None:
        ax.plot(_seconds(series), series.fields[field], linewidth=0.6, color=color)
    for limit in limits:
        if limit is not None:
            ax.axhline(limit, color="k", linestyle="--", linewidth=0.8)
    ax.set_ylabel(label)


def _plot_wires(ax: Any, closed: RunBag) -> None:
    """Each wire's temperature from the Joule model, where the run has one (the physical plant)."""
    power = closed.get(topics.WIRE_POWER)
    wires = wire_temperatures_c(closed)
    if power is None or wires is None:
        return
    for i, name in enumerate(WIRE_NAMES):
        ax.plot(_seconds(power), wires[:, i], linewidth=0.6, color=f"C{3 + i}", label=f"{name} wire")
    ax.plot([], [], linewidth=0.6, color="C2", label="measured (the hotter)")
    ax.legend(loc="upper right")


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
                      "temperature T [degC]")
    _plot_wires(axes[2], chirp)
    _save(fig, axes, path)


def _save(fig: Any, axes: Any, path: Path) -> None:
    """The time axis labelled under the last panel, every panel gridded, the figure written and closed."""
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
