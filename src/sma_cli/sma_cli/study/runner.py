"""A study's cases on Dask: a local cluster of N worker processes, or an existing scheduler.

Each case is one task (`case.run_case`), retried on another worker if its worker dies; a case
that still cannot be run is a row with its error. Rows are appended to `results.csv` as they
come, so a study interrupted and started again runs only the cases it has no row for (its spec,
kept beside the results as `study.yaml`, must be the same).
"""

from __future__ import annotations

import csv
import logging
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import yaml

from sma_beam_model.errors import ConfigError

from .case import WIRE_COLUMNS, run_case
from .spec import METRICS, Case, StudySpec

RESULTS_FILE = "results.csv"
SPEC_FILE = "study.yaml"
RETRIES = 2  # a case whose worker died is run again this many times


def columns(spec: StudySpec) -> list[str]:
    return ["case", *spec.keys, *METRICS, *WIRE_COLUMNS, "wall_s", "error"]


def run_study(spec: StudySpec, out: Path, workers: int = 2, scheduler: str | None = None,
              progress: Callable[[int, int, int], None] | None = None) -> list[dict[str, str]]:
    """Run every case not yet in `out`'s results; the whole table, in case order."""
    from distributed import Client, LocalCluster, as_completed

    spec.check()
    out.mkdir(parents=True, exist_ok=True)
    _keep_spec(spec, out / SPEC_FILE)
    done = _read_rows(out / RESULTS_FILE)
    todo = [case for case in spec.cases() if str(case.index) not in done]
    total = len(spec.cases())
    failed = sum(1 for row in done.values() if row["error"])
    if todo:
        # On loopback only, its HTTP routes on a free port (a fixed one would clash with any other cluster).
        cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                                       silence_logs=logging.ERROR)
        with Client(scheduler or cluster) as client, _AppendingCsv(out / RESULTS_FILE, columns(spec)) as writer:
            futures = {client.submit(run_case, spec.scenario, spec.overrides(case), key=f"sma-study-case-{case.index}",
                                     retries=RETRIES, pure=False): case for case in todo}
            for future in as_completed(futures):
                case = futures[future]
                try:
                    figures = future.result()
                except Exception as error:  # noqa: BLE001 - a worker lost RETRIES + 1 times: the case's row
                    figures = {"error": f"{type(error).__name__}: {' '.join(str(error).split())}"}
                row = _row(spec, case, figures)
                writer(row)
                done[row["case"]] = row
                failed += bool(row["error"])
                if progress is not None:
                    progress(len(done), total, failed)
        if cluster is not None:
            cluster.close()
    return [done[str(case.index)] for case in spec.cases()]


def _row(spec: StudySpec, case: Case, figures: dict[str, object]) -> dict[str, str]:
    row = {"case": str(case.index), **{key: _text(case.settings[key]) for key in spec.keys}}
    for column in (*METRICS, *WIRE_COLUMNS, "wall_s"):
        row[column] = _text(figures.get(column, math.nan))
    row["error"] = str(figures.get("error", ""))
    return row


def _text(value: object) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _keep_spec(spec: StudySpec, path: Path) -> None:
    text = yaml.safe_dump(spec.as_dict(), sort_keys=False)
    if path.is_file() and path.read_text() != text:
        raise ConfigError(str(path.parent), "holds another study's results (its study.yaml differs): "
                          "choose another --out, or remove it")
    path.write_text(text)


def _read_rows(path: Path) -> dict[str, dict[str, str]]:
    if not path.is_file():
        return {}
    with path.open(newline="") as stream:
        return {row["case"]: row for row in csv.DictReader(stream) if row.get("case")}


class _AppendingCsv:
    """A CSV of rows, its header written once, each row flushed as it comes (a study killed
    keeps every row written)."""

    def __init__(self, path: Path, fieldnames: list[str]) -> None:
        self._path, self._fieldnames = path, fieldnames
        self._stream: TextIO | None = None

    def __enter__(self) -> Callable[[dict[str, str]], None]:
        new = not self._path.is_file() or self._path.stat().st_size == 0
        self._stream = stream = self._path.open("a", newline="")
        writer = csv.DictWriter(stream, self._fieldnames)
        if new:
            writer.writeheader()

        def write(row: dict[str, str]) -> None:
            writer.writerow(row)
            stream.flush()
        return write

    def __exit__(self, *_: object) -> None:
        assert self._stream is not None
        self._stream.close()


def progress_bar(stream: TextIO = sys.stderr) -> Callable[[int, int, int], None]:
    """A one-line progress bar: cases done of all, failed, cases per second."""
    start = time.perf_counter()

    def show(done: int, total: int, failed: int) -> None:
        width = 30
        filled = round(width * done / total)
        rate = done / max(time.perf_counter() - start, 1e-9)
        stream.write(f"\rstudy [{'#' * filled}{'.' * (width - filled)}] {done}/{total} cases, {failed} failed, "
                     f"{rate:.2f} cases/s")
        if done == total:
            stream.write("\n")
        stream.flush()
    return show
