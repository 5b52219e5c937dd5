"""`sma recover`: the bags a killed recorder never finalised, rebuilt."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "recover"
HELP = "rebuild the bags a killed recorder never finalised"
DESCRIPTION = (
    "The bags a killed recorder never finalised (SIGKILL, power loss), or damaged since, rebuilt: "
    "every chunk of the MCAP file whose CRC passes kept, before and after any damage, a finalised bag "
    "written (summary, indexes, CRCs, metadata.yaml with the counts), the stretches lost named as time "
    "ranges, the damaged file kept as *.mcap.partial. A finalised, intact bag is left alone."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", type=Path, help="a run directory or a bag directory")


def main(args: argparse.Namespace) -> int:
    from sma_recording.recover import bags_of, needs_recovery, recover

    for bag in bags_of(args.source):
        if not needs_recovery(bag):
            print(f"{bag}: finalised and intact, nothing to do")
            continue
        result = recover(bag)
        inside = [f"{before * 1e-9:.3f}-{after * 1e-9:.3f} s" for before, after in result.gaps_ns
                  if before >= 0 and after >= 0]
        lost = f"; damaged stretches lost between {', '.join(inside)}" if inside else ""
        orphans = f"; {result.orphans} messages dropped with their channel's lost definition" if result.orphans else ""
        magic = "; the file's damaged magic bytes restored" if result.magic_restored else ""
        print(f"{bag}: recovered {result.messages} messages up to stamp {result.last_stamp_ns * 1e-9:.3f} s{lost}"
              f"{orphans}{magic}; the damaged or unfinished file is kept as {result.partial_file.name}")
    return 0
