"""Bags of a run: the MCAP format, the recorder node, reading, recovery and playback (no controller inside)."""
