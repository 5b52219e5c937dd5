"""The study's summary plot: a metric over its two main axes as a heat map (each cell the mean of
its cases), one beside another for each value of `plot.panels` (small multiples on one colour
scale), or over one axis as points; failed cases are left out and counted in the title."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .spec import METRICS, StudySpec

PLOT_FILE = "study.png"


def plot_study(spec: StudySpec, rows: list[dict[str, str]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metric = spec.plot.get("metric", METRICS[0])
    panels_key = spec.plot.get("panels")
    axis_keys = [key for key in spec.keys if key != panels_key]
    x_key = spec.plot.get("x", axis_keys[0] if axis_keys else spec.keys[0])
    y_key = spec.plot.get("y", next((k for k in axis_keys if k != x_key), None))
    good = [row for row in rows if not row["error"] and math.isfinite(float(row[metric]))]
    panels = _sorted({row[panels_key] for row in rows}) if panels_key else [None]
    figure, axes = plt.subplots(1, len(panels), figsize=(4.0 + 3.6 * len(panels), 4.8), squeeze=False,
                                constrained_layout=True)
    values = [float(row[metric]) for row in good]
    scale = (min(values), max(values)) if values else (0.0, 1.0)
    for ax, panel in zip(axes[0], panels, strict=True):
        cases = [row for row in good if panels_key is None or row[panels_key] == panel]
        if y_key is None:
            ax.plot([_value(row[x_key]) for row in cases], [float(row[metric]) for row in cases], "o")
            ax.set_ylabel(metric)
        else:
            image = _heat_map(ax, rows, cases, x_key, y_key, metric, scale)
        ax.set_xlabel(x_key)
        if panels_key is not None:
            ax.set_title(f"{panels_key} = {_label(str(panel))}", fontsize=9)
    if y_key is not None:
        figure.colorbar(image, ax=list(axes[0]), label=metric)
    failed = len(rows) - len(good)
    figure.suptitle(f"{spec.scenario}: {metric} over {len(good)} cases" + (f" ({failed} failed)" if failed else ""))
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _heat_map(ax: Any, rows: list[dict[str, str]], cases: list[dict[str, str]], x_key: str, y_key: str,
              metric: str, scale: tuple[float, float]) -> Any:
    """Cells over every value the study gave x and y (a cell without a good case left blank)."""
    xs, ys = _sorted({row[x_key] for row in rows}), _sorted({row[y_key] for row in rows})
    cells = np.full((len(ys), len(xs)), np.nan)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            values = [float(row[metric]) for row in cases if row[x_key] == x and row[y_key] == y]
            cells[j, i] = np.mean(values) if values else np.nan
    image = ax.imshow(cells, origin="lower", aspect="auto", cmap="viridis", vmin=scale[0], vmax=scale[1])
    for j in range(len(ys)):
        for i in range(len(xs)):
            if np.isfinite(cells[j, i]):
                ax.text(i, j, f"{cells[j, i]:.3g}", ha="center", va="center", color="w", fontsize=8)
    ax.set_xticks(range(len(xs)), [_label(x) for x in xs])
    ax.set_yticks(range(len(ys)), [_label(y) for y in ys])
    ax.set_ylabel(y_key)
    return image


def _sorted(texts: set[str]) -> list[str]:
    return sorted(texts, key=lambda text: (isinstance(_value(text), str), _value(text)))


def _value(text: str) -> float | str:
    try:
        return float(text)
    except ValueError:
        return text


def _label(text: str) -> str:
    value = _value(text)
    return f"{value:.3g}" if isinstance(value, float) else text
