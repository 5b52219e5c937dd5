"""A recorded open-loop run as identification reads it: the four signals on one uniform grid.

The grid starts at the first stamp all signals share and steps by the recorded period (the median
spacing of the deflection stamps). A few missing or non-finite samples in a row are interpolated;
a longer run of them, a saturated sensor, a record too short or an input that never varies is a
`DataError` naming the signal. Thermal-camera outliers (far from a running median) are replaced
by that median, as the paper removed them before fitting.

The voltage a sample carries is the one the amplifier held up to that sample (`wire_power`'s
voltage is sampled with the sensors, before the next command), so the input held over
[t_k, t_k+1) is the voltage of sample k+1.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import median_filter

from ..errors import DataError
from ..excitation import open_loop_voltages
from ..model_file import BeamModels
from ..plant import make_plant
from ..scenario import Scenario
from ..statespace import Matrix

VOLTAGE = "wire_power.voltage"
DEFLECTION = "tip_deflection.deflection"
POWER = "wire_power.power"
TEMPERATURE = "wire_temperature.temperature"
SIGNALS = (VOLTAGE, DEFLECTION, POWER, TEMPERATURE)
SENSORS = (DEFLECTION, POWER, TEMPERATURE)

MIN_DURATION_S = 10.0  # shorter records cannot show the thermal time scale at all
MAX_REPAIRED_RUN = 5  # consecutive missing or non-finite samples that are interpolated
SATURATED_RUN = 20  # a sensor that sits at its extreme value this many samples in a row is saturated
OUTLIER_WINDOW = 51  # samples of the running median that thermal outliers are judged against
OUTLIER_MADS = 8.0  # a reading this many robust standard deviations from that median is an outlier
NS_PER_S = 1e9


@dataclass(frozen=True)
class Recording:
    """Input and outputs on a uniform grid: sample k of each output is at start_s + k * sample_time_s,
    and voltage_v[k] is held from that sample to the next."""

    sample_time_s: float
    start_s: float
    voltage_v: Matrix
    deflection_m: Matrix
    power_w: Matrix
    temperature_c: Matrix
    repaired: dict[str, int] = field(default_factory=dict)  # samples interpolated or replaced, per signal

    @property
    def samples(self) -> int:
        return int(self.voltage_v.size)

    @property
    def duration_s(self) -> float:
        return self.samples * self.sample_time_s

    @property
    def times_s(self) -> Matrix:
        """Time of each sample from the start of the record."""
        return np.arange(self.samples, dtype=np.float64) * self.sample_time_s


def recording_from_signals(signals: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> Recording:
    """The Recording of `signals` (name -> (stamps [ns], values)), checked; names are those of SIGNALS."""
    for name in SIGNALS:
        if name not in signals or len(signals[name][0]) == 0:
            raise DataError(name, "missing: identification needs the deflection, voltage, power and temperature")
    period_ns = _period_ns(signals[DEFLECTION][0])
    start_ns = max(int(signals[name][0][0]) for name in SIGNALS)
    end_ns = min(int(signals[name][0][-1]) for name in SIGNALS)
    count = (end_ns - start_ns) // period_ns + 1
    if count * period_ns / NS_PER_S < MIN_DURATION_S:
        raise DataError("recording", f"too short: {count * period_ns / NS_PER_S:.2f} s of samples common to "
                        f"all signals; identification needs at least {MIN_DURATION_S:g} s")
    repaired: dict[str, int] = {}
    grid = {name: _on_grid(name, *signals[name], start_ns, period_ns, count, repaired) for name in SIGNALS}
    for name in SENSORS:
        _check_not_saturated(name, grid[name], period_ns / NS_PER_S)
    if not np.std(grid[VOLTAGE]) > 1e-6:
        raise DataError(VOLTAGE, "does not vary: the input must excite the beam (record a chirp)")
    temperature, outliers = _without_outliers(grid[TEMPERATURE])
    repaired[TEMPERATURE] = repaired.get(TEMPERATURE, 0) + outliers
    return Recording(period_ns / NS_PER_S, start_ns / NS_PER_S, grid[VOLTAGE][1:], grid[DEFLECTION][:-1],
                     grid[POWER][:-1], temperature[:-1], {k: v for k, v in repaired.items() if v})


def _period_ns(stamps: np.ndarray) -> int:
    steps = np.diff(stamps.astype(np.int64))
    steps = steps[steps > 0]
    if steps.size == 0:
        raise DataError(DEFLECTION, "has no two samples at different times")
    return int(np.median(steps))


def _on_grid(name: str, stamps: np.ndarray, values: np.ndarray, start_ns: int, period_ns: int, count: int,
             repaired: dict[str, int]) -> Matrix:
    """Values at the grid's samples; gaps and non-finite values of at most MAX_REPAIRED_RUN samples
    interpolated."""
    offsets = stamps.astype(np.int64) - start_ns
    index = np.rint(offsets / period_ns).astype(np.int64)
    on_grid = (index >= 0) & (index < count) & (np.abs(offsets - index * period_ns) < period_ns // 4)
    column: Matrix = np.full(count, np.nan)
    column[index[on_grid]] = np.asarray(values, dtype=float)[on_grid]
    bad = ~np.isfinite(column)
    if not bad.any():
        return column
    starts, lengths = _runs(bad)
    longest = int(np.argmax(lengths))
    if lengths[longest] > MAX_REPAIRED_RUN:
        raise DataError(name, f"{lengths[longest]} samples in a row missing or not finite from "
                        f"t = {starts[longest] * period_ns / NS_PER_S:.3f} s "
                        f"(at most {MAX_REPAIRED_RUN} are interpolated)")
    good = np.flatnonzero(~bad)
    column[bad] = np.interp(np.flatnonzero(bad), good, column[good])
    repaired[name] = int(bad.sum())
    return column


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start index and length of each run of True in `mask`."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return starts, ends - starts


def _check_not_saturated(name: str, values: Matrix, sample_time_s: float) -> None:
    for extreme in (values.max(), values.min()):
        starts, lengths = _runs(values == extreme)
        if lengths.max() >= SATURATED_RUN:
            where = starts[int(np.argmax(lengths))] * sample_time_s
            raise DataError(name, f"saturated: stays at {extreme:g} for {lengths.max()} samples from "
                            f"t = {where:.3f} s")


def _without_outliers(values: Matrix) -> tuple[Matrix, int]:
    """`values` with readings far from their running median replaced by it, and how many were."""
    median = median_filter(values, size=OUTLIER_WINDOW, mode="nearest")
    deviation = values - median
    spread = 1.4826 * np.median(np.abs(deviation))  # robust standard deviation
    if spread == 0:  # a noiseless reading has no outliers to tell apart
        return values, 0
    outliers = np.abs(deviation) > OUTLIER_MADS * spread
    return np.where(outliers, median, values), int(outliers.sum())


def simulated_signals(scenario: Scenario, models: BeamModels,
                      voltage_v: Callable[[float], float] | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The signals an open-loop run of the scenario's plant records (no graph): the chirp of an
    identification scenario, or `voltage_v(t)`; each sample carries the voltage held up to it."""
    if voltage_v is None:
        if scenario.chirp is None:
            raise DataError("scenario", "has no chirp: give the voltage to apply")
        voltages = open_loop_voltages(scenario, models)
    else:
        voltages = np.array([voltage_v(k * scenario.sample_time_s) for k in range(scenario.ticks)])
    plant = make_plant(scenario, models)
    rows = []
    for held in voltages:
        out = plant.measure()
        rows.append((out.voltage_v, out.deflection_m, out.power_w, out.temperature_c))
        plant.advance(float(held), scenario.sample_time_s)
    stamps = np.rint(np.arange(scenario.ticks) * scenario.sample_time_s * NS_PER_S).astype(np.int64)
    return {name: (stamps, column) for name, column in zip(SIGNALS, np.array(rows).T, strict=True)}
