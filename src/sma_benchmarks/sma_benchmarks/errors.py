"""What a benchmark raises when it cannot go on; `sma` prints it as one line and exits 1."""

from sma_beam_model.errors import SmaError


class BenchError(SmaError):
    """A benchmark's graph did not come up or its run gave no figures."""
