"""`sma bench-graph --json`: the floor and the project's loop measured in one run, valid JSON with
both sets of figures and their ratios (figures, not asserted bounds: timing belongs to benchmarks)."""

import json

from conftest import sma


def test_bench_graph_prints_the_floor_the_project_and_their_ratio_as_json(ros_env):
    result = sma("bench-graph", "--seconds", "1", "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    for name in ("floor", "project", "composed"):
        assert figures[name]["answered"] > 0 and figures[name]["round_trips_per_s"] > 0
        assert set(figures[name]["latency_us"]) == {"median", "p99", "max"}
    for ratio in ("ratio", "ratio_composed"):
        assert set(figures[ratio]) == {"latency_median", "latency_p99", "late_fraction", "round_trips"}
