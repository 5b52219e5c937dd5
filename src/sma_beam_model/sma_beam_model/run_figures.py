"""Figures of merit of a run, as the report and the benchmarks give them: the settling time, the
integral of the absolute deflection and the integral of the excess over a limit."""

from __future__ import annotations

import numpy as np

from .statespace import Matrix

SETTLING_FRACTION = 0.05  # of the initial deflection: the band a settled beam stays in


def settling_time_5pct_s(time_s: Matrix, deflection_m: Matrix) -> float:
    """Last time |y| exceeds 5 % of its initial value (0 if it never does)."""
    over = np.nonzero(np.abs(deflection_m) > SETTLING_FRACTION * abs(deflection_m[0]))[0]
    return float(time_s[over[-1]]) if over.size else 0.0


def iae(deflection_m: Matrix, sample_time_s: float) -> float:
    """Integral of the absolute deflection, sum |y| Ts [m s]."""
    return float(np.sum(np.abs(deflection_m)) * sample_time_s)


def excess_integral(values: Matrix, limit: float | None, upper: bool, sample_time_s: float) -> float:
    """Integral of the excess over a limit [unit s]; 0 without a limit."""
    if limit is None:
        return 0.0
    excess = values - limit if upper else limit - values
    return float(np.sum(np.clip(excess, 0.0, None)) * sample_time_s)
