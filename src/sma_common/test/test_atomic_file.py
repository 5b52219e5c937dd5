"""A file written whole or not at all."""

from pathlib import Path

import pytest

from sma_common.atomic_file import write_atomically


def test_a_file_is_written_whole_or_not_at_all(tmp_path, monkeypatch):
    target = tmp_path / "metadata.yaml"
    write_atomically(target, "first: 1\n")

    def power_lost(self, _other):
        raise OSError("power lost")

    monkeypatch.setattr(Path, "replace", power_lost)
    with pytest.raises(OSError, match="power lost"):
        write_atomically(target, "second: 2\n")
    assert target.read_text() == "first: 1\n"  # the old one whole, never a half-written new one
