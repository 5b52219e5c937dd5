"""Responses of a discrete linear model, computed as IIR filters (scipy's lfilter), so that a record
of 300,000 samples simulates in milliseconds. For x(k+1) = A x(k) + B u(k), y(k) = C x(k):

    y = sum over inputs j of forced_j(u_j)  +  sum over states i of x0_i * free_i.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter, ss2tf

from ..statespace import Matrix, StateSpace


def forced_response(model: StateSpace, u: Matrix) -> Matrix:
    """Outputs (p, N) from rest under the single input `u` (N,)."""
    return _filtered(model.A, model.B[:, :1], model.C, u)


def free_responses(model: StateSpace, samples: int) -> Matrix:
    """Outputs (n, p, N) without input from each unit initial state: C A^k e_i."""
    impulse = np.zeros(samples + 1)
    impulse[0] = 1.0
    # The impulse response of (A, e_i, C) is C A^(k-1) e_i for k >= 1: shifted by one, the free response.
    return np.stack([_filtered(model.A, np.eye(model.n_states)[:, i:i + 1], model.C, impulse)[:, 1:]
                     for i in range(model.n_states)])


def _filtered(a: Matrix, b: Matrix, c: Matrix, u: Matrix) -> Matrix:
    numerators, denominator = ss2tf(a, b, c, np.zeros((c.shape[0], 1)))
    return np.stack([lfilter(numerator, denominator, u) for numerator in numerators])
