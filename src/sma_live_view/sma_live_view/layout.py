"""The Foxglove layout shipped for a run, live or recorded, built with foxglove-sdk's layout types.

    python -m sma_live_view.layout DIR   # writes DIR/sma_beam.json and DIR/sma_beam_decimated.json

sma_beam.json plots the whole topics (a bag, or the live view on this machine); sma_beam_decimated.json
the live view's /decimated/... copies, for a client on a slow link. The settling band and the limits
come from the live view's /live_view/limits (a bag does not have them: its traces alone show).
Each panel's series are time-stamped by the message's arrival, which the live view and the bag
both set to the message's own stamp.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import foxglove.layouts as fl
from ament_index_python.packages import get_package_share_directory

from sma_common import topics
from sma_live_view.forwarding import DECIMATED_PREFIX, LIMITS_TOPIC

LAYOUT_FILES = {"sma_beam.json": "", "sma_beam_decimated.json": DECIMATED_PREFIX}
LIMIT_COLOUR, CUTOFF_COLOUR = "#888888", "#d62728"


def layout(prefix: str = "") -> fl.Layout:
    """The layout, its graph topics under `prefix` ("" or DECIMATED_PREFIX)."""
    def path(topic: str, field: str) -> str:
        return f"{prefix}/{topic.lstrip('/')}.{field}"

    def limit(field: str, label: str, colour: str = LIMIT_COLOUR) -> fl.PlotSeries:
        return fl.PlotSeries(value=f"{LIMITS_TOPIC}.{field}", label=label, line_style="dashed", color=colour)

    def plot(title: str, y_label: str, series: list[fl.PlotSeries]) -> fl.SplitItem:
        return fl.SplitItem(content=fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=series, y_axis_label=y_label, is_synced=True, show_legend=True, legend_display="top")))

    deflection = plot("Tip deflection", "deflection [m]", [
        fl.PlotSeries(value=path(topics.TIP_DEFLECTION, "deflection"), label="measured"),
        limit("settling_band_upper_m", "5 % band"), limit("settling_band_lower_m", "5 % band")])
    voltage = plot("Voltage", "voltage [V]", [
        fl.PlotSeries(value=path(topics.VOLTAGE_COMMAND, "voltage"), label="command"),
        fl.PlotSeries(value=path(topics.MPC_DIAGNOSTICS, "planned_voltage"), label="MPC's plan, before the shield"),
        limit("voltage_max_v", "limit"), limit("voltage_min_v", "limit")])
    temperature = plot("Wire temperature", "temperature [degC]", [
        fl.PlotSeries(value=path(topics.WIRE_TEMPERATURE, "temperature"), label="measured (the hotter wire)"),
        fl.PlotSeries(value=path(topics.MPC_DIAGNOSTICS, "predicted_temperature[0]"),
                      label="MPC's prediction, one sample ahead"),
        limit("temperature_min_c", "band"), limit("temperature_max_c", "band"),
        limit("cutoff_c", "cutoff", CUTOFF_COLOUR)])
    power = plot("Power", "power [W]", [fl.PlotSeries(value=path(topics.WIRE_POWER, "power"), label="power")])
    solve = plot("MPC timing", "time [s]", [
        fl.PlotSeries(value=path(topics.MPC_DIAGNOSTICS, "solve_time"), label="solve"),
        fl.PlotSeries(value=path(topics.MPC_DIAGNOSTICS, "tick_time"), label="whole tick")])
    states = fl.SplitItem(content=fl.StateTransitionsPanel(title="MPC and shield", config=fl.StateTransitionsConfig(
        is_synced=True, paths=[
            fl.StateTransitionsSeries(value=path(topics.MPC_DIAGNOSTICS, "status_name"), label="MPC status"),
            fl.StateTransitionsSeries(value=path(topics.MPC_DIAGNOSTICS, "safety_action"), label="MPC safety action"),
            fl.StateTransitionsSeries(value=path(topics.MPC_DIAGNOSTICS, "fallback_active"), label="fallback"),
            fl.StateTransitionsSeries(value=path(topics.SHIELD_STATUS, "last_trip_name"), label="shield's last trip"),
            fl.StateTransitionsSeries(value=path(topics.SHIELD_STATUS, "active"), label="shield active")])))
    column = fl.SplitContainer(direction="column", items=[deflection, voltage, temperature])
    side = fl.SplitContainer(direction="column", items=[power, solve, states])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=2, content=column), fl.SplitItem(proportion=1, content=side)]))


def layout_file(name: str = "sma_beam.json") -> Path:
    """Where a shipped layout is installed (share/sma_live_view/foxglove/)."""
    return Path(get_package_share_directory("sma_live_view")) / "foxglove" / name


def write_layouts(directory: Path) -> list[Path]:
    written = []
    for name, prefix in LAYOUT_FILES.items():
        written.append(directory / name)
        written[-1].write_text(json.dumps(json.loads(layout(prefix).to_json()), indent=2) + "\n")
    return written


if __name__ == "__main__":
    for written_path in write_layouts(Path(sys.argv[1])):
        print(written_path)
