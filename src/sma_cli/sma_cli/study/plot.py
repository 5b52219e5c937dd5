"""The study's summary plot: a metric over its two main axes (a heat map, each cell the mean of
its cases), or over one axis as points; failed cases are left out and counted in the title."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .spec import METRICS, StudySpec

PLOT_FILE = "study.png"


def plot_study(spec: StudySpec, rows: list[dict[str, str]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metric = spec.plot.get("metric", METRICS[0])
    keys = spec.keys
    x_key = spec.plot.get("x", keys[0])
    y_key = spec.plot.get("y", next((k for k in keys if k != x_key), None))
    good = [row for row in rows if not row["error"] and math.isfinite(float(row[metric]))]
    figure, axes = plt.subplots(figsize=(7.0, 4.8), constrained_layout=True)
    if y_key is None:
        axes.plot([_value(row[x_key]) for row in good], [float(row[metric]) for row in good], "o")
        axes.set_xlabel(x_key)
        axes.set_ylabel(metric)
    else:
        xs, ys = sorted({row[x_key] for row in rows}, key=_value), sorted({row[y_key] for row in rows}, key=_value)
        cells = np.full((len(ys), len(xs)), np.nan)
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                values = [float(row[metric]) for row in good if row[x_key] == x and row[y_key] == y]
                cells[j, i] = np.mean(values) if values else np.nan
        image = axes.imshow(cells, origin="lower", aspect="auto", cmap="viridis")
        for j in range(len(ys)):
            for i in range(len(xs)):
                if np.isfinite(cells[j, i]):
                    axes.text(i, j, f"{cells[j, i]:.3g}", ha="center", va="center", color="w", fontsize=8)
        axes.set_xticks(range(len(xs)), [_label(x) for x in xs])
        axes.set_yticks(range(len(ys)), [_label(y) for y in ys])
        axes.set_xlabel(x_key)
        axes.set_ylabel(y_key)
        figure.colorbar(image, ax=axes, label=metric)
    failed = len(rows) - len(good)
    axes.set_title(f"{spec.scenario}: {metric} over {len(good)} cases" + (f" ({failed} failed)" if failed else ""))
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _value(text: str) -> float | str:
    try:
        return float(text)
    except ValueError:
        return text


def _label(text: str) -> str:
    value = _value(text)
    return f"{value:.3g}" if isinstance(value, float) else text
