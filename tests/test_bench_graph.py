"""`sma bench-graph --json`: the floors (bare, and with the design's messages) and the project's loop
measured in one run, valid JSON with every set of figures and their ratios (figures, not asserted
bounds: timing belongs to benchmarks)."""

import json

from conftest import sma


def test_bench_graph_prints_the_floors_the_project_and_their_ratios_as_json(ros_env):
    result = sma("bench-graph", "--seconds", "1", "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    for name in ("floor", "floor_design", "project", "composed"):
        assert figures[name]["answered"] > 0 and figures[name]["round_trips_per_s"] > 0
        assert set(figures[name]["latency_us"]) == {"median", "p99", "max"}
    for ratio in ("ratio", "ratio_composed", "ratio_design", "ratio_composed_design"):
        assert set(figures[ratio]) == {"latency_median", "latency_p99", "late_fraction", "round_trips"}
