"""The live_view node's parameters (fixed at start), declared once for the node and `sma parameters`."""

from __future__ import annotations

from sma_beam_model.settings import ParameterSpec
from sma_live_view.address import DEFAULT_HOST, DEFAULT_PORT
from sma_live_view.forwarding import DEFAULT_DECIMATED_RATE_HZ

NODE_NAME = "live_view"
DEFAULT_BACKLOG = 1024  # messages per client: about a second of the 1 kHz topics
PARAMETERS = (
    ParameterSpec("host", DEFAULT_HOST, "the address to serve on; a non-loopback one needs allow_remote",
                  read_only=True),
    ParameterSpec("port", DEFAULT_PORT, "the TCP port to serve on (0: any free port, printed)", read_only=True,
                  range=(0, 65535)),
    ParameterSpec("allow_remote", False, "serve on an address other machines reach (the protocol has no "
                  "authentication: whoever reaches it sees the whole graph)", read_only=True),
    ParameterSpec("decimated_rate_hz", DEFAULT_DECIMATED_RATE_HZ, "the rate of the /decimated/... copy of each "
                  "stream, for a client on a slow link [Hz]", read_only=True, range=(0.1, 1000.0)),
    ParameterSpec("backlog", DEFAULT_BACKLOG, "messages queued per client at most; the oldest is dropped beyond",
                  read_only=True, range=(16, 1_000_000)),
)
