"""Durations summarised as every benchmark and report here quotes them. No ROS here."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Median, 99th percentile and maximum, in microseconds; NaN when there is nothing to summarise."""

    median: float
    p99: float
    max: float

    @classmethod
    def of_seconds(cls, seconds: Sequence[float] | np.ndarray) -> Timing:
        us = np.asarray(seconds, dtype=float) * 1e6
        if us.size == 0:
            return cls(float("nan"), float("nan"), float("nan"))
        return cls(float(np.median(us)), float(np.percentile(us, 99)), float(us.max()))

    def as_dict(self) -> dict[str, float]:
        return asdict(self)
