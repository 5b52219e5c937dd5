"""A temperature floor the plant cannot reach yields to the damping, for a while.

The lower temperature limit keeps the wire near its phase change; it guards nothing (the upper
limits do, and they never yield). With soft limits its exact penalty outweighs any deflection, so
on a plant that cannot reach the floor (a wire that cools 30 % faster than eq. 5 says needs more
than the 1 W power limit to hold 50 degC) the MPC spends every tick holding the most heat it may
and stops damping. `FloorYield` watches the plan's slack on the floor: once it has stayed above
`UNMET_K` for `YIELD_AFTER_S`, the floor is lifted (its rows cannot bind) for `RETRY_AFTER_S`, the
MPC damps within the limits that remain, and the diagnostics say so; then the floor is tried
again, and yields again if still out of reach.
"""

from __future__ import annotations

UNMET_K = 0.05  # the floor's slack above this counts as not met
YIELD_AFTER_S = 1.0  # not met this long in a row: the floor yields
RETRY_AFTER_S = 5.0  # yielded this long: the floor is tried again


class FloorYield:
    def __init__(self, period_s: float) -> None:
        self._period_s = period_s
        self._unmet_s = 0.0
        self._yielded_s = 0.0
        self.yielded = False
        self.yields = 0  # times the floor yielded

    def observe(self, floor_slack_k: float) -> bool:
        """One solved tick with the plan's slack on the floor; whether the floor is yielded for
        the next tick."""
        if self.yielded:
            self._yielded_s += self._period_s
            if self._yielded_s >= RETRY_AFTER_S - 1e-9:
                self.yielded, self._unmet_s = False, 0.0
            return self.yielded
        self._unmet_s = self._unmet_s + self._period_s if floor_slack_k > UNMET_K else 0.0
        if self._unmet_s >= YIELD_AFTER_S - 1e-9:
            self.yielded, self._yielded_s = True, 0.0
            self.yields += 1
        return self.yielded

    def reset(self) -> None:
        self._unmet_s = self._yielded_s = 0.0
        self.yielded = False
