"""The Joule thermal model (`sma_beam_model.joule`) fitted to a recording: each wire heated by
max(s_i u, 0)^2 / R_i through the rectifier, eq. 4's heat balance, a sensor reading the hotter.

- Resistance, per wire: P = u^2 / R_i by linear least squares of the measured power (U I) on the
  samples where the held voltage is on that wire's side by more than `MIN_HEATING_V`.
- Heat capacity and cooling: output error on the temperature the sensor reads, the ambient plus
  the hotter wire's rise, each wire simulated exactly under the held voltage (ZOH: the heating is
  constant over a sample) at the recorded rate. Two structures:
  `shared`, both wires alike: the hotter of two responses of one model is linear in its inverse
  heat capacity (positive), in the start temperature and in the ambient, so only the cooling is
  searched (variable projection, as `structured`);
  `per_wire`, each wire its own heat capacity and cooling, searched from the shared fit.
  The Bayesian information criterion on the fit blocks decides: a per-wire model must explain
  what the shared one cannot by more than its three more parameters' worth. A wire the sensor
  reads (the hotter) on fewer than `MIN_HOTTER_SHARE` of the samples cannot be told apart: then
  only the shared structure is fitted, and the report says why.

The model written is eq. 5's parameters (R = 2 / b, m_w c_p, h_c A_c), which `thermal.kind:
joule` reads; the Joule model in the MPC has both wires alike, so the file holds the shared fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import lfilter

from ..errors import DataError
from ..joule import WIRE_NAMES, WIRE_SIGNS
from ..statespace import Matrix
from .recording import POWER, TEMPERATURE, Recording
from .separable import fit_linear, fit_separable
from .structured import Estimate, ModelFit, thermal_structure
from .validation import FitGrid, Mask

MIN_HEATING_V = 0.5  # samples above this on a wire's side weigh in its resistance
COOLING_SCAN_PER_S = np.logspace(-4, 1, 26)  # time constants 0.1 s to 10^4 s, for the start
MIN_HOTTER_SHARE = 0.1  # of the samples, for a wire's own parameters to be fitted


@dataclass(frozen=True)
class JouleFit:
    """The shared fit (in eq. 5's structure, as `thermal.kind: joule` reads it), the per-wire one's
    parameters, and which structure the data decide."""

    shared: ModelFit
    per_wire: dict[str, Estimate]  # each wire's resistance, and its heat capacity and cooling where fitted
    hotter_share: dict[str, float]  # of the samples, how often each wire is the hotter (the one read)
    structure: str  # "shared" or "per_wire": what the data decide
    bic: dict[str, float]  # per structure fitted


def fit_joule(recording: Recording, grid: FitGrid) -> JouleFit:
    resistances = _resistances(recording)
    heating = _heating_w(recording.voltage_v, np.array([r.value for r in resistances.values()]))
    temperature = grid.resample(recording.temperature_c)
    rows = ~grid.resampled_validation
    shared = _shared(grid, heating, temperature, rows, recording.sample_time_s)
    count = int(rows.sum())
    bic = {"shared": _bic(shared.residual, count, 4)}
    per_wire: dict[str, Estimate] = {}
    if min(shared.hotter_share.values()) >= MIN_HOTTER_SHARE:
        per_wire, per_wire_residual = _per_wire(grid, heating, temperature, rows, recording.sample_time_s, shared)
        bic["per_wire"] = _bic(per_wire_residual, count, 7)
    values = [r.value for r in resistances.values()]
    resistance = sum(values) / len(values)
    resistance_error = math.hypot(*[r.standard_error for r in resistances.values()]) / len(values)
    parameters = {**shared.parameters,
                  "power_rate_per_volt": Estimate(2 / resistance, 2 * resistance_error / resistance**2, "W/(V s)"),
                  "resistance": Estimate(resistance, resistance_error, "ohm")}
    p = shared.parameters
    model = thermal_structure(p["inverse_heat_capacity"].value, p["cooling_rate"].value, 2 / resistance)
    power = grid.resample(recording.power_w)
    modelled_power = grid.resample(_power_reading_w(recording.voltage_v, resistances))
    fit = ModelFit(model, parameters, np.vstack([power, temperature]), np.vstack([modelled_power, shared.simulated]))
    return JouleFit(fit, {**{f"resistance_{name}": r for name, r in resistances.items()}, **per_wire},
                    shared.hotter_share, "per_wire" if bic.get("per_wire", math.inf) < bic["shared"] else "shared",
                    bic)


def _heating_w(voltage_v: Matrix, resistances_ohm: Matrix) -> Matrix:
    """Each wire's heating held over each sample: shape (2, N)."""
    halves = np.maximum(np.multiply.outer(WIRE_SIGNS, voltage_v), 0.0)
    result: Matrix = halves * halves / resistances_ohm[:, None]
    return result


def _power_reading_w(voltage_v: Matrix, resistances: dict[str, Estimate]) -> Matrix:
    """The power sensor's reading under the model: sample k reads the voltage held up to it."""
    held = np.concatenate([[0.0], voltage_v[:-1]])
    reading: Matrix = _heating_w(held, np.array([r.value for r in resistances.values()])).sum(axis=0)
    return reading


def _resistances(recording: Recording) -> dict[str, Estimate]:
    held, power = recording.voltage_v[:-1], recording.power_w[1:]  # power k+1 reads the voltage held over k
    estimates = {}
    for sign, name in zip(WIRE_SIGNS, WIRE_NAMES, strict=True):
        side = sign * held > MIN_HEATING_V
        if side.sum() < 10:
            raise DataError(POWER, f"too few samples heat the {name} wire (voltage beyond {MIN_HEATING_V:g} V on "
                            "its side) to find its resistance")
        square = held[side] ** 2
        conductance = float(square @ power[side] / (square @ square))
        if not conductance > 0:
            raise DataError(POWER, f"does not rise with the voltage squared on the {name} wire: no resistance")
        residual = power[side] - conductance * square
        error = math.sqrt(residual @ residual / max(side.sum() - 1, 1) / (square @ square))
        estimates[name] = Estimate(1 / conductance, error / conductance**2, "ohm")
    return estimates


def _rises(cooling_per_s: float, ts: float, heating: Matrix) -> tuple[Matrix, Matrix]:
    """Each wire's rise per unit inverse heat capacity from rest (2, N), and the free decay (N,)."""
    decay = math.exp(-cooling_per_s * ts)
    # K per (W / heat capacity) held over a sample; ts itself where the cooling is too slow to show
    gain = -math.expm1(-cooling_per_s * ts) / cooling_per_s if cooling_per_s * ts > 1e-12 else ts
    forced = lfilter([0.0, gain], [1.0, -decay], heating, axis=1)
    return forced, decay ** np.arange(heating.shape[1], dtype=float)


@dataclass(frozen=True)
class _SharedFit:
    parameters: dict[str, Estimate]
    start_k: float  # both wires' rise above the ambient at the first sample
    hotter_share: dict[str, float]  # of the samples, how often each wire is the hotter
    simulated: Matrix  # the sensor's temperature on the fit grid
    residual: Matrix  # on the fit blocks


def _shared(grid: FitGrid, heating: Matrix, temperature: Matrix, rows: Mask, ts: float) -> _SharedFit:
    def regressors(theta: Matrix) -> Matrix:
        forced, free = _rises(float(theta[0]), ts, heating)
        return grid.resample(np.column_stack([forced.max(axis=0), free, np.ones(free.size)]))

    def cost(cooling: float) -> float:
        residual = fit_linear(regressors(np.array([cooling])), temperature, rows).residual
        return float(residual @ residual)

    start = min(COOLING_SCAN_PER_S, key=cost)
    solution = fit_separable(regressors, temperature, rows, np.array([start]))
    cooling = float(solution.nonlinear[0])
    inverse_capacity, start_k, ambient = solution.linear
    if not inverse_capacity > 0:
        raise DataError(TEMPERATURE, "does not rise with the Joule heating u^2/R: no Joule thermal model")
    if not COOLING_SCAN_PER_S[0] <= cooling <= COOLING_SCAN_PER_S[-1]:
        raise DataError(TEMPERATURE, f"follows the Joule heating with no time constant from "
                        f"{1 / COOLING_SCAN_PER_S[-1]:g} to {1 / COOLING_SCAN_PER_S[0]:g} s: no Joule thermal model")
    errors = np.sqrt(np.diag(solution.covariance))
    capacity = 1 / inverse_capacity
    parameters = {
        "inverse_heat_capacity": Estimate(inverse_capacity, errors[1], "K/J"),
        "heat_capacity": Estimate(capacity, errors[1] * capacity**2, "J/K"),
        "cooling_rate": Estimate(cooling, errors[0], "1/s"),
        "time_constant": Estimate(1 / cooling, errors[0] / cooling**2, "s"),
        "ambient_temperature": Estimate(ambient, errors[3], "degC"),
    }
    forced, _ = _rises(cooling, ts, heating)
    hotter = forced[0] >= forced[1]
    share = {WIRE_NAMES[0]: float(hotter.mean()), WIRE_NAMES[1]: float(1.0 - hotter.mean())}
    return _SharedFit(parameters, float(start_k), share, regressors(solution.nonlinear) @ solution.linear,
                      solution.residual)


def _per_wire(grid: FitGrid, heating: Matrix, temperature: Matrix, rows: Mask, ts: float,
              shared: _SharedFit) -> tuple[dict[str, Estimate], Matrix]:
    """Each wire its own inverse heat capacity and cooling; start temperature and ambient shared."""
    p = shared.parameters

    def sensor(x: Matrix) -> Matrix:
        rises = []
        for wire in range(2):
            forced, free = _rises(math.exp(x[2 * wire]), ts, heating[wire:wire + 1])
            rises.append(math.exp(x[2 * wire + 1]) * forced[0] + x[4] * free)
        return grid.resample(np.maximum(*rises) + x[5])  # resampled as measured, edges too

    x0 = np.array([math.log(p["cooling_rate"].value), math.log(p["inverse_heat_capacity"].value)] * 2
                  + [shared.start_k, p["ambient_temperature"].value])
    # Bounded to the scan's time constants and to heat capacities within 1000 times the shared
    # one: where the data hardly tell the wires apart, an unbounded search can wander off to none.
    spread = math.log(1e3)
    low = np.array([math.log(COOLING_SCAN_PER_S[0]), x0[1] - spread] * 2 + [-np.inf, -np.inf])
    high = np.array([math.log(COOLING_SCAN_PER_S[-1]), x0[1] + spread] * 2 + [np.inf, np.inf])
    def misfit(x: Matrix) -> Matrix:
        return (sensor(x) - temperature)[rows]

    solution = least_squares(misfit, x0, bounds=(low, high), x_scale="jac")
    residual: Matrix = solution.fun
    jacobian = np.asarray(solution.jac)
    variance = residual @ residual / max(residual.size - x0.size, 1)
    errors = np.sqrt(np.diag(variance * np.linalg.pinv(jacobian.T @ jacobian)))
    estimates = {}
    for wire, name in enumerate(WIRE_NAMES):
        cooling, inverse_capacity = math.exp(solution.x[2 * wire]), math.exp(solution.x[2 * wire + 1])
        # Searched on the logarithm: the standard errors are relative.
        estimates[f"cooling_rate_{name}"] = Estimate(cooling, cooling * errors[2 * wire], "1/s")
        estimates[f"heat_capacity_{name}"] = Estimate(1 / inverse_capacity, errors[2 * wire + 1] / inverse_capacity,
                                                      "J/K")
    return estimates, residual


def _bic(residual: Matrix, count: int, parameters: int) -> float:
    return float(count * math.log(residual @ residual / count) + parameters * math.log(count))
