"""State estimation: the deformation state from the deflection alone, the thermal state from P and T
(eq. 5) or both wires' temperatures from the hotter one (the Joule model), each by a Kalman filter
on its model, so that sensor noise is averaged out rather than passed to the QP's limits.

Each `update` is one controller tick: a time update with the voltage applied over the last period,
then a measurement update if a new measurement arrived since the last tick. A late or missing
measurement thus leaves the model's prediction in its place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import block_diag, solve_discrete_are
from scipy.special import log_ndtr

from sma_beam_model.joule import JouleWires
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.statespace import Matrix, StateSpace
from sma_beam_model.thermal import POWER, TEMPERATURE
from sma_beam_model.typed_config import require


@dataclass(frozen=True)
class EstimatorSettings:
    """Noise levels of the Kalman filters (standard deviations)."""

    deflection_noise_m: float = setting(5e-6, "Kalman filter: deflection sensor noise, standard deviation",
                                        unit="m", low=1e-12, high=1.0)
    process_noise_m_s: float = setting(2e-4, "Kalman filter: tip velocity disturbance per period, standard "
                                       "deviation", unit="m/s", low=1e-12, high=100.0)
    temperature_noise_c: float = setting(0.02, "Thermal filters: temperature sensor noise, standard deviation",
                                         unit="K", low=1e-9, high=100.0)
    power_noise_w: float = setting(0.002, "Thermal filter (eq. 5): power sensor noise, standard deviation",
                                   unit="W", low=1e-12, high=100.0)
    power_process_noise_w: float = setting(0.002, "Thermal filter (eq. 5): power disturbance per period, "
                                           "standard deviation", unit="W", low=1e-12, high=100.0)
    temperature_process_noise_k: float = setting(0.001, "Thermal filters: temperature disturbance per period, "
                                                 "standard deviation", unit="K", low=1e-12, high=100.0)
    heating_uncertainty: float = setting(0.4, "Joule filter without thermal adaptation: a wire's heating over a "
                                         "period is known to this fraction (its resistance, heat capacity), "
                                         "standard deviation", low=0.0, high=1.0)
    offset_process_noise_m: float = setting(5e-8, "Offset-free (controller.offset_free): the deflection offset's "
                                            "drift per period, standard deviation; larger learns an offset faster",
                                            unit="m", low=1e-15, high=1.0)

    def __post_init__(self) -> None:
        check_ranges(self)


class DeformationEstimator:
    """Steady-state Kalman filter on the discrete deformation model (deflection and velocity), with
    `offset_free` also a constant offset of the deflection reading: y = C x + d, d a slow random
    walk (`offset_process_noise_m`), so that a sensor offset or a constant force is estimated as
    d and not regulated with a DC voltage the wires pay for; the MPC damps x.

    Prediction and correction in one product: x(k|k) = (I - L C)(A x + B u) + L y, as
    [(I - L C) A, (I - L C) B, L] @ [x; u; y], so a tick costs one small matrix product. The
    products here and in the QP's update are `ndarray.dot`: the same BLAS call as `@`, without the
    ufunc machinery that costs `@` about 0.5 us on arrays this small.
    """

    def __init__(self, model: StateSpace, settings: EstimatorSettings, offset_free: bool = False) -> None:
        require(model.sample_time_s is not None, "deformation", "the estimator needs the discrete model")
        a, b, c = model.A, model.B, model.C
        ts = float(model.sample_time_s or 0.0)
        # Disturbance on the velocity, and a little on the deflection so W is positive definite.
        noise = [(settings.process_noise_m_s * ts) ** 2, settings.process_noise_m_s**2]
        if offset_free:  # the augmented model [x; d]: d constant but for its walk, read with x
            a, b, c = block_diag(a, np.eye(1)), np.vstack([b, np.zeros((1, 1))]), np.hstack([c, np.ones((1, 1))])
            noise.append(settings.offset_process_noise_m**2)
        self._n = n = a.shape[0]
        self.gain = steady_state_gain(a, c, np.diag(np.array(noise)), np.array([[settings.deflection_noise_m**2]]))
        correct = np.eye(n) - self.gain @ c
        self._filter = np.hstack([correct @ a, correct @ b, self.gain])
        self._predict = np.hstack([a, b, np.zeros((n, 1))])
        self._inputs = np.zeros(n + 2)
        self._estimate: Matrix | None = None  # [x; d] or x

    @property
    def state(self) -> Matrix | None:
        """The beam's state [m, m/s]; None before the first reading."""
        return None if self._estimate is None else self._estimate[:2]

    @state.setter
    def state(self, value: Matrix | None) -> None:
        """None forgets the estimate; a state starts from it, the offset from `offset_m`'s value."""
        if value is None:
            self._estimate = None
        else:
            offset = [self.offset_m] if self._n > 2 else []
            self._estimate = np.concatenate([np.asarray(value, dtype=float)[:2], offset])

    @property
    def offset_m(self) -> float:
        """The estimated offset of the deflection reading (0 without offset_free or an estimate)."""
        return float(self._estimate[2]) if self._estimate is not None and self._n > 2 else 0.0

    @offset_m.setter
    def offset_m(self, value: float) -> None:
        if self._estimate is not None and self._n > 2:
            self._estimate[2] = value

    def update(self, applied_voltage: float, deflection_m: float | None) -> Matrix | None:
        """x(k|k) after applying `applied_voltage` over the last period and seeing `deflection_m` (or None)."""
        if self._estimate is None:
            if deflection_m is None:
                return None
            # Offset-free, the first reading is all deflection: an offset shows as what does not vibrate.
            self._estimate = np.array([deflection_m, 0.0, 0.0][: self._n])
            return self.state
        inputs = self._inputs
        inputs[: self._n] = self._estimate
        inputs[self._n] = applied_voltage
        if deflection_m is None:
            self._estimate = self._predict.dot(inputs)
        else:
            inputs[self._n + 1] = deflection_m
            self._estimate = self._filter.dot(inputs)
        return self.state


