"""Errors of the `sma` command's own work: each is printed as one line."""

from sma_beam_model.errors import SmaError


class RunError(SmaError):
    """A run or benchmark could not go on (a node died, a service never answered)."""
