"""`sma identify`: the deformation and thermal models fitted to a recorded run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sma_beam_model.identification import DEFAULT_MIN_FIT_PERCENT, PAPER_SAMPLE_TIME_S

NAME = "identify"
HELP = "fit the deformation and thermal models to a recorded run (paper Sect. 4.1) and write a model file"
DESCRIPTION = (
    "The models of a recorded run fitted as in the paper's Sect. 4.1, from any bag with "
    "tip_deflection, wire_power and wire_temperature or a run directory (its open_loop bag): a free "
    "second-order deformation model by subspace identification (PO-MOESP) at the recorded rate, then "
    "eq. 2 and the thermal model by prediction-error minimisation, with standard errors: eq. 5, or "
    "Joule heating per wire (resistance from the power, heat capacity, cooling and ambient from the "
    "temperature the sensor reads; for thermal.kind joule), by default whichever fits the temperature "
    "better. Every fifth block of "
    "about 3 s validates the fits. Writes MODEL.yaml, MODEL.validation.json and MODEL.validation.png "
    "(measured against modelled, like Fig. 4); use the model with --set model=MODEL.yaml. Bad data "
    "(too short, a missing topic, NaN runs, a saturated sensor, an input that misses the resonance, a "
    "fit under --min-fit) is a one-line error, exit 2."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", type=Path, help="a bag directory, or a run directory written by sma run")
    parser.add_argument("--structure", choices=("paper", "free", "both"), default="paper",
                        help="paper: eq. 2 and eq. 5 (default); free: a free second-order deformation "
                        "model with eq. 5; both: both files (the free one as NAME-free.yaml)")
    parser.add_argument("--thermal", choices=("auto", "linear-eq5", "joule"), default="auto",
                        help="the thermal structure: eq. 5 (the paper's), joule (each wire u^2/R through the "
                        "rectifier, the model thermal.kind joule reads) or auto (default): both, the one whose "
                        "temperature fits the validation blocks better kept")
    parser.add_argument("--ts", type=float, default=PAPER_SAMPLE_TIME_S, metavar="SECONDS",
                        help="sample time the fits compare at, a multiple of the recorded one "
                        "(default: the paper's %(default)s)")
    parser.add_argument("--out", type=Path, metavar="MODEL.yaml",
                        help="model file to write (default: identified.yaml in the run directory)")
    parser.add_argument("--min-fit", type=float, default=DEFAULT_MIN_FIT_PERCENT, metavar="PERCENT",
                        help="refuse to write a model that fits the validation data worse (default: %(default)s)")


def main(args: argparse.Namespace) -> int:
    from sma_beam_model.identification.identify import Structure
    from sma_cli.identify_bag import IdentifyOptions, run_identify, summary

    options = IdentifyOptions(args.source, Structure(args.structure), args.ts, args.out, args.min_fit, args.thermal)
    report = run_identify(options, lambda message: print(f"sma identify: {message}", file=sys.stderr, flush=True))
    print(summary(report))
    return 0
