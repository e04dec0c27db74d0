"""Benchmark of the fitter on the 12 records in bags/: point fits, and with uncertainty.

Run: ``.venv/bin/python bench/bench_fit.py [--repeats R]``. Prints medians over repeats.
"""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from timing import median_time

from fit.model.units import G_PAPER_M_S2
from ingest.fit_setup import fit_bags, fit_record
from ingest.mcap_record import read_record

BAGS = Path(__file__).resolve().parents[1] / "bags"


def main() -> None:
    """Time the fits and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    records = {p.stem: read_record(p) for p in sorted(BAGS.glob("*.mcap"))}
    for name in ("S1", "A1", "S0"):
        t = median_time(partial(fit_record, records[name], "auto", G_PAPER_M_S2), args.repeats)
        print(f"point fit of {name}: median {1000 * t:.0f} ms")
    t_all = median_time(partial(fit_bags, BAGS), args.repeats)
    print(f"all 12 point fits (reading the records too): median {t_all:.2f} s")
    t_unc = median_time(partial(fit_bags, BAGS, True), max(1, args.repeats // 2))
    print(f"all 12 fits with uncertainty (200 bootstrap replicates, 40 for S0, and the ±8 % "
          f"trip-speed refits): median {t_unc:.2f} s")


if __name__ == "__main__":
    main()
