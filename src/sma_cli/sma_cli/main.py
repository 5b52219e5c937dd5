"""The `sma` command line: the verbs of `sma_cli.verbs`, and how their errors reach the user."""

from __future__ import annotations

import argparse
import errno
import sys
from collections.abc import Sequence

from sma_beam_model.errors import ConfigError, DataError, SmaError
from sma_cli.verbs import VERBS
from sma_recording.errors import BagError

HELP_WIDTH = 100  # columns: the same help on every terminal, and in docs/cli.md


def _formatter(prog: str) -> argparse.HelpFormatter:
    return argparse.HelpFormatter(prog, width=HELP_WIDTH)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sma", description="SMA beam vibration control with MPC.",
                                     formatter_class=_formatter)
    commands = parser.add_subparsers(dest="command", required=True)
    for verb in VERBS:
        verb_parser = commands.add_parser(verb.NAME, help=verb.HELP, description=verb.DESCRIPTION,
                                          formatter_class=_formatter)
        verb.add_arguments(verb_parser)
        verb_parser.set_defaults(handler=verb.main)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except ConfigError as error:  # the user's settings: usage
        print(f"sma: error: {error}", file=sys.stderr)
        return 2
    except (BagError, DataError) as error:  # the user's bag or its data: usage
        print(f"sma {args.command}: error: {error}", file=sys.stderr)
        return 2
    except SmaError as error:  # the work itself failed (a node died, ...)
        print(f"sma {args.command}: {error}", file=sys.stderr)
        return 1
    except OSError as error:  # a file or directory the user named
        cause = str(error)
        if error.errno == errno.ENOSPC:
            cause = f"disk full: {error.filename or 'no space left on the device'}"
        print(f"sma {args.command}: error: {cause}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
