"""A file written whole or not at all: what a reader of a run must be able to trust after a crash."""

from __future__ import annotations

import os
from pathlib import Path


def write_atomically(path: Path, text: str) -> None:
    """`text` into `path` by a temporary file beside it, synced, then renamed over it (and the
    directory synced, so that the rename itself survives a power loss)."""
    temporary = path.with_name(f".{path.name}.writing")
    with temporary.open("w") as stream:
        stream.write(text)
        stream.flush()
        os.fsync(stream.fileno())
    temporary.replace(path)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)
