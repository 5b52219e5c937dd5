"""Linear time-invariant state-space models with checked shapes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ConfigError

Matrix = NDArray[np.float64]


def frozen_matrix(value: ArrayLike, field: str, shape: tuple[int | None, int | None]) -> Matrix:
    """`value` as a read-only 2-D float array of `shape` (None: any size), finite, or ConfigError."""
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(field, "is not a numeric matrix") from None
    if matrix.ndim != 2:
        raise ConfigError(field, f"must be a matrix (list of rows), got {matrix.ndim} dimension(s)")
    for axis, want in enumerate(shape):
        if want is not None and matrix.shape[axis] != want:
            raise ConfigError(field, f"must have shape {_shape_text(shape)}, got {matrix.shape}")
    if not np.all(np.isfinite(matrix)):
        raise ConfigError(field, "contains NaN or infinity")
    matrix.setflags(write=False)
    return matrix


def _shape_text(shape: tuple[int | None, int | None]) -> str:
    return "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"


@dataclass(frozen=True, eq=False)
class StateSpace:
    """x' = A x + B u (continuous, sample_time_s None) or x(k+1) = A x(k) + B u(k); y = C x.

    Shapes: A (n, n), B (n, m), C (p, n). No direct feed-through: the paper omits D (Sect. 3.2).
    """

    A: Matrix
    B: Matrix
    C: Matrix
    sample_time_s: float | None = None

    def __post_init__(self) -> None:
        a = frozen_matrix(self.A, "A", (None, None))
        n = a.shape[0]
        if a.shape != (n, n):
            raise ConfigError("A", f"must be square, got {a.shape}")
        object.__setattr__(self, "A", a)
        object.__setattr__(self, "B", frozen_matrix(self.B, "B", (n, None)))
        object.__setattr__(self, "C", frozen_matrix(self.C, "C", (None, n)))
        if self.sample_time_s is not None and not (np.isfinite(self.sample_time_s) and self.sample_time_s > 0):
            raise ConfigError("sample_time_s", f"must be a positive time in seconds, got {self.sample_time_s}")

    def __eq__(self, other: object) -> bool:
        """Equal matrices and sample time (the generated __eq__ cannot compare arrays)."""
        if not isinstance(other, StateSpace):
            return NotImplemented
        return self.sample_time_s == other.sample_time_s and all(
            np.array_equal(getattr(self, name), getattr(other, name)) for name in "ABC")

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.B.shape[1])

    @property
    def is_discrete(self) -> bool:
        return self.sample_time_s is not None
