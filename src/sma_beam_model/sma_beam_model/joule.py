"""Joule heating through the rectifier (Sect. 2), the thermal model the paper's conclusion asks for.

The positive half of u heats one wire, the negative half the other; each wire has eq. 4's heat
balance with its electrical power as input:

    P_i = max(s_i u, 0)^2 / R,   s = (+1, -1),    m_w c_p T_i' = P_i - h_c A_c T_i,

T_i above ambient. The parameters are eq. 5's (heat capacity, cooling and R = 2 / B[0], read off
the identified model), so only the input nonlinearity differs from the paper's linearisation.
Under a voltage held over a step the heating is constant, so the step is exact (ZOH):
T_i(k+1) = a T_i(k) + b P_i(k).

`JouleLimits` writes the MPC's limits on both wires' predicted temperatures as QP rows, each on
the safe side of P_i's convexity: chords over-estimate it (for the upper limit), tangents
under-estimate it (for the lower limit). A `WireBelief` says how the wires differ from the model
as the controller now believes (online adaptation): each wire's heating and cooling as factors of
the model's, the ambient's offset, and how far to tighten the limits for what is still uncertain.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .constraints import HARD_ROW, LinearConstraints, frozen_constraints
from .discretize import at_sample_time
from .statespace import Matrix, StateSpace
from .thermal import thermal_figures
from .typed_config import require

WIRE_SIGNS = np.array([1.0, -1.0])  # wire 0 is heated by u > 0, wire 1 by u < 0
WIRE_NAMES = ("positive", "negative")
CHORD_SEGMENTS = 8  # per wire's half of the voltage range: 1 V apart at 8 V
# The lower limit's tangents touch each wire's P at least this far on its side. Small, as a
# tangent at a point under-estimates the heat of every other voltage, the other wire's half too.
LOWER_TANGENT_FLOOR_V = 0.05


@dataclass(frozen=True)
class JouleWires:
    """Both wires' heat balance, discrete at `step_s`: T(k+1) = decay T(k) + gain P(k)."""

    resistance_ohm: float
    heat_capacity_j_k: float
    cooling_per_s: float  # h_c A_c / (m_w c_p)
    step_s: float
    decay: float
    gain: float  # K per W held over one step

    @classmethod
    def of(cls, resistance_ohm: float, heat_capacity_j_k: float, cooling_per_s: float, step_s: float) -> JouleWires:
        """Wires of these parameters, stepped exactly (scipy's ZOH) at `step_s`."""
        wire = StateSpace(np.array([[-cooling_per_s]]), np.array([[1.0 / heat_capacity_j_k]]), np.eye(1))
        discrete = at_sample_time(wire, step_s, "thermal")
        return cls(resistance_ohm, heat_capacity_j_k, cooling_per_s, step_s,
                   float(discrete.A[0, 0]), float(discrete.B[0, 0]))

    @classmethod
    def from_eq5(cls, thermal: StateSpace, step_s: float) -> JouleWires:
        """The wires of eq. 5's identified parameters."""
        figures = thermal_figures(thermal)
        return cls.of(figures.wire_resistance_ohm, figures.heat_capacity_j_k, 1.0 / figures.time_constant_s, step_s)

    def hot_side(self, margin: float) -> JouleWires:
        """These wires with resistance, heat capacity and cooling each `margin` lower: every one of
        the three makes a wire hotter for the same voltage, so these model it no cooler than it is
        while the true parameters are within `margin` of the model's."""
        keep = 1.0 - margin
        return JouleWires.of(self.resistance_ohm * keep, self.heat_capacity_j_k * keep, self.cooling_per_s * keep,
                             self.step_s)

    def heating_w(self, voltage_v: float | Matrix) -> Matrix:
        """Each wire's power under `voltage_v` (a scalar: shape (2,); a plan of n: shape (2, n))."""
        halves: Matrix = np.maximum(np.multiply.outer(WIRE_SIGNS, voltage_v), 0.0)
        return halves * halves / self.resistance_ohm

    def step(self, temperatures_k: Matrix, voltage_v: float, steps: int = 1) -> Matrix:
        """Both wires' temperatures above ambient after holding `voltage_v` for `steps` steps."""
        heating = self.heating_w(voltage_v)
        for _ in range(steps):
            temperatures_k = self.decay * temperatures_k + self.gain * heating
        return temperatures_k

    def steady_temperature_k(self, voltage_v: float) -> Matrix:
        """Each wire's temperature above ambient after holding `voltage_v` for ever: P / (h_c A_c)."""
        return self.heating_w(voltage_v) / (self.cooling_per_s * self.heat_capacity_j_k)

    def holding_power_w(self, temperature_k: float) -> float:
        """The power that holds a wire at `temperature_k` above ambient."""
        return temperature_k * self.cooling_per_s * self.heat_capacity_j_k


