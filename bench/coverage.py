"""Calibration of the fitter's 90 % intervals on fresh synthetic records with known parameters.

Each trial draws a parameter set (Table-3-like ranges), makes a record of it (the generator's
true motion with impacts and plateau; a 1 kHz roll-rate sensor or video roll angles; 6 video
positions) whose given inputs and totals are measured with the errors the bootstrap assumes
(`fit.inference.uncertainty.InputUncertainty`), fits it, bootstraps, and checks whether the 90 %
intervals of f_s, h1 and h2 contain the truth.

Run: ``.venv/bin/python bench/coverage.py [--trials 200] [--replicates 200]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fit.errors import FitError
from fit.inference.uncertainty import bootstrap, f_s, h1_m, h2_m
from fit.model import solve
from ingest.fit_setup import fit_record
from ingest.synth.quick import random_params, synthetic_record


def main() -> None:
    """Run the trials and print the coverage of each parameter."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--replicates", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    names = {"f_s": f_s, "h1": h1_m(0), "h2": h2_m}
    hits = {k: 0 for k in names}
    widths: dict[str, list[float]] = {k: [] for k in names}
    done = failed = 0
    start = time.perf_counter()
    for trial in range(args.trials):
        params = random_params(rng)
        sol = solve(params)
        record = synthetic_record(sol, rng, rotation="rate" if trial % 2 else "angles")
        try:
            tf = fit_record(record, segments=1, g_m_s2=params.g_m_s2)
            s = tf.setup
            iv = bootstrap(s.inputs, s.trans, s.rot, tf.point, replicates=args.replicates,
                           seed=trial)
        except FitError as exc:
            failed += 1
            print(f"trial {trial}: not fitted: {exc}")
            continue
        done += 1
        for name, get in names.items():
            lo, hi = iv.interval(get)
            truth = float(np.ravel(get(sol))[0])
            hits[name] += lo <= truth <= hi
            widths[name].append(hi - lo)
    elapsed = time.perf_counter() - start
    print(f"{done} trials fitted ({failed} not), {args.replicates} bootstrap replicates each, "
          f"{elapsed:.0f} s ({elapsed / max(done, 1):.2f} s per trial)")
    for name in names:
        print(f"  {name:<4} 90 % interval covers the truth in {hits[name]}/{done} = "
              f"{100 * hits[name] / max(done, 1):.1f} % of trials; median width "
              f"{np.median(widths[name]):.3g} {'m' if name != 'f_s' else ''}")


if __name__ == "__main__":
    main()
