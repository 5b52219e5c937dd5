"""Errors of recording, reading and playing bags: each is printed as one line."""

from sma_beam_model.errors import SmaError


class BagError(SmaError):
    """A bag is not what the command needs (not written by `sma run`, damaged, or lacking a topic)."""


class PlaybackError(SmaError):
    """Playing a bag could not go on (its subscribers never came)."""
