"""Errors of the `sma` command's own work: each is printed as one line."""

from sma_beam_model.errors import SmaError


class RunError(SmaError):
    """A run, replay or benchmark could not go on (a node died, a service never answered)."""


class BagError(SmaError):
    """A bag is not what the command needs (not written by `sma run`, or lacking a topic)."""
