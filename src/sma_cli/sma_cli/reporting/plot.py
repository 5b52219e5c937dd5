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

    def seconds(series: Series) -> np.ndarray:
        return np.asarray((series.stamp_ns - series.stamp_ns[0]) * 1e-9)

    ax = axes[0]
    for bag, label, style in ((opened, "open loop", {"color": "0.6"}), (closed, "MPC", {"color": "C0"})):
        y = bag.get(topics.TIP_DEFLECTION)
        if y is not None:
            ax.plot(seconds(y), y.fields["deflection"] * 1e3, label=label, linewidth=0.8, **style)
    ax.set_ylabel("deflection [mm]")
    ax.legend(loc="upper right")
    ax.set_title(f"{closed.scenario.name}: {closed.scenario.description}")

    u = closed.get(topics.VOLTAGE_COMMAND)
    if u is not None:
        axes[1].plot(seconds(u), u.fields["voltage"], linewidth=0.6, color="C1")
    for limit in (c.voltage_min_v, c.voltage_max_v):
        axes[1].axhline(limit, color="k", linestyle="--", linewidth=0.8)
    axes[1].set_ylabel("voltage u [V]")

    rows: tuple[tuple[Any, str, str, float | None, float | None, str], ...] = (
            (axes[2], topics.WIRE_POWER, "power", c.power_min_w, c.power_max_w, "power P [W]"),
            (axes[3], topics.WIRE_TEMPERATURE, "temperature", c.temperature_min_c, c.temperature_max_c,
             "temperature T [degC]"))
    for ax, topic, field, low, high, label in rows:
        series = closed.get(topic)
        if series is not None:
            ax.plot(seconds(series), series.fields[field], linewidth=0.6, color="C2")
        for state_limit in (low, high):
            if state_limit is not None:
                ax.axhline(state_limit, color="k", linestyle="--", linewidth=0.8)
        ax.set_ylabel(label)
    power = closed.get(topics.WIRE_POWER)
    wires = wire_temperatures_c(closed)
    if power is not None and wires is not None:
        for i, name in enumerate(WIRE_NAMES):
            axes[3].plot(seconds(power), wires[:, i], linewidth=0.6, color=f"C{3 + i}", label=f"{name} wire")
        axes[3].plot([], [], linewidth=0.6, color="C2", label="measured (the hotter)")
        axes[3].legend(loc="upper right")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
