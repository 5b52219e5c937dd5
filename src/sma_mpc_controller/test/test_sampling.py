"""A tick per complete sample."""

from sma_mpc_controller.safety import Reading
from sma_mpc_controller.sampling import sample_complete


def test_a_tick_waits_for_the_whole_sample_and_never_repeats_one():
    d, t, p = Reading(1e-3, 2.0), Reading(50.0, 2.0), Reading(0.5, 2.0)
    assert sample_complete(d, t, p, last_ticked_stamp_s=1.99, thermal_needed=True)
    assert not sample_complete(d, Reading(50.0, 1.99), p, 1.99, True)  # this sample's T not in yet
    assert not sample_complete(d, t, None, 1.99, True)
    assert sample_complete(d, None, None, 1.99, thermal_needed=False)
    assert not sample_complete(d, t, p, last_ticked_stamp_s=2.0, thermal_needed=True)  # ticked already
    assert not sample_complete(None, t, p, 1.0, True)
