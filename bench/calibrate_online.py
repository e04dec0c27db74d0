"""The calibration of the estimator's discrepancy scales on the physics development split
(`ingest.synth.physics_tests.DEV_SEEDS`; with ``--check``, `CHECK_SEEDS`, to see whether a
choice made on it holds on tests it was not made on; the evaluation split is never used here).

Run: ``.venv/bin/python bench/calibrate_online.py [--n N] [--kind KIND] [--update-s S]
NAME=V1,V2,... ...``
with `fit.online.Tuning` fields (or ``discrepancy_scale``: a factor on all four discrepancy
scales, `SCALED`) and the values to try: every combination is run over the
first N development seeds and summarised (median and lowest 1-σ band coverage of df and θf,
median 2-σ coverage, the root mean square of the standardised errors of df and θf from roll
initiation to the true rest ("RMS z": over 1 the bands are narrower than the errors, under 1
wider; `fit.online.Tuning.band_scale` is the RMS over every kind and both at band scale 1, with
the line "all kinds"), the share of tests within 10 % from half-time, the share with rest
declared more than 0.2 s early, the estimates with θf 2 σ below the angle measured, and the
median log evidence: the estimator's log marginal likelihood of each record's data), then per
input kind how many tests' data each combination explains best (the highest evidence). The
defaults in `fit.online.config.Tuning` are the combination chosen with it.

The estimator is a particle filter: its numbers on one test vary with the seed its particles
are drawn with, and the lowest band of 40 tests by up to 20 points. ``--estimator-seeds K``
runs every test with seeds 0 to K − 1 and scores each test by its mean over them (the band
coverages, the share of runs within 10 %, declaring rest early, the log evidence), so that
a difference between settings is not the particles' luck.
"""

from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt
from online_eval import physics_one, tuning_numbers

from fit.online import UPDATE_S, Tuning
from ingest.synth.physics_tests import CHECK_SEEDS, DEV_SEEDS, KINDS
from rollover_ros.commands.arg_types import update_interval_s

FloatArray = npt.NDArray[np.float64]

SCALED = ("fast_sd_rad_s", "slow_walk_rad_s", "slope_walk_rad_s2", "distance_walk_m")
"""The discrepancy's scales, which ``discrepancy_scale`` multiplies together."""


def tuning_of(changed: dict[str, Any]) -> Tuning:
    """The default `Tuning` with these fields changed (``discrepancy_scale``: `SCALED`
    multiplied by it)."""
    base = Tuning()
    scale = changed.get("discrepancy_scale", 1.0)
    fields = {k: v for k, v in changed.items() if k != "discrepancy_scale"}
    return replace(base, **({name: getattr(base, name) * scale for name in SCALED} | fields))


