"""What the live view serves, decided without ROS or a server: the topics, a decimated copy of each
stream for slow links, and the reference lines its layout draws.

- Every recorded topic but /clock is served whole, as the middleware hands it over (CDR bytes,
  with the ros2msg definition the bags carry), so a client decodes exactly what the recorder stores.
- Each stream is also served decimated, under DECIMATED_PREFIX, at `decimated_rate_hz` of its
  messages' own stamps (a lockstep run's too): a client on a slow link subscribes to those.
- LIMITS_TOPIC (JSON) carries the lines a plot needs beside the traces: the settling band (5 % of
  the first deflection the view received), the voltage limits, the temperature band and the
  cutoff from the MPC's mpc_settings. It is sent with each decimated deflection sample, so a
  sliding plot always has it.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

from sma_beam_model.run_figures import SETTLING_FRACTION
from sma_common import topics
from sma_recording.bag_format import TOPIC_TYPES

DECIMATED_PREFIX = "/decimated"
LIMITS_TOPIC = "/live_view/limits"
DEFAULT_DECIMATED_RATE_HZ = 50.0
SERVED_TOPICS = {name: msgtype for name, msgtype in TOPIC_TYPES.items() if name != topics.CLOCK}
WHOLE_ONLY = (topics.MPC_SETTINGS,)  # rare messages: never decimated
# mpc_settings' parameters -> the reference line each gives (NaN there: no such limit).
SETTINGS_LINES = {"voltage_min_v": "voltage_min_v", "voltage_max_v": "voltage_max_v",
                  "temperature_min_c": "temperature_min_c", "temperature_max_c": "temperature_max_c",
                  "hard_cutoff_c": "cutoff_c"}


def decimated_topic(resolved_topic: str) -> str:
    """"/tip_deflection" -> "/decimated/tip_deflection" (a namespace is kept: /decimated/beam2/...)."""
    return DECIMATED_PREFIX + resolved_topic


class Decimator:
    """Keeps at most one message per period of its stamps, per topic; a stamp that goes back (a new
    run on the same graph) starts the topic again."""

    def __init__(self, rate_hz: float) -> None:
        if not rate_hz > 0:
            raise ValueError(f"decimated_rate_hz must be positive, got {rate_hz}")
        self.period_ns = round(1e9 / rate_hz)
        self._due_ns: dict[str, int] = {}

    def keep(self, topic: str, stamp_ns: int) -> bool:
        due = self._due_ns.get(topic)
        if due is not None and due - self.period_ns <= stamp_ns < due:
            return False
        self._due_ns[topic] = stamp_ns + self.period_ns
        return True


@dataclass
class ReferenceLines:
    """The lines the layout draws beside the traces; None until known."""

    settling_band_m: float | None = None
    voltage_min_v: float | None = None
    voltage_max_v: float | None = None
    temperature_min_c: float | None = None
    temperature_max_c: float | None = None
    cutoff_c: float | None = None

    def take_deflection(self, deflection_m: float) -> None:
        """The first deflection of a run sets the settling band (as the run report defines it)."""
        if self.settling_band_m is None and math.isfinite(deflection_m):
            self.settling_band_m = SETTLING_FRACTION * abs(deflection_m)

    def take_settings(self, parameters_json: str) -> None:
        """The MPC's settings (mpc_settings' JSON, which writes an unset limit as NaN)."""
        parameters = json.loads(parameters_json)
        for name, line in SETTINGS_LINES.items():
            value = parameters.get(name)
            if isinstance(value, (int, float)):
                setattr(self, line, float(value) if math.isfinite(value) else None)

    def restart(self) -> None:
        """A new run: its first deflection sets the band again (the settings stay: they are latched)."""
        self.settling_band_m = None

    def message(self) -> dict[str, float]:
        """The JSON message: the known lines, the band as its two edges."""
        known = {name: value for name, value in asdict(self).items() if value is not None}
        band = known.pop("settling_band_m", None)
        return known | ({} if band is None else {"settling_band_upper_m": band, "settling_band_lower_m": -band})


LIMITS_SCHEMA = {"type": "object", "title": "sma_live_view/Limits",
                 "properties": {name: {"type": "number"} for name in
                                ("settling_band_upper_m", "settling_band_lower_m", *SETTINGS_LINES.values())}}
