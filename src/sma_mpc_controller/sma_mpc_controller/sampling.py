"""When a tick is due: the MPC node ticks once per complete sample, so that a lockstep run, whose
three measurements of a sample arrive on three topics in any order, is deterministic."""

from __future__ import annotations

from .safety import Reading


def sample_complete(deflection: Reading | None, temperature: Reading | None, power: Reading | None,
                    last_ticked_stamp_s: float, thermal_needed: bool) -> bool:
    """Whether a tick is due: a deflection newer than the last one ticked on, and (when thermal
    limits need them) the temperature and power of that same sample, or newer, are in too."""
    if deflection is None or deflection.stamp_s <= last_ticked_stamp_s:
        return False
    if not thermal_needed:
        return True
    return all(r is not None and r.stamp_s >= deflection.stamp_s for r in (temperature, power))
