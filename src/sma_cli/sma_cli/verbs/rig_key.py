"""`sma rig-key`: a new random key for a rig's authenticated link."""

from __future__ import annotations

import argparse
from pathlib import Path

from sma_beam_model.errors import ConfigError

NAME = "rig-key"
HELP = "write a new random key for a rig's authenticated link"
DESCRIPTION = (
    "A new random 256-bit key for a rig's authenticated link, written with mode 0600 and never over "
    "an existing file. Name it as key_file in the rig's calibration and flash the same key into the "
    "rig (docs/rig.md)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="the key file to create (mode 0600; never overwritten)")


def main(args: argparse.Namespace) -> int:
    from sma_hardware_bridge.session import write_key

    try:
        write_key(args.file)
    except FileExistsError:
        raise ConfigError(str(args.file), "exists already: a rig's key is never overwritten") from None
    print(f"{args.file}: a new 256-bit key, readable by you only; flash the same key into the rig and name "
          f"the file as key_file in its calibration")
    return 0
