"""How predictable the physics tests' roll is from half the rest time, given everything
about the vehicle: whether the generator itself caps any estimator's "within 10 % from
half-time".

For each test of a split, the engine is run again with the same case and the same motion up
to half the rest time, and from then on other draws of the friction scatter between contacts
(`ingest.synth.physics_tests.other_future`), and with ``--perturb`` the roll rate and the
sideways speed then each off by a relative SD: K other futures of the same vehicle from
(about) the same state. An oracle that knew the case and the state at half-time, and so could
run the engine itself, would still not know which of them comes; its best point value is
their median. Printed: per test, the spread of the K + 1 futures' θf and df (the realised run
and the K others: 10th–90th percentiles over the median), and over the split the share of
futures whose θf and df both lie within 10 % of their test's median — what that oracle gets
within 10 % at half-time. Where it is near 100 %, the generator does not limit an
estimator: what limits one is what it does not know about the vehicle (its energy loss; the
case's friction, crush damping, restitution and outline). Nothing here is tuned, so the
evaluation split may be run.

Run: ``.venv/bin/python bench/predictability.py [--split dev|check|eval|fresh] [--n N]
[--futures K] [--perturb REL] [--jobs J]``.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from fit.model.units import m_to_ft, rad_to_rolls
from ingest.synth.physics_tests import SPLITS, other_future, physics_test


def futures(seed: int, k: int, perturb_rel: float) -> tuple[float, np.ndarray, np.ndarray]:
    """The test's half the rest time (s), and θf (rad) and df (m) of its realised run (first)
    and of ``k`` other futures from then (the roll rate and speed then off by
    ``perturb_rel``, SD)."""
    run = physics_test(seed).run
    half = 0.5 * run.rest_s
    runs = [run] + [other_future(seed, half, i, perturb_rel) for i in range(k)]
    return (half, np.array([r.theta_rad[-1] for r in runs]),
            np.array([r.d_m[-1] for r in runs]))


def main() -> None:
    """Run the futures of every test of the split and print the spread and the ceiling."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--split", choices=tuple(SPLITS), default="dev")
    ap.add_argument("--n", type=int, help="the first N seeds of the split")
    ap.add_argument("--futures", type=int, default=10, help="other futures per test (K)")
    ap.add_argument("--perturb", type=float, default=0.0, metavar="REL",
                    help="the roll rate and sideways speed at half-time each off by this "
                    "relative SD in the other futures (default 0: the same state)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = ap.parse_args()
    if args.futures < 1 or (args.n is not None and args.n < 1) or args.jobs < 1:
        ap.error("--futures, --n and --jobs take a positive number")
    if not 0.0 <= args.perturb < 1.0:
        ap.error(f"--perturb {args.perturb}: a relative SD from 0 up to 1")
    seeds = list(SPLITS[args.split])[: args.n]
    print(f"{len(seeds)} tests × {args.futures + 1} runs on {args.jobs} workers …",
          file=sys.stderr, flush=True)
    with ProcessPoolExecutor(args.jobs) as pool:
        out = list(pool.map(futures, seeds, [args.futures] * len(seeds),
                            [args.perturb] * len(seeds)))
    print("| test | half-time | θf median, rolls | θf 10–90 % | df median, ft | df 10–90 % |"
          " futures within 10 % |\n|---|---|---|---|---|---|---|")
    shares, realised = [], []
    for seed, (half, thf, df) in zip(seeds, out, strict=True):
        m_th, m_d = np.median(thf), np.median(df)
        within = (np.abs(thf / m_th - 1) <= 0.10) & (np.abs(df / m_d - 1) <= 0.10)
        shares.append(within.mean())
        realised.append(bool(within[0]))
        lo_th, hi_th = np.percentile(thf, [10, 90]) / m_th - 1
        lo_d, hi_d = np.percentile(df, [10, 90]) / m_d - 1
        print(f"| P{seed} | {half:.2f} s | {rad_to_rolls(m_th):.2f} | {lo_th:+.0%} to {hi_th:+.0%}"
              f" | {m_to_ft(m_d):.0f} | {lo_d:+.0%} to {hi_d:+.0%} | {within.mean():.0%} |")
    state = (f"the roll rate and speed then off by {args.perturb:.1%} (SD)" if args.perturb
             else "the same state then")
    print(f"\n{args.split} split, {len(seeds)} tests, {args.futures} other futures each from half"
          f" the rest time ({state}): θf and df both within 10 % of their test's median future in "
          f"{np.mean(shares):.1%} of the futures (the realised runs: {np.mean(realised):.0%}); "
          f"tests where every future is: {np.mean(np.array(shares) == 1):.0%}")


if __name__ == "__main__":
    main()
