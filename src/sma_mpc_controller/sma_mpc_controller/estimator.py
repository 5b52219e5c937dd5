"""State estimation: the deformation state from the deflection alone, the thermal state from P and T
(eq. 5) or both wires' temperatures from the hotter one (the Joule model).

Each `update` is one controller tick: a time update with the voltage applied over the last period,
then a measurement update if a new measurement arrived since the last tick. A late or missing
measurement thus leaves the model's prediction in its place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

from sma_beam_model.joule import JouleWires
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.statespace import Matrix, StateSpace
from sma_beam_model.thermal import POWER, TEMPERATURE
from sma_beam_model.typed_config import require


@dataclass(frozen=True)
class EstimatorSettings:
    """Noise levels of the Kalman filter (standard deviations)."""

    deflection_noise_m: float = setting(5e-6, "Kalman filter: deflection sensor noise, standard deviation",
                                        unit="m", low=1e-12, high=1.0)
    process_noise_m_s: float = setting(2e-4, "Kalman filter: tip velocity disturbance per period, standard "
                                       "deviation", unit="m/s", low=1e-12, high=100.0)

    def __post_init__(self) -> None:
        check_ranges(self)


class DeformationEstimator:
    """Steady-state Kalman filter on the discrete deformation model (deflection and velocity).

    Prediction and correction in one product: x(k|k) = (I - L C)(A x + B u) + L y, as
    [(I - L C) A, (I - L C) B, L] @ [x; u; y], so a tick costs one small matrix product. The
    products here and in the QP's update are `ndarray.dot`: the same BLAS call as `@`, without the
    ufunc machinery that costs `@` about 0.5 us on arrays this small.
    """

    def __init__(self, model: StateSpace, settings: EstimatorSettings) -> None:
        require(model.sample_time_s is not None, "deformation", "the estimator needs the discrete model")
        a, b, c = model.A, model.B, model.C
        ts = float(model.sample_time_s or 0.0)
        # Disturbance on the velocity, and a little on the deflection so W is positive definite.
        w = np.diag(np.array([(settings.process_noise_m_s * ts) ** 2, settings.process_noise_m_s**2]))
        v = np.array([[settings.deflection_noise_m**2]])
        prior = solve_discrete_are(a.T, c.T, w, v)
        self.gain = prior @ c.T @ np.linalg.inv(c @ prior @ c.T + v)
        correct = np.eye(2) - self.gain @ c
        self._filter = np.hstack([correct @ a, correct @ b, self.gain])
        self._predict = np.hstack([a, b, np.zeros((2, 1))])
        self._inputs = np.zeros(4)
        self.state: Matrix | None = None

    def update(self, applied_voltage: float, deflection_m: float | None) -> Matrix | None:
        """x(k|k) after applying `applied_voltage` over the last period and seeing `deflection_m` (or None)."""
        if self.state is None:
            if deflection_m is None:
                return None
            self.state = np.array([deflection_m, 0.0])
            return self.state
        inputs = self._inputs
        inputs[0:2] = self.state
        inputs[2] = applied_voltage
        if deflection_m is None:
            self.state = self._predict.dot(inputs)
        else:
            inputs[3] = deflection_m
            self.state = self._filter.dot(inputs)
        return self.state


class ThermalEstimator:
    """Thermal state [P, T above ambient]: measured where measured, else predicted by the model."""

    def __init__(self, model: StateSpace) -> None:
        self._predict = np.hstack([model.A, model.B])
        self._inputs = np.zeros(3)
        self.state: Matrix | None = None

    def update(self, applied_voltage: float, power_w: float | None,
               temperature_above_ambient_k: float | None) -> Matrix | None:
        """The state now; None until both quantities have been measured once."""
        if self.state is None:
            if power_w is None or temperature_above_ambient_k is None:
                return None
            self.state = np.array([power_w, temperature_above_ambient_k])
            return self.state
        if power_w is not None and temperature_above_ambient_k is not None:
            self.state = np.array([power_w, temperature_above_ambient_k])  # no prediction to keep
            return self.state
        self._inputs[0:2] = self.state
        self._inputs[2] = applied_voltage
        self.state = self._predict.dot(self._inputs)
        if power_w is not None:
            self.state[POWER] = power_w
        if temperature_above_ambient_k is not None:
            self.state[TEMPERATURE] = temperature_above_ambient_k
        return self.state


# How far a reading moves the wires' estimate towards it. Taken whole (1.0), the sensor's noise
# goes to whichever wire is predicted hotter and the two estimates drift apart, and a wire rises
# further over its limit (docs/performance.md, "The controller").
WIRE_READING_GAIN = 0.3


class WireTemperatureEstimator:
    """Both wires' temperatures above ambient [positive wire, negative wire] on the Joule model.

    The model predicts both from the voltage applied; the sensor reads the hotter wire only, so a
    reading pulls the estimate towards the nearest state whose hotter wire reads it. The colder
    wire is thus mostly the model's prediction.
    """

    def __init__(self, wires: JouleWires, gain: float = WIRE_READING_GAIN) -> None:
        self._wires = wires
        self._gain = gain
        self.state: Matrix | None = None

    def update(self, applied_voltage: float, _power_w: float | None,
               temperature_above_ambient_k: float | None) -> Matrix | None:
        """The state now; None until the temperature has been measured once (the power is u^2/R,
        known from the voltage, and not needed)."""
        if self.state is None:
            if temperature_above_ambient_k is None:
                return None
            self.state = np.full(2, temperature_above_ambient_k)
            return self.state
        self.state = self._wires.step(self.state, applied_voltage)
        if temperature_above_ambient_k is not None:
            # Towards the nearest state whose hotter wire reads the measurement: raise the hotter
            # wire, or lower every wire above it.
            hotter = int(np.argmax(self.state))
            target = self.state.copy()
            target[hotter] = temperature_above_ambient_k
            target[1 - hotter] = min(target[1 - hotter], temperature_above_ambient_k)
            self.state += self._gain * (target - self.state)
        return self.state