def steady_state_gain(a: Matrix, c: Matrix, process: Matrix, sensor: Matrix) -> Matrix:
    """The Kalman gain of the filter's steady state: x(k|k) = x(k|k-1) + L (y - C x(k|k-1))."""
    prior = solve_discrete_are(a.T, c.T, process, sensor)
    gain: Matrix = prior @ c.T @ np.linalg.inv(c @ prior @ c.T + sensor)
    return gain


class ThermalEstimator:
    """Thermal state [P, T above ambient] of eq. 5 by a steady-state Kalman filter on P and T: the
    sensors' noise averaged out over the model's prediction, one gain for each set of readings
    a tick may bring (both, one, none: then the prediction alone)."""

    def __init__(self, model: StateSpace, settings: EstimatorSettings) -> None:
        self._a, self._b = model.A, model.B[:, 0]
        process = np.diag([settings.power_process_noise_w**2, settings.temperature_process_noise_k**2])
        noise = np.array([settings.power_noise_w, settings.temperature_noise_c]) ** 2

        def gain(rows: list[int]) -> Matrix:
            return steady_state_gain(self._a, np.eye(2)[rows], process, np.diag(noise[rows]))

        self._gain_both = gain([POWER, TEMPERATURE])
        self._gain_power = gain([POWER])[:, 0]
        self._gain_temperature = gain([TEMPERATURE])[:, 0]
        self.state: Matrix | None = None

    def update(self, applied_voltage: float, power_w: float | None,
               temperature_above_ambient_k: float | None) -> Matrix | None:
        """The state now; None until both quantities have been measured once."""
        if self.state is None:
            if power_w is None or temperature_above_ambient_k is None:
                return None
            self.state = np.array([power_w, temperature_above_ambient_k])
            return self.state
        predicted = self._a.dot(self.state) + self._b * applied_voltage
        if power_w is not None and temperature_above_ambient_k is not None:
            predicted += self._gain_both.dot(np.array([power_w, temperature_above_ambient_k]) - predicted)
        elif power_w is not None:
            predicted += self._gain_power * (power_w - predicted[POWER])
        elif temperature_above_ambient_k is not None:
            predicted += self._gain_temperature * (temperature_above_ambient_k - predicted[TEMPERATURE])
        self.state = predicted
        return self.state


