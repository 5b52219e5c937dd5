"""`sma bench` runs the closed loop per back end and prints its figures."""

import json

from sma_cli.main import main


def test_bench_json_reports_timings_statuses_and_agreement(capsys):
    assert main(["bench", "--scenario", "paper-simulation", "--solver", "daqp", "--solver", "reference",
                 "--ticks", "300", "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    assert [r["solver"] for r in results] == ["daqp", "reference"]
    for result in results:
        assert result["ticks"] == 300 and result["status_counts"] == {"SOLVED": 300}
        timing = result["tick_time_us"]
        assert 0 < timing["median"] <= timing["p99"] <= timing["max"]
        assert result["solve_time_us"]["median"] < timing["median"]
        assert result["max_deviation_from_reference_v"] <= 1e-4


def test_bench_table_has_a_row_per_run(capsys):
    assert main(["bench", "--scenario", "paper-experiment", "--solver", "daqp", "--ticks", "200"]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith("scenario") and "p99" in table[0]
    assert table[2].split()[:3] == ["paper-experiment", "daqp", "200"]


def test_a_back_end_the_scenario_refuses_is_skipped_saying_why(capsys):
    assert main(["bench", "--scenario", "physical-simulation", "--solver", "osqp", "--solver", "daqp",
                 "--ticks", "50", "--json"]) == 0
    captured = capsys.readouterr()
    assert "skipped physical-simulation with osqp: solver: osqp is set up for rows that never change" in captured.err
    assert [row["solver"] for row in json.loads(captured.out)] == ["daqp"]
    assert main(["bench", "--scenario", "physical-simulation", "--solver", "osqp"]) == 2
