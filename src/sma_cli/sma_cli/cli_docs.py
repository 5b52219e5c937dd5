"""docs/cli.md: every `sma` verb's help, generated from the parsers themselves (a test keeps the
file up to date). Regenerate with `python -m sma_cli.cli_docs > docs/cli.md`."""

from __future__ import annotations

import argparse

from sma_cli.main import build_parser


def cli_reference() -> str:
    parser = build_parser()
    verbs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = ["# The `sma` command", "",
             "Generated from the command's parsers (`python -m sma_cli.cli_docs`); `sma VERB --help` prints the same.",
             "", "```", parser.format_help().rstrip(), "```"]
    for name, verb_parser in verbs.choices.items():
        lines += ["", f"## `sma {name}`", "", "```", verb_parser.format_help().rstrip(), "```"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(cli_reference(), end="")
