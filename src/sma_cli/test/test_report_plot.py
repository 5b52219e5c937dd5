"""report.png reads at a glance: the 5 % band and each run's settling time marked where the report
computes them, the envelope on a log scale, eq. 5's power panel named as the model's state, the
MPC's predicted temperature beside the measured one, legends off the traces."""

from pathlib import Path

import numpy as np
import pytest
from matplotlib.patches import Polygon, Rectangle

from sma_cli.reporting.plot import run_figure
from sma_cli.reporting.report import compute_report
from sma_recording.bag_format import CLOSED, OPEN
from sma_recording.reader import read_run

BAGS = Path(__file__).resolve().parents[3] / "bags"


@pytest.fixture(scope="module", params=["paper-simulation", "physical-simulation"])
def run(request):
    closed, opened = read_run(BAGS / request.param / CLOSED), read_run(BAGS / request.param / OPEN)
    figure = run_figure(closed, opened)
    yield closed, compute_report(closed, opened), figure.axes
    figure.clear()


def _vertical_lines_s(ax):
    return sorted(float(line.get_xdata()[0]) for line in ax.get_lines()
                  if len(line.get_xdata()) == 2 and line.get_xdata()[0] == line.get_xdata()[1])


def test_each_runs_settling_time_is_marked_where_the_report_has_it(run):
    _, report, axes = run
    settled = sorted([report[CLOSED]["settling_time_5pct_s"], report[OPEN]["settling_time_5pct_s"]])
    for ax in axes[:2]:
        assert _vertical_lines_s(ax) == pytest.approx(settled, abs=1e-9)


def test_the_5_percent_band_is_drawn_about_zero_at_5_percent_of_the_first_deflection(run):
    closed, _, axes = run
    band_mm = 0.05 * abs(closed.get("tip_deflection").fields["deflection"][0]) * 1e3
    (patch,) = [p for p in axes[0].patches if isinstance(p, Polygon | Rectangle) and p.get_label() == "5 % band"]
    corners = patch.get_path().transformed(patch.get_patch_transform()).vertices[:, 1] \
        if isinstance(patch, Rectangle) else patch.get_xy()[:, 1]
    assert (min(corners), max(corners)) == pytest.approx((-band_mm, band_mm))


def test_the_envelope_is_on_a_log_scale_and_the_closed_loop_one_ends_far_below_the_open(run):
    _, _, axes = run
    assert axes[1].get_yscale() == "log"
    envelopes = {line.get_label(): np.asarray(line.get_ydata()) for line in axes[1].get_lines()
                 if line.get_label() in ("open loop", "MPC")}
    assert envelopes["MPC"][-1] < 0.5 * envelopes["open loop"][-1]


def test_the_temperature_panel_shows_the_prediction_and_its_legend_is_off_the_traces(run):
    closed, _, axes = run
    labels = [line.get_label() for line in axes[4].get_lines()]
    assert "MPC's prediction, one sample ahead" in labels
    if closed.scenario.plant.kind.value == "physical":
        assert {"positive wire", "negative wire"} <= set(labels)
    legend = axes[4].get_legend()
    assert legend is not None and legend.get_bbox_to_anchor().x0 > axes[4].get_window_extent().x1 - 1


def test_eq5s_power_panel_says_it_is_the_models_state(run):
    closed, _, axes = run
    named = "eq. 5's power state" in axes[3].get_ylabel()
    assert named == (closed.scenario.plant.kind.value == "linear")
