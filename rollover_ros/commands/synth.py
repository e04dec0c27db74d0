"""``rollover synth``: the synthetic sample data in bags/, from the paper's Table 3."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "generate the SYNTHETIC sample test data in bags/ from the paper's Table 3"
DESCRIPTION = """\
Write, for each test of Table 3 of Funk et al. (SAE 2012-01-0605), the raw files its
instruments would have recorded (bags/<ID>/: CAN logs, bags, NMEA, video-analysis CSVs), the
test record made from them by the ingest path (bags/<ID>.mcap), the numbers the data were made
from (bags/truth/<ID>.json, which no fitter reads) and a figure (bags/figures/<ID>.png).

The data are SYNTHETIC: the model with each test's Table 3 numbers plus made-up impacts,
noise and instrument faults. Deterministic (fixed seeds): regenerating gives the same values.
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("synth", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="bags", help="output folder (default: bags)")
    p.add_argument("tests", nargs="*", metavar="ID", help="test IDs (default: all 12)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Generate and list what was written. Raises IngestError for an unknown test ID."""
    from ingest.synth.generate import generate, write_readme

    generated = generate(Path(args.out), args.tests or None, figures=not args.no_figures)
    if not args.tests:
        write_readme(Path(args.out), generated)
    for g in generated:
        print(f"{g.test_id}: {g.record_path}  ({len(g.raw_files)} raw inputs)")
    return 0
