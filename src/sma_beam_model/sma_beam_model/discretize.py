"""Zero-order-hold discretisation (Franklin et al.), through scipy."""

from __future__ import annotations

import numpy as np
from scipy.signal import cont2discrete

from .config import require
from .statespace import StateSpace


def zoh(model: StateSpace, sample_time_s: float) -> StateSpace:
    """The discrete equivalent of a continuous model under a zero-order hold of `sample_time_s`."""
    require(not model.is_discrete, "model", "is already discrete")
    require(bool(np.isfinite(sample_time_s)) and sample_time_s > 0, "sample_time_s",
            f"must be a positive time in seconds, got {sample_time_s}")
    d = np.zeros((model.C.shape[0], model.n_inputs))
    a, b, c, _, _ = cont2discrete((model.A, model.B, model.C, d), sample_time_s, method="zoh")
    return StateSpace(a, b, c, sample_time_s)


def at_sample_time(model: StateSpace, sample_time_s: float, name: str) -> StateSpace:
    """`model` discretised at `sample_time_s`; a discrete model must already have that period."""
    if not model.is_discrete:
        return zoh(model, sample_time_s)
    assert model.sample_time_s is not None
    require(bool(np.isclose(model.sample_time_s, sample_time_s, rtol=1e-9, atol=0.0)), name,
            f"is discrete at {model.sample_time_s} s but the sample time is {sample_time_s} s")
    return model
