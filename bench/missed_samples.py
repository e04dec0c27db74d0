"""Samples the instruments missed: the streaming estimator over a physics record with a run
of its main stream's samples taken out, against the same record whole.

For each test of a split, its record of one input kind goes through
`ingest.replay.run_record` whole, and again with ``--drop`` samples in a row of its main
stream taken out from a third of the way through them (the roll rate for the rate kind,
the roll angles for video and digitised: quarter-roll steps a video analysis missed,
angles a graph did not show). Printed per test and gap: θf and df at the record's end, whole
and with the gap, and the samples the screen refused as outliers with the gap. A gap should
cost the estimate only what the samples held: the later samples are used as they come.

Run: ``.venv/bin/python bench/missed_samples.py [--split dev|check|eval|fresh] [--kind
rate|video|digitised] [--n N] [--drop 3,6]`` (default: the first 4 tests of the development
split, quarter-roll video, gaps of 1, 3 and 6 samples).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np
from physics_split import add_arguments, seeds_of

from ingest.record import Channel, TestRecord
from ingest.replay import run_record
from ingest.synth.physics_tests import physics_record, physics_test


def without(record: TestRecord, kind: str, n: int) -> TestRecord:
    """``record`` with ``n`` samples in a row of ``kind``'s main stream taken out, from a third
    of the way through them."""
    name = "roll_rate" if kind == "rate" else "roll_angle"
    ch: Channel | None = getattr(record, name)
    assert ch is not None
    keep = np.ones(ch.t_s.size, dtype=bool)
    keep[ch.t_s.size // 3: ch.t_s.size // 3 + n] = False
    kept = Channel(ch.t_s[keep], ch.values[keep], ch.unit, ch.source, ch.flags[keep],
                   ch.error_sd)
    return record.with_channels({name: kept})


def compare(seed: int, kind: str, drops: tuple[int, ...]) -> list[str]:
    """One test's lines: each gap's θf, df and outliers against the whole record's."""
    record = physics_record(physics_test(seed), kind)
    whole = run_record(record).estimates[-1]
    lines = []
    for n in drops:
        holed = run_record(without(record, kind, n))
        end = holed.estimates[-1]
        lines.append(f"  P{seed} {kind}, {n:3d} missed: θf {whole.thetaf_rad:7.2f} → "
                     f"{end.thetaf_rad:7.2f} rad ({end.thetaf_rad / whole.thetaf_rad - 1:+.2%}), "
                     f"df {whole.df_m:6.1f} → {end.df_m:6.1f} m "
                     f"({end.df_m / whole.df_m - 1:+.2%}); outliers {holed.counters.outlier}")
    return lines


def main() -> None:
    """Run the split's tests whole and with each gap; print the comparison."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_arguments(ap, kind="video")
    ap.add_argument("--drop", default="1,3,6",
                    help="the gaps, samples in a row, comma-separated (default 1,3,6)")
    args = ap.parse_args()
    if args.n is None:
        args.n = 4
    try:
        drops = tuple(int(x) for x in args.drop.split(","))
    except ValueError:
        ap.error(f"--drop {args.drop}: must be whole numbers separated by commas")
    if not drops or min(drops) < 1:
        ap.error(f"--drop {args.drop}: every gap must be at least 1 sample")
    seeds = seeds_of(ap, args)
    print(f"{args.split} split, {args.kind}: the record's end whole → with the gap")
    with ProcessPoolExecutor(args.jobs) as pool:
        for lines in pool.map(partial(compare, kind=args.kind, drops=drops), seeds):
            print("\n".join(lines), flush=True)


if __name__ == "__main__":
    main()
