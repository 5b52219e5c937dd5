"""docs/parameters.md is what `sma parameters` generates from the declarations: never stale."""

from pathlib import Path

from sma_cli.parameter_docs import parameter_table

DOCS = Path(__file__).resolve().parents[3] / "docs" / "parameters.md"


def test_the_parameter_docs_are_generated_from_the_declarations():
    assert DOCS.read_text() == parameter_table("paper-simulation"), "regenerate: sma parameters > docs/parameters.md"


def test_every_declared_parameter_is_documented_with_its_range():
    text = parameter_table("paper-simulation")
    for row in ("| `horizon` | `10` | 1 .. 200 | yes |", "| `stale_after_ticks` | `5` | 1 .. 1000 | yes |",
                "| `hard_cutoff_c` | `NaN` |  |  |", "| `lockstep` | `True` |  |  |",
                "| `device` | `'udp'` |  |  | Device back end: udp, serial, nidaqmx |"):
        assert row in text