class WireTemperatureEstimator:
    """Both wires' temperatures above ambient [positive wire, negative wire] on the Joule model, by
    a Kalman filter whose measurement is the hotter wire.

    Each wire's belief is a mean and a variance; the model's step adds to a wire's variance in
    proportion to the heat it was given (`heating_uncertainty`: its resistance and heat capacity
    are known only so well), so the wire being heated is the uncertain one and the idle wire is
    as certain as its cooling. A reading of the hotter wire is one of two hypotheses, "wire i is
    the one read", weighted by how likely each makes it (`read_hotter_wire`). So a reading
    updates the wire that the whole belief says is read, not the one whose mean is hotter by a
    hair: a certain wire whose mean the reading is far from is not the one read.
    """

    def __init__(self, wires: JouleWires, settings: EstimatorSettings) -> None:
        self._wires = wires
        self._sensor_variance = settings.temperature_noise_c**2
        self._process_variance = settings.temperature_process_noise_k**2
        self._heating_uncertainty = settings.heating_uncertainty
        self.state: Matrix | None = None
        self.covariance: Matrix | None = None

    def update(self, applied_voltage: float, _power_w: float | None,
               temperature_above_ambient_k: float | None) -> Matrix | None:
        """The state now; None until the temperature has been measured once (the power is u^2/R,
        known from the voltage, and not needed)."""
        if self.state is None:
            if temperature_above_ambient_k is None:
                return None
            self.state = np.full(2, temperature_above_ambient_k)
            self.covariance = self._sensor_variance * np.eye(2)
            return self.state
        if self.covariance is None:  # a state handed over without its belief
            self.covariance = self._sensor_variance * np.eye(2)
        wires = self._wires
        heating_k = wires.gain * wires.heating_w(applied_voltage)
        self.state = wires.decay * self.state + heating_k
        spread = self._heating_uncertainty * heating_k
        self.covariance = wires.decay**2 * self.covariance + np.diag(self._process_variance + spread * spread)
        if temperature_above_ambient_k is not None:
            self._read_hotter(temperature_above_ambient_k)
        return self.state

    def _read_hotter(self, reading_k: float) -> None:
        assert self.state is not None and self.covariance is not None
        self.state, self.covariance, _ = read_hotter_wire(self.state, self.covariance, reading_k,
                                                          self._sensor_variance)


def read_hotter_wire(mean: Matrix, covariance: Matrix, reading_k: float,
                     sensor_variance: float) -> tuple[Matrix, Matrix, float]:
    """The belief (mean, covariance) after a reading of the hotter wire; the wires' temperatures
    are its first two entries, any others (parameters) are updated through their correlation.

    Two hypotheses, "wire i is the one read": under each, wire i is updated by the reading and the
    other is held below it (its belief truncated there); each is weighted by how likely the belief
    makes the reading under it, and the two merged into one Gaussian (their moments). Also returns
    the weight of the less likely hypothesis: near 0 when the belief is sure which wire was read."""
    hypotheses = [_read_as(mean, covariance, wire, reading_k, sensor_variance) for wire in (0, 1)]
    log_weights = np.array([log_weight for log_weight, _, _ in hypotheses])
    weights = np.exp(log_weights - log_weights.max())
    weights /= weights.sum()
    merged = sum(w * m for w, (_, m, _) in zip(weights, hypotheses, strict=True))
    spread = sum(w * (c + np.outer(m - merged, m - merged)) for w, (_, m, c) in zip(weights, hypotheses, strict=True))
    return merged, spread, float(weights.min())


def _read_as(prior_mean: Matrix, prior: Matrix, wire: int, reading_k: float,
             sensor_variance: float) -> tuple[float, Matrix, Matrix]:
    """Hypothesis "`wire` is the one read": its log likelihood, and the belief under it."""
    other = 1 - wire
    innovation_variance = prior[wire, wire] + sensor_variance
    innovation = reading_k - prior_mean[wire]
    gain = prior[:, wire] / innovation_variance
    mean = prior_mean + gain * innovation
    covariance = prior - np.outer(gain, prior[wire])
    # The other wire is below the reading: its belief truncated there (its mean and variance), and
    # every entry correlated with it moved with it.
    variance = max(covariance[other, other], 1e-18)
    spread = math.sqrt(variance)
    below = (reading_k - mean[other]) / spread
    log_below = float(log_ndtr(below))
    ratio = math.exp(-0.5 * below * below - 0.5 * math.log(2 * math.pi) - log_below)  # phi / Phi
    shrink = max(1.0 - below * ratio - ratio * ratio, 0.0)
    regression = covariance[:, other] / variance
    mean -= regression * (spread * ratio)
    covariance -= np.outer(regression, covariance[other]) * (1.0 - shrink)
    log_likelihood = -0.5 * (innovation * innovation / innovation_variance + math.log(innovation_variance))
    return log_likelihood + log_below, mean, covariance
