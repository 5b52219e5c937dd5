"""docs/cli.md is what the parsers print: never stale."""

from pathlib import Path

from sma_cli.cli_docs import cli_reference

DOCS = Path(__file__).resolve().parents[3] / "docs" / "cli.md"


def test_the_cli_docs_are_generated_from_the_parsers():
    assert DOCS.read_text() == cli_reference(), "regenerate: python -m sma_cli.cli_docs > docs/cli.md"


def test_every_verb_is_documented_with_its_options():
    text = cli_reference()
    for heading in ("## `sma run`", "## `sma replay-controller`", "## `sma rig-key`", "## `sma bench-shield`"):
        assert heading in text
    assert "--stall-timeout SECONDS" in text and "--tolerance V" in text
