"""Online thermal adaptation (the Joule model): each wire's heating and cooling and the ambient,
estimated from the voltage applied and the hotter wire's temperature, and the temperature limits
tightened by what is still uncertain.

An extended Kalman filter on x = [T+, T-, h+, h-, c+, c-, d]: both wires' temperatures above the
model's ambient, each wire's heating per watt (resistance and heat capacity) and cooling rate as
factors of the model's, and the true ambient's offset d from the model's. A wire steps as

    T(k+1) = d + exp(-c k Ts) (T(k) - d) + h g P(k),      P = max(s u, 0)^2 / R (the model's R),

k the model's cooling rate and g its heating per watt held over a step. The parameters walk at
random (slowly: wires age, the air moves) and are kept in physical ranges; a step's heating has
a little uncertainty beyond them (`unmodelled_heating`). The reading of the hotter wire updates
the belief as in `WireTemperatureEstimator`, the parameters through their correlation with the
wire read, and only when it is clear which wire that was.

Over the MPC's horizon (0.1 s against a 34 s time constant) what matters is each wire's heating,
which every heated step shows; cooling and ambient are nearly one direction at a held
temperature (the heat lost, c (T - d)), learned together and slowly.

What the MPC gets (`belief`): the estimates, the heating factors at `confidence` standard
deviations either way (the upper limit is kept for the wire heating most, the lower for the one
heating least) and a margin of as many standard deviations of each wire's free response at the
horizon's end. So while a parameter is uncertain the limits are tighter than the model's, never
looser than the estimate's confidence allows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sma_beam_model.joule import JouleWires, WireBelief
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.statespace import Matrix

from .estimator import read_hotter_wire

TEMPERATURES, HEATING, COOLING, AMBIENT = slice(0, 2), slice(2, 4), slice(4, 6), 6
# Physical ranges of the parameters: a wire's resistance and heat capacity within a factor of two
# of the model's, its cooling within a factor of three (still air to a draught), the ambient 15 K.
HEATING_RANGE = (0.5, 2.0)
COOLING_RANGE = (1.0 / 3.0, 3.0)
AMBIENT_RANGE_K = (-15.0, 15.0)
# A reading whose less likely wire has at least this weight is not clear enough to learn from.
ASSOCIATION_DOUBT = 0.02
# A reading this many standard deviations from both wires' beliefs is a jump (a sensor swapped, a
# wire touched, a restart) that no parameter explains: the temperatures start again from it.
JUMP_SIGMAS = 6.0


@dataclass(frozen=True)
class AdaptationSettings:
    """Online adaptation of the Joule model (thermal.kind joule; the paper's eq. 5 has none)."""

    thermal_adaptation: bool = setting(True, "Joule model: estimate each wire's heating and cooling and the "
                                       "ambient online, and tighten the temperature limits while uncertain")
    adaptation_confidence: float = setting(2.0, "Adaptation: the limits hold for the parameters this many "
                                           "standard deviations either way", unit="std", low=0.0, high=10.0)
    heating_factor_std: float = setting(0.3, "Adaptation: a wire's heating per watt (its resistance and heat "
                                        "capacity) is known at the start to this fraction of the model's",
                                        low=1e-6, high=1.0)
    cooling_factor_std: float = setting(0.3, "Adaptation: a wire's cooling is known at the start to this "
                                        "fraction of the model's", low=1e-6, high=1.0)
    ambient_offset_std_k: float = setting(3.0, "Adaptation: the ambient is known at the start to this",
                                          unit="K", low=1e-6, high=30.0)
    unmodelled_heating: float = setting(0.1, "Adaptation: a step's heating is known to this fraction beyond "
                                        "what the factors explain, standard deviation (keeps an unread wire's "
                                        "belief honest)", low=0.0, high=1.0)
    parameter_drift: float = setting(0.002, "Adaptation: the heating and cooling factors drift by this per "
                                     "square root of a second (and the ambient by as many K)", unit="1/sqrt(s)",
                                     low=0.0, high=1.0)

    def __post_init__(self) -> None:
        check_ranges(self)


class AdaptationEstimate(NamedTuple):
    """The adaptation's estimates of one tick, [positive, negative] wire, as `mpc_diagnostics` has them."""

    heating: Matrix  # each wire's heating per watt, as a factor of the model's
    heating_std: Matrix
    cooling: Matrix  # each wire's cooling rate, as a factor of the model's
    cooling_std: Matrix
    ambient_offset_k: float  # the true ambient less the model's
    ambient_offset_std_k: float
    margin_k: Matrix  # how far inside the band each wire's limits are held for the free response's uncertainty

    def predicting(self, wires: JouleWires) -> WireBelief:
        """The wires as these estimates have them, for predicting (no margins)."""
        decay = np.exp(-wires.cooling_per_s * wires.step_s * self.cooling)
        return WireBelief(self.heating, self.heating, self.heating, decay, self.ambient_offset_k, np.zeros(2))


class AdaptiveWireEstimator:
    """The extended Kalman filter of the module docstring; `state` is both wires' temperatures above
    the model's ambient (what the QP's rows take), `belief` what the limits make of the rest."""

    def __init__(self, wires: JouleWires, settings: AdaptationSettings, temperature_noise_c: float,
                 temperature_process_noise_k: float) -> None:
        self._wires = wires
        self._settings = settings
        self._sensor_variance = temperature_noise_c**2
        self._cooling_step = wires.cooling_per_s * wires.step_s  # the model's -ln(decay)
        drift = settings.parameter_drift**2 * wires.step_s
        self._process = np.diag([temperature_process_noise_k**2] * 2 + [drift] * 5)
        self._prior_variance = np.array([self._sensor_variance] * 2 + [settings.heating_factor_std**2] * 2
                                        + [settings.cooling_factor_std**2] * 2 + [settings.ambient_offset_std_k**2])
        self._low = np.array([-np.inf, -np.inf, *[HEATING_RANGE[0]] * 2, *[COOLING_RANGE[0]] * 2, AMBIENT_RANGE_K[0]])
        self._high = np.array([np.inf, np.inf, *[HEATING_RANGE[1]] * 2, *[COOLING_RANGE[1]] * 2, AMBIENT_RANGE_K[1]])
        self._jacobian = np.eye(7)
        self.mean: Matrix | None = None
        self.covariance: Matrix | None = None
        self._learned: tuple[Matrix, Matrix] | None = None  # the parameters' belief while the temperatures are unknown

    @property
    def state(self) -> Matrix | None:
        """Both wires' temperatures above the model's ambient; None before the first reading."""
        return None if self.mean is None else self.mean[TEMPERATURES]

    @state.setter
    def state(self, temperatures_k: Matrix | None) -> None:
        """None forgets the temperatures (stale data, a failure) but keeps what was learned of the
        wires, for the next reading to start from; an array starts from those temperatures."""
        if self.mean is not None and self.covariance is not None:
            self._learned = self.mean[2:].copy(), self.covariance[2:, 2:].copy()
        self.mean = self.covariance = None
        if temperatures_k is not None:
            self._start(np.asarray(temperatures_k, dtype=float))

    def forget(self) -> None:
        """Forget everything, the wires' parameters too (back to the model's)."""
        self.mean = self.covariance = self._learned = None

    def _start(self, temperatures_k: Matrix) -> None:
        self.covariance = np.diag(self._prior_variance)
        if self._learned is None:
            self.mean = np.concatenate([temperatures_k, np.ones(4), [0.0]])
        else:
            self.mean = np.concatenate([temperatures_k, self._learned[0]])
            self.covariance[2:, 2:] = self._learned[1]

    def update(self, applied_voltage: float, _power_w: float | None,
               temperature_above_ambient_k: float | None) -> Matrix | None:
        """The temperatures now; None until the temperature has been measured once."""
        if self.mean is None or self.covariance is None:
            if temperature_above_ambient_k is None:
                return None
            self._start(np.full(2, temperature_above_ambient_k))
            return self.state
        x, wires = self.mean, self._wires
        heating_k = wires.gain * wires.heating_w(applied_voltage)  # the model's, per wire
        decay = np.exp(-self._cooling_step * x[COOLING])
        above_ambient = x[TEMPERATURES] - x[AMBIENT]
        jacobian = self._jacobian
        for wire in (0, 1):
            jacobian[wire, wire] = decay[wire]
            jacobian[wire, 2 + wire] = heating_k[wire]
            jacobian[wire, 4 + wire] = -self._cooling_step * decay[wire] * above_ambient[wire]
            jacobian[wire, AMBIENT] = 1.0 - decay[wire]
        x = x.copy()
        x[TEMPERATURES] = x[AMBIENT] + decay * above_ambient + x[HEATING] * heating_k
        covariance = jacobian @ self.covariance @ jacobian.T + self._process
        unmodelled = self._settings.unmodelled_heating * heating_k
        covariance[0, 0] += unmodelled[0] ** 2
        covariance[1, 1] += unmodelled[1] ** 2
        self.mean, self.covariance = x, covariance
        if temperature_above_ambient_k is not None:
            if self._jumped(temperature_above_ambient_k):
                self.state = np.full(2, temperature_above_ambient_k)
                return self.state
            x, covariance = self._read_hotter(x, covariance, temperature_above_ambient_k)
        self.mean, self.covariance = np.clip(x, self._low, self._high), covariance
        return self.state

    def _jumped(self, reading_k: float) -> bool:
        assert self.mean is not None and self.covariance is not None
        spread = np.sqrt(np.diag(self.covariance)[TEMPERATURES] + self._sensor_variance)
        return bool(np.min(np.abs(reading_k - self.mean[TEMPERATURES]) / spread) > JUMP_SIGMAS)

    def _read_hotter(self, x: Matrix, covariance: Matrix, reading_k: float) -> tuple[Matrix, Matrix]:
        """The belief after a reading of the hotter wire. Where it is not clear which wire was read
        (wires within the noise of each other) the parameters learn nothing from it: a reading
        given to the wrong wire would teach them that an idle wire heats, and the error would grow.
        The temperatures are then updated alone, their correlation with the parameters dropped."""
        updated, spread, doubt = read_hotter_wire(x, covariance, reading_k, self._sensor_variance)
        if doubt <= ASSOCIATION_DOUBT:
            return updated, spread
        temperatures, temperature_spread, _ = read_hotter_wire(x[TEMPERATURES], covariance[TEMPERATURES, TEMPERATURES],
                                                               reading_k, self._sensor_variance)
        x, covariance = x.copy(), covariance.copy()
        x[TEMPERATURES] = temperatures
        covariance[TEMPERATURES, :] = covariance[:, TEMPERATURES] = 0.0
        covariance[TEMPERATURES, TEMPERATURES] = temperature_spread
        return x, covariance

    def belief(self, horizon: int) -> WireBelief:
        """What the limits make of the estimate now (the module docstring)."""
        assert self.mean is not None and self.covariance is not None
        x, p = self.mean, self.covariance
        k = self._settings.adaptation_confidence
        heating = x[HEATING]
        heating_std = np.sqrt(np.diag(p)[HEATING])
        decay = np.exp(-self._cooling_step * x[COOLING])
        # Each wire's free response at the horizon's end, d + D^n (T - d), and its sensitivities.
        carried = decay**horizon
        margins = np.empty(2)
        for wire in (0, 1):
            entries = [wire, 4 + wire, AMBIENT]
            sensitivity = np.array([carried[wire],
                                    -self._cooling_step * horizon * carried[wire] * (x[wire] - x[AMBIENT]),
                                    1.0 - carried[wire]])
            margins[wire] = k * math.sqrt(max(sensitivity @ p[np.ix_(entries, entries)] @ sensitivity, 0.0))
        return WireBelief(heating, np.minimum(heating + k * heating_std, HEATING_RANGE[1]),
                          np.maximum(heating - k * heating_std, HEATING_RANGE[0]), decay, float(x[AMBIENT]), margins)

    def estimate(self, belief: WireBelief) -> AdaptationEstimate:
        """The estimates now with their standard deviations, and the margins of `belief`."""
        assert self.mean is not None and self.covariance is not None
        x, std = self.mean, np.sqrt(np.maximum(np.diag(self.covariance), 0.0))
        return AdaptationEstimate(x[HEATING].copy(), std[HEATING], x[COOLING].copy(), std[COOLING],
                                  float(x[AMBIENT]), float(std[AMBIENT]), belief.margin_k)
