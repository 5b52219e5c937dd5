"""`sma study`: the spec refused by name when bad, a case equal to `sma run` of the same settings,
a local cluster and an external scheduler giving the same table, a worker killed mid-study, and
a study interrupted and started again."""

import csv
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import sma

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_cli.study.bench import as_table, bench_study
from sma_cli.study.case import closed_loop, run_case
from sma_cli.study.runner import RESULTS_FILE, run_study
from sma_cli.study.spec import load_study, parse_study
from sma_recording.reader import read_run

SPEC = {"format": "sma-study/1", "scenario": "paper-simulation", "set": {"duration_s": 2.0},
        "grid": {"plant.mismatch.deformation_gain": [-0.2, 0.2], "controller.offset_free": [False, True]},
        "random": {"samples": 2, "seed": 4, "ranges": {"plant.mismatch.natural_frequency": [-0.1, 0.1]}}}
TIMING = ("wall_s", "solve_p99_us")  # the columns that differ from run to run


def table(rows):
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def test_the_cases_are_the_grid_times_the_samples_drawn_with_the_seed():
    spec = parse_study(SPEC)
    cases = spec.cases()
    assert len(cases) == 8 and [c.index for c in cases] == list(range(8))
    assert {c.settings["plant.mismatch.deformation_gain"] for c in cases} == {-0.2, 0.2}
    draws = [c.settings["plant.mismatch.natural_frequency"] for c in cases]
    assert draws[:2] == draws[2:4] and all(-0.1 <= d <= 0.1 for d in draws)  # the samples, per grid point
    assert parse_study(SPEC).cases() == cases


@pytest.mark.parametrize(("change", "field"), [
    ({"format": "sma-study/0"}, "format"),
    ({"grid": {"controller.horizon": 20}}, "grid.controller.horizon"),
    ({"plot": {"x": "controller.horizon"}}, "plot.x"),
    ({"plot": {"metric": "speed"}}, "plot.metric"),
    ({"plot": {"panels": "controller.horizon"}}, "plot.panels"),
    ({"plot": {"colour": "red"}}, "plot.colour"),
    ({"random": {"samples": 0, "ranges": {"plant.mismatch.damping": [0.1, -0.1]}}},
     "random.ranges.plant.mismatch.damping"),
    ({"set": {"plant.mismatch.deformation_gain": 0.1}}, "plant.mismatch.deformation_gain"),
    ({"colour": "red"}, "colour")])
def test_a_bad_spec_is_refused_naming_the_entry(change, field):
    with pytest.raises(ConfigError) as error:
        parse_study({**SPEC, **change})
    assert error.value.field == field


def test_a_bad_setting_is_refused_naming_the_case_before_anything_runs(tmp_path):
    spec = parse_study({**SPEC, "grid": {"plant.mismatch.ambient_k": [0.0, 80.0]}})
    with pytest.raises(ConfigError) as error:
        run_study(spec, tmp_path / "out", workers=1)
    assert error.value.field == "case 2 plant.mismatch.ambient_k"
    assert not (tmp_path / "out" / RESULTS_FILE).exists()


def test_a_case_that_fails_is_a_row_with_its_error():
    row = run_case("paper-simulation", {"model": "no-such-model"})
    assert "no-such-model" in row["error"] and "settling_s" not in row


def test_a_sensor_offset_costs_a_dc_voltage_only_without_the_offset_free_estimator():
    offset = {"plant.disturbance.sensor_offset_m": 1e-4}
    plain = run_case("physical-simulation", offset)
    offset_free = run_case("physical-simulation", {**offset, "controller.offset_free": True})
    assert abs(plain["final_mean_voltage_v"]) > 0.05
    assert abs(offset_free["final_mean_voltage_v"]) < 0.01


def test_a_study_case_gives_the_commands_of_sma_run_with_the_same_settings(ros_env, tmp_path):
    settings = {"duration_s": 2.0, "plant.mismatch.deformation_gain": 0.1, "plant.disturbance.sensor_offset_m": 2e-5}
    run = tmp_path / "run"
    result = sma("run", "paper-simulation", *[f"--set={k}={v}" for k, v in settings.items()], "--out", str(run),
                 env=ros_env)
    assert result.returncode == 0, result.stderr
    recorded = read_run(run / "closed_loop").get("voltage_command").fields["voltage"]
    closed, _ = closed_loop(load_scenario("paper-simulation", settings))
    ticks = len(closed.voltage_v)
    np.testing.assert_array_equal(recorded[:ticks], closed.voltage_v)
    np.testing.assert_array_equal(recorded[ticks:], 0.0)  # the 0 V the MPC sends as it stops


