"""Zero-order-hold discretisation (Franklin et al.), through scipy.

The matrix exponential of the augmented matrix [[A, B], [0, 0]] Ts, as scipy.signal.cont2discrete
computes it for "zoh", but without importing scipy.signal: that import costs every node 0.8 s of
CPU at start-up on a 2-core machine (scipy.stats and more come with it), for these three lines.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .statespace import StateSpace
from .typed_config import require


def zoh(model: StateSpace, sample_time_s: float) -> StateSpace:
    """The discrete equivalent of a continuous model under a zero-order hold of `sample_time_s`."""
    require(not model.is_discrete, "model", "is already discrete")
    require(bool(np.isfinite(sample_time_s)) and sample_time_s > 0, "sample_time_s",
            f"must be a positive time in seconds, got {sample_time_s}")
    n, m = model.n_states, model.n_inputs
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n], augmented[:n, n:] = model.A, model.B
    transition = expm(augmented * sample_time_s)
    return StateSpace(transition[:n, :n], transition[:n, n:], model.C, sample_time_s)


def at_sample_time(model: StateSpace, sample_time_s: float, name: str) -> StateSpace:
    """`model` discretised at `sample_time_s`; a discrete model must already have that period."""
    if not model.is_discrete:
        return zoh(model, sample_time_s)
    assert model.sample_time_s is not None
    require(bool(np.isclose(model.sample_time_s, sample_time_s, rtol=1e-9, atol=0.0)), name,
            f"is discrete at {model.sample_time_s} s but the sample time is {sample_time_s} s")
    return model
