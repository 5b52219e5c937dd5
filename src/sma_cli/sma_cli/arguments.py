"""Arguments and output habits several verbs share."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from sma_beam_model import catalog
from sma_beam_model.typed_config import parse_assignment


def overrides(assignments: Sequence[str]) -> dict[str, object]:
    """`--set KEY=VALUE` assignments as scenario overrides."""
    return dict(parse_assignment(text) for text in assignments)


def raw_assignment(text: str) -> tuple[str, str]:
    """`name=value` checked as YAML, with the value kept as written (it goes on to `-p name:=value`)."""
    name, _ = parse_assignment(text)
    return name, text.partition("=")[2]


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help=f"a shipped scenario ({', '.join(catalog.shipped_scenarios())}) "
                        "or a scenario YAML file")
    add_overrides_argument(parser, "override a scenario value, e.g. controller.horizon=20 (repeatable)")


def add_overrides_argument(parser: argparse.ArgumentParser, text: str = "override a scenario value (repeatable)"
                           ) -> None:
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help=text)


def add_json_argument(parser: argparse.ArgumentParser, text: str = "machine-readable output") -> None:
    parser.add_argument("--json", action="store_true", help=text)


def add_seconds_argument(parser: argparse.ArgumentParser, each: str) -> None:
    """A benchmark's `--seconds`, how long `each` of its runs lasts (default 10 s)."""
    parser.add_argument("--seconds", type=float, default=10.0, help=f"seconds per {each} (default: 10)")


def print_result(result: Any, as_text: Callable[[Any], str], as_json: bool) -> None:
    """A verb's result on stdout: indented JSON with --json, else as text (a table, a summary)."""
    print(json.dumps(result, indent=2) if as_json else as_text(result))


@contextlib.contextmanager
def native_output_to_stderr() -> Iterator[None]:
    """File descriptor 1 points at stderr for the block: what a C library prints goes there, and
    stdout keeps only what the command itself prints (valid JSON with --json)."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
