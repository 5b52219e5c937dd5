"""The graph benchmarks' JSON: `sma bench-graph` (the floors, bare and with the design's messages,
and the project's loops, simulator and rig, apart and composed, with their ratios), `bench-live`
(the loop without a live view, with a reading, a decimated and a stalled client) and `bench-recorder`:
every set of figures present (figures, not asserted bounds: timing belongs to benchmarks)."""

import json

from conftest import sma


def test_bench_graph_prints_the_floors_the_project_and_their_ratios_as_json(ros_env):
    result = sma("bench-graph", "--seconds", "1", "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    for name in ("floor", "floor_design", "project", "composed", "rig", "rig_composed"):
        assert figures[name]["answered"] > 0 and set(figures[name]["latency_us"]) == {"median", "p99", "max"}
        assert figures[name]["fallbacks"] >= 0 and figures[name]["lost"] == 0, name
        if name.startswith("rig"):  # real time only: a rig has no lockstep
            assert figures[name]["round_trips_per_s"] is None
        else:
            assert figures[name]["round_trips_per_s"] > 0
    for ratio in ("ratio", "ratio_composed", "ratio_rig", "ratio_rig_composed", "ratio_design",
                  "ratio_composed_design"):
        assert set(figures[ratio]) == {"latency_median", "latency_p99", "late_fraction", "round_trips"}
        assert figures[ratio]["latency_p99"] > 0


def test_bench_recorder_gives_the_writers_growth_per_second_of_bag_time(ros_env):
    """The growth is the summary's chunk index: one entry per 50 ms chunk, some hundred bytes each."""
    result = sma("bench-recorder", "--seconds", "40", "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    assert figures["chunks_per_s"] == 20 and sorted(figures["memory_mb"]) == ["10", "20", "40"]
    assert 100 <= figures["growth_kb_per_s"] * 1e3 / figures["chunks_per_s"] <= 5000, figures
    too_short = sma("bench-recorder", "--seconds", "5", env=ros_env)
    assert too_short.returncode == 2 and "--seconds: must be at least 20" in too_short.stderr


def test_bench_live_runs_the_loop_without_a_view_with_a_reading_client_and_with_a_stalled_one(ros_env):
    result = sma("bench-live", "--seconds", "1", "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    for layout in ("composed", "project"):
        for client in ("none", "reading", "decimated", "stalled"):
            run = figures[f"{layout}_{client}"]
            assert run["answered"] > 0 and run["lost"] == 0, (layout, client)
            assert (run["client_received"] is None) == (client in ("none", "stalled"))
        # The reading client saw the loop's streams: five messages a tick, the first ones before it connected aside;
        # the decimated one five every 20 ms of the samples' stamps, a twentieth of the ticks (twice that if a
        # loaded machine stretched the ticks over twice the time; a view that did not decimate would give them all).
        whole, decimated = figures[f"{layout}_reading"], figures[f"{layout}_decimated"]
        assert whole["client_received"] >= 0.5 * 5 * whole["answered"]
        assert 0 < decimated["client_received"] <= 2 * 5 * decimated["answered"] / 20
