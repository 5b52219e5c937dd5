"""What `sma replay-controller` calls agreeing: every tick answered, each within the tolerance."""

from sma_cli.replay import ReplayResult


def test_a_replay_agrees_only_when_every_tick_is_answered_within_the_tolerance():
    last_bits = ReplayResult(ticks=3, compared=3, identical=2, max_abs_difference_v=5.7e-11)
    assert not last_bits.agrees()  # the default: identical
    assert last_bits.agrees(1e-9) and not last_bits.agrees(1e-12)
    assert ReplayResult(ticks=3, compared=3, identical=3, max_abs_difference_v=0.0).agrees()
    assert not ReplayResult(ticks=3, compared=2, identical=2, max_abs_difference_v=0.0).agrees(1.0)