def main() -> None:
    """Parse the grid and run it."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("grid", nargs="+", metavar="NAME=V1,V2", help="a Tuning field and values")
    ap.add_argument("--n", type=int, default=20, help="development seeds (default 20)")
    ap.add_argument("--check", action="store_true",
                    help=f"on the check seeds ({CHECK_SEEDS.start}-{CHECK_SEEDS.stop - 1}: "
                    "tests a choice made on the development split was not made on) instead")
    ap.add_argument("--kind", choices=KINDS, action="append", help="input kinds (default all)")
    ap.add_argument("--estimator-seeds", type=int, default=1, metavar="K",
                    help="run each test with the estimator's seeds 0 to K-1 and score it by "
                    "the mean (default 1: seed 0)")
    ap.add_argument("--update-s", type=update_interval_s, default=UPDATE_S, metavar="S",
                    help=f"the time between estimates, s (default {UPDATE_S}, the "
                    "estimator's own)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    numbers = tuning_numbers() | {"discrepancy_scale": float}
    names, values = [], []
    for item in args.grid:
        name, _, vals = item.partition("=")
        if name not in numbers or not vals:
            ap.error(f"{item}: not NAME=V1,V2 with NAME a number of fit.online.Tuning "
                     "(or discrepancy_scale)")
        try:
            values.append([numbers[name](v) for v in vals.split(",")])
        except ValueError:
            ap.error(f"{item}: the values of {name} must be {numbers[name].__name__}s")
        names.append(name)
    kinds = tuple(args.kind or KINDS)
    seeds = list(CHECK_SEEDS if args.check else DEV_SEEDS)[: args.n]
    print("| " + " | ".join(names) + " | kind | 1-σ df, θf (median) | lowest | 2-σ (median) "
          "| RMS z df, θf | ≤ 10 % from half-time | median worst | rest early | θf 2 σ below "
          "| log evidence |")
    print("|" + "---|" * (len(names) + 10))
    evidence: dict[tuple[float, ...], dict[str, list[float]]] = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        for combo in itertools.product(*values):
            changed: dict[str, Any] = dict(zip(names, combo, strict=True))
            tuning = tuning_of(changed)
            k = args.estimator_seeds
            jobs = [(seed, kind, e) for kind in kinds for seed in seeds for e in range(k)]
            seed_list, kind_list, est_list = zip(*jobs, strict=True)
            results = list(pool.map(physics_one, seed_list, kind_list, [tuning] * len(jobs),
                                    est_list, [False] * len(jobs),
                                    [args.update_s] * len(jobs)))
            evidence[combo] = {}
            z2: list[FloatArray] = []
            for kind in kinds:
                runs = [r for r in results if r.kind == kind]  # K runs per test, in order
                t = np.array([[x.score.band1_df, x.score.band1_thetaf, x.score.band2_df,
                               x.score.band2_thetaf, x.score.worst_half <= 0.10,
                               x.score.worst_half, x.score.rest_declared_s is not None
                               and x.score.rest_declared_s < -0.2, x.score.below_measured,
                               x.log_evidence, x.score.z2_df, x.score.z2_thetaf]
                              for x in runs]).reshape(len(seeds), k, 11)
                per_test = t.mean(axis=1)
                evidence[combo][kind] = list(per_test[:, 8])
                b1, b2 = per_test[:, :2], per_test[:, 2:4]
                z2.append(per_test[:, 9:])
                rms = np.sqrt(np.nanmean(per_test[:, 9:], axis=0))
                print("| " + " | ".join(f"{c:g}" for c in combo) + f" | {kind} | "
                      f"{np.median(b1[:, 0]):.0%}, {np.median(b1[:, 1]):.0%} | "
                      f"{b1[:, 0].min():.0%}, {b1[:, 1].min():.0%} | "
                      f"{np.median(b2[:, 0]):.0%}, {np.median(b2[:, 1]):.0%} | "
                      f"{rms[0]:.2f}, {rms[1]:.2f} | {per_test[:, 4].mean():.0%} | "
                      f"{np.median(per_test[:, 5]):.0%} | "
                      f"{per_test[:, 6].mean():.0%} | {int(t[:, :, 7].sum())} | "
                      f"{np.median(per_test[:, 8]):.0f} |", flush=True)
            print("| " + " | ".join(f"{c:g}" for c in combo) + " | all kinds | | | | "
                  f"{np.sqrt(np.nanmean(np.concatenate(z2))):.2f} | | | | | |", flush=True)
    combos = list(evidence)
    for kind in kinds:
        ev = np.array([evidence[c][kind] for c in combos])
        best = np.argmax(ev, axis=0)
        # a setting the likelihood does not see (rest_hold_s, say) leaves every test a tie
        tied = np.sum(np.isclose(ev, ev.max(axis=0), rtol=0.0, atol=1e-6), axis=0) > 1
        counts = ", ".join(f"{'/'.join(f'{v:g}' for v in c)}: "
                           f"{int(np.sum((best == i) & ~tied))}" for i, c in enumerate(combos))
        print(f"{kind}: the highest evidence, tests per combination ({best.size}): {counts}; "
              f"tied: {int(tied.sum())}")


if __name__ == "__main__":
    main()