def start_cluster(tmp_path, workers):
    """`dask scheduler` and `dask worker` processes on localhost, each in its own process group."""
    address_file = tmp_path / "scheduler.json"
    dask = str(Path(sys.executable).parent / "dask")
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", str(address_file)], **quiet)
    deadline = time.monotonic() + 60
    while not address_file.is_file() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert address_file.is_file(), "the scheduler did not start"
    address = yaml.safe_load(address_file.read_text())["address"]
    worker_processes = [subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                          "--no-dashboard", "--host", "127.0.0.1"], **quiet) for _ in range(workers)]
    from distributed import Client

    with Client(address) as client:
        client.wait_for_workers(workers, timeout=120)
    return address, [scheduler, *worker_processes]


def stop(processes):
    for process in processes:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def test_a_local_study_and_one_through_an_external_scheduler_give_the_same_table(tmp_path):
    spec = parse_study(SPEC)
    local = run_study(spec, tmp_path / "local", workers=2)
    address, processes = start_cluster(tmp_path, 2)
    try:
        remote = run_study(spec, tmp_path / "remote", scheduler=address)
    finally:
        stop(processes)
    assert not any(row["error"] for row in local)
    assert table(local) == table(remote)


def test_a_worker_killed_mid_study_leaves_no_case_without_its_row(tmp_path):
    spec = parse_study({**SPEC, "set": {"duration_s": 4.0}})
    address, processes = start_cluster(tmp_path, 2)
    results = tmp_path / "out" / RESULTS_FILE
    rows = []
    study = threading.Thread(target=lambda: rows.extend(run_study(spec, tmp_path / "out", scheduler=address)))
    try:
        study.start()
        deadline = time.monotonic() + 300
        while (not results.is_file() or len(results.read_text().splitlines()) < 2) and time.monotonic() < deadline:
            time.sleep(0.05)
        os.killpg(processes[1].pid, signal.SIGKILL)  # one worker, its nanny with it, mid-study
        study.join(timeout=600)
    finally:
        stop(processes)
    assert not study.is_alive()
    assert [row["case"] for row in rows] == [str(c.index) for c in spec.cases()]
    assert not any(row["error"] for row in rows)


def test_a_study_started_again_runs_only_the_cases_without_a_row(tmp_path):
    spec = parse_study(SPEC)
    out = tmp_path / "out"
    whole = run_study(spec, out, workers=1)
    lines = (out / RESULTS_FILE).read_text().splitlines()
    (out / RESULTS_FILE).write_text("\n".join(lines[:4]) + "\n")  # interrupted after three cases
    calls = []
    again = run_study(spec, out, workers=1, progress=lambda done, total, failed: calls.append(done))
    assert calls == [4, 5, 6, 7, 8]
    assert table(again) == table(whole)
    with (out / RESULTS_FILE).open() as stream:
        assert len(list(csv.DictReader(stream))) == 8
    other = parse_study({**SPEC, "set": {"duration_s": 3.0}})
    with pytest.raises(ConfigError, match="another study"):
        run_study(other, out, workers=1)


def test_sma_study_writes_the_table_and_the_plot(ros_env, tmp_path):
    spec_file = tmp_path / "offsets.yaml"
    spec_file.write_text(yaml.safe_dump({**SPEC, "plot": {"x": "plant.mismatch.deformation_gain",
                                                          "y": "plant.mismatch.natural_frequency",
                                                          "panels": "controller.offset_free", "metric": "iae_ratio"}}))
    assert load_study(spec_file).plot["metric"] == "iae_ratio"
    result = sma("study", str(spec_file), "--workers", "2", "--out", str(tmp_path / "out"), env=ros_env)
    assert result.returncode == 0, result.stderr
    assert "8 cases (0 failed)" in result.stdout and "8/8 cases" in result.stderr
    assert (tmp_path / "out" / "study.png").stat().st_size > 10_000


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parent.parent / "docs" / "studies").glob("*.yaml")),
                         ids=lambda path: path.name)
def test_the_shipped_studies_are_valid_in_every_case(path):
    spec = load_study(path)
    spec.check()
    assert {spec.plot["x"], spec.plot["y"], spec.plot["panels"]} <= set(spec.keys)


def test_bench_study_gives_the_rate_of_each_layout_and_the_speed_up():
    one, two = bench_study(cases=10, sma_runs=0)
    assert (one.layout, two.layout) == ("sma study --workers 1", "sma study --workers 2")
    assert one.cases == two.cases == 10
    for speed in (one, two):
        assert speed.cases_per_s < speed.steady_cases_per_s  # the start is paid once, before the first row
        assert 0 <= speed.overhead_per_case_s < speed.wall_s / speed.cases
    assert "speed-up from 1 to 2 workers" in as_table([one, two])