class WireBelief(NamedTuple):
    """How the wires differ from the model, as believed now; each array is [positive, negative] wire.

    A wire's temperature above the model's ambient then steps as
    T(k+1) = offset + decay (T(k) - offset) + heating * gain P(k), and the limits are kept for
    every heating factor up to `heating_high` (upper limit) and down to `heating_low` (lower limit),
    `margin_k` inside the band (the uncertainty of the wires' free response over the horizon).
    Within the horizon a step's heat decays at the model's rate: 0.1 s against a 34 s time
    constant, within 1e-4 K of the belief's for a cooling 20 % off.
    """

    heating: Matrix  # the estimate of each wire's heating per watt, as a factor of the model's
    heating_high: Matrix  # the upper limit is kept for this heating
    heating_low: Matrix  # the lower limit for this
    decay: Matrix  # each wire's decay per step
    ambient_offset_k: float  # the true ambient less the model's
    margin_k: Matrix  # each wire's limits are this far inside the band

    @classmethod
    def exact(cls, wires: JouleWires) -> WireBelief:
        """The wires exactly as modelled."""
        ones = np.ones(2)
        return cls(ones, ones, ones, np.full(2, wires.decay), 0.0, np.zeros(2))


class JouleLimits:
    """Limits on both wires' temperatures over a plan of `horizon` voltages, as QP rows.

    The temperature of wire i at step j = 1..np is decay^j T_i + sum_{l<j} response[j-1, l] P_i(l).
    - Upper limit: the QP gets auxiliary variables p = [p_0(0..np-1), p_1(0..np-1)], each wire's
      heating per step, held above P_i(u) by chords of it (hard rows); the limit is then linear
      in p, and met by p it is met by the wires. The chords between `CHORD_SEGMENTS` breakpoints
      over-estimate P_i by at most (width / 2)^2 / R: 0.23 W at 1 V apart, 2.3 mK per 10 ms step.
    - Lower limit: on the voltages, through tangents around a plan (`lower_rows`, each tick).
    Rows: the chords, then one upper row per wire and step, then one lower row per wire and step.
    """

    def __init__(self, wires: JouleWires, horizon: int, lower_k: float | None, upper_k: float | None,
                 voltage_limits: tuple[float, float]) -> None:
        require(horizon >= 1, "horizon", f"must be at least 1, got {horizon}")
        if lower_k is not None and upper_k is not None:
            require(lower_k < upper_k, "temperature_min_c", "must be below the upper limit")
        self.wires, self.horizon = wires, horizon
        self.lower_k, self.upper_k = lower_k, upper_k
        self.voltage_limits = voltage_limits
        self._steps = steps = np.arange(1, horizon + 1)
        self._free = wires.decay ** steps  # how T(k) carries to T(k+j)
        self.exact = WireBelief.exact(wires)
        lag = steps[:, None] - 1 - np.arange(horizon)[None, :]
        self._response = np.where(lag >= 0, wires.gain * wires.decay ** np.maximum(lag, 0), 0.0)

    def rows(self, soft: bool) -> LinearConstraints:
        """Every row of the limits; the lower ones zero until `lower_rows` gives them."""
        h, n_aux = self.horizon, 2 * self.horizon
        a_u: list[Matrix] = []
        a_aux: list[Matrix] = []
        b: list[Matrix] = []
        e: list[Matrix] = []
        group: list[int] = []
        names: list[str] = []
        if self.upper_k is not None:
            # Per wire, step l and segment [lo, hi] of its half: s_i slope u_l - p_i(l) <= lo hi / R.
            for wire, reach_v in enumerate((self.voltage_limits[1], -self.voltage_limits[0])):
                breakpoints = np.linspace(0.0, reach_v, CHORD_SEGMENTS + 1)
                for lo, hi in itertools.pairwise(breakpoints):
                    slope = (lo + hi) / self.wires.resistance_ohm
                    a_u.append(WIRE_SIGNS[wire] * slope * np.eye(h))
                    a_aux.append(-np.eye(h, n_aux, wire * h))
                    b.append(np.full(h, lo * hi / self.wires.resistance_ohm))
                    e.append(np.zeros((h, 2)))
                    group += [HARD_ROW] * h
            for wire, name in enumerate(WIRE_NAMES):
                a_u.append(np.zeros((h, h)))
                block = np.zeros((h, n_aux))
                block[:, wire * h:(wire + 1) * h] = self._response
                a_aux.append(block)
                b.append(np.full(h, self.upper_k))
                e.append(-np.outer(self._free, np.eye(2)[wire]))
                group += [len(names)] * h
                names.append(f"T upper {name}")
        if self.lower_k is not None:
            for name in WIRE_NAMES:
                a_u.append(np.zeros((h, h)))
                a_aux.append(np.zeros((h, n_aux)))
                b.append(np.zeros(h))
                e.append(np.zeros((h, 2)))
                group += [len(names)] * h
                names.append(f"T lower {name}")
        if not group:
            return frozen_constraints(np.zeros((0, h)), np.zeros(0), np.zeros((0, 2)), soft, np.zeros(0, int), ())
        return frozen_constraints(np.vstack(a_u), np.concatenate(b), np.vstack(e), soft, np.array(group), tuple(names),
                                  np.vstack(a_aux))

    @property
    def lower_first(self) -> int:
        """The index of the first lower-limit row: after the chords and upper rows, if any."""
        return 0 if self.upper_k is None else self.upper_first + 2 * self.horizon

    @property
    def upper_first(self) -> int:
        """The index of the first upper-limit row (after the chords)."""
        return 2 * CHORD_SEGMENTS * self.horizon

    def free_k(self, temperatures_k: Matrix, belief: WireBelief) -> Matrix:
        """Both wires' temperatures above the model's ambient at k+1 .. k+np at 0 V: shape (2, np)."""
        if belief is self.exact:
            return np.outer(temperatures_k, self._free)
        offset = belief.ambient_offset_k
        return offset + (temperatures_k - offset)[:, None] * belief.decay[:, None] ** self._steps

    def upper_bounds(self, temperatures_k: Matrix, belief: WireBelief) -> Matrix:
        """The upper rows' bounds b (after the chords, rows p_i: response p_i <= b) for the wires
        now: every wire heating up to `heating_high` keeps the limit, `margin_k` inside it."""
        assert self.upper_k is not None
        room = self.upper_k - belief.margin_k[:, None] - self.free_k(temperatures_k, belief)
        bounds: Matrix = (room / belief.heating_high[:, None]).ravel()
        return bounds

    def lower_rows(self, temperatures_k: Matrix, around_v: Matrix,
                   belief: WireBelief | None = None) -> tuple[Matrix, Matrix]:
        """The lower limit's rows A u <= b for the wires now, by tangents around the plan `around_v`
        (at least `LOWER_TANGENT_FLOOR_V` on each wire's side): met by u, met by the wires, if each
        heats at least `heating_low` of the model's (`margin_k` inside the limit)."""
        assert self.lower_k is not None
        belief = self.exact if belief is None else belief
        rows, constant = self.tangent_rows(temperatures_k, around_v, LOWER_TANGENT_FLOOR_V, belief, low=True)
        return (-rows.reshape(2 * self.horizon, self.horizon),
                (constant - self.lower_k - belief.margin_k[:, None]).ravel())

    def predict_k(self, temperatures_k: Matrix, plan_v: Matrix, belief: WireBelief | None = None) -> Matrix:
        """Both wires' temperatures above ambient at k+1 .. k+np under the plan: shape (2, np)."""
        belief = self.exact if belief is None else belief
        heating = self.wires.heating_w(plan_v) @ self._response.T
        if belief is not self.exact:
            heating *= belief.heating[:, None]
        predicted: Matrix = self.free_k(temperatures_k, belief) + heating
        return predicted

    def first_voltage_range(self, temperatures_k: Matrix, belief: WireBelief | None = None) -> tuple[float, float]:
        """The voltages within the limits after which no wire heating up to `heating_high` is above
        the upper limit (less `margin_k`) at the next step beyond where it would be at 0 V:
        free_i + heating gain P_i(u) <= max(upper - margin, free_i)."""
        assert self.upper_k is not None
        belief = self.exact if belief is None else belief
        free = self.free_k(temperatures_k, belief)[:, 0]
        room_k = np.maximum(self.upper_k - belief.margin_k - free, 0.0)
        half_v = np.sqrt(room_k * self.wires.resistance_ohm / (self.wires.gain * belief.heating_high))
        low_v, high_v = self.voltage_limits
        return max(low_v, -float(half_v[1])), min(high_v, float(half_v[0]))

    def tangent_rows(self, temperatures_k: Matrix, around_v: Matrix, floor_v: float = 0.0,
                     belief: WireBelief | None = None, low: bool = False) -> tuple[Matrix, Matrix]:
        """Linearised temperatures T_lin = A u + c of both wires around the plan `around_v`:
        A of shape (2, np, np) and c of shape (2, np). T_lin <= T for every u (P_i is convex).
        Each wire's tangent point is at least `floor_v` on its own side (where the plan does not
        heat a wire, a tangent at 0 would say that no voltage can). The heating is the belief's
        estimate, or with `low` its least (`heating_low`)."""
        belief = self.exact if belief is None else belief
        halves = np.maximum(np.multiply.outer(WIRE_SIGNS, around_v), floor_v)  # (2, np)
        # The tangent of h^2 / R at h = halves: 2 halves h / R - halves^2 / R, with h = s_i u.
        factor = (belief.heating_low if low else belief.heating)[:, None] / self.wires.resistance_ohm
        slope = 2.0 * halves * WIRE_SIGNS[:, None] * factor
        offset = -halves * halves * factor
        rows = self._response[None, :, :] * slope[:, None, :]
        constant = self.free_k(temperatures_k, belief) + offset @ self._response.T
        return rows, constant
