"""``rollover synth``: the synthetic sample data in bags/, from the paper's Table 3; with
``--physics``, rollovers from a rigid-body physics engine."""

from __future__ import annotations

import argparse
from pathlib import Path

from rollover_ros.commands.log import log
from rollover_ros.commands.progress import progress

HELP = "generate SYNTHETIC test data: bags/ from the paper's Table 3, or physics rollovers"
DESCRIPTION = """\
Write, for each test of Table 3 of Funk et al. (SAE 2012-01-0605), the raw files its
instruments would have recorded (bags/<ID>/: CAN logs, bags, NMEA, video-analysis CSVs), the
test record made from them by the ingest path (bags/<ID>.mcap), the numbers the data were made
from (bags/truth/<ID>.json, which no fitter reads) and a figure (bags/figures/<ID>.png).

With --physics, rollovers the model did not make: a 2-D vehicle cross-section tumbling under a
rigid-body contact solver (pymunk/Chipmunk2D) with friction and restitution, initial
conditions across Table 3's ranges, one per seed (--seed S, --n N: seeds S to S+N-1). Each
test folder P<seed>/ holds can.log (a 1 kHz RR3K roll-rate sensor: --dbc rr3k), gps.nmea (before
trip) and three video-analysis folders (rate/: positions, to go with the CAN log; video/:
quarter-roll roll angles and positions; digitised/: angles and positions read off a graph);
the records made of them (P<seed>-rate.mcap, -video.mcap, -digitised.mcap) and the truth
(truth/P<seed>.json: first contact, peak, rest, df, θf). The estimator's development split is
seeds 1000-1039, its check split 3000-3039, its evaluation splits 2000-2039 and 4000-4039
(bench/online_eval.py).

The data are SYNTHETIC, and every record says so. Deterministic: the same seed gives the same
values.
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("synth", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=None,
                   help="output folder (default: bags, or physics with --physics)")
    p.add_argument("tests", nargs="*", metavar="ID", help="test IDs (default: all 12)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--physics", action="store_true",
                   help="rollovers from the rigid-body physics engine instead")
    p.add_argument("--n", type=int, default=1, help="--physics: how many tests (default 1)")
    p.add_argument("--seed", type=int, default=1000,
                   help="--physics: the first seed (default 1000)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Generate and list what was written. Raises IngestError for an unknown test ID or bad
    options."""
    from ingest.errors import IngestError

    if args.physics:
        if args.tests:
            raise IngestError("--physics takes no test IDs (use --seed and --n)")
        if args.n < 1 or args.seed < 0:
            raise IngestError(f"--n must be at least 1 and --seed not negative (got --n "
                              f"{args.n}, --seed {args.seed})")
        from ingest.synth.physics_tests import write_physics_tests

        out = Path(args.out or "physics")
        with progress(args.n, "physics tests") as step:
            paths = write_physics_tests(out, range(args.seed, args.seed + args.n), step)
        for path in paths:
            print(f"{path}  [SYNTHETIC, physics engine]")
        log.info(f"wrote {args.n} physics tests to {out}")
        return 0
    from ingest.synth.generate import generate, write_readme

    with progress(len(args.tests) if args.tests else 12, "synthetic tests") as step:
        generated = generate(Path(args.out or "bags"), args.tests or None,
                             figures=not args.no_figures, step=step)
    if not args.tests:
        write_readme(Path(args.out or "bags"), generated)
    for g in generated:
        print(f"{g.test_id}: {g.record_path}  ({len(g.raw_files)} raw inputs)")
    return 0
