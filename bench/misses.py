"""Where the streaming estimator misses the 10 % from half-time, and whether the data it has
seen by then say which records it will miss: diagnostics on a physics split, per input kind.

For each test of a split, its record of one input kind (`ingest.synth.physics_tests`) goes
through `ingest.replay.run_record`; nothing here feeds back into the estimator. Printed:

- how much of the roll is left at half the rest time (the truth alone): θ(half)/θf;
- θf within 10 % at half-time: the share of tests that are, and the share the estimator's own
  bands expect (the mean over tests of P(|N(0, SD)| < 10 % of θf) at its SD then);
- the bias: the median over tests of θf's error over its SD at 0.5, 0.7 and 0.9 of the rest
  time (0 for a predictive centred on the truth);
- the tests whose df or θf is more than 10 % off from half-time on, and when in the roll
  their worst error is;
- how θf moves: the times per test it changes by more than an eighth of a roll between two
  updates, from a quarter of the rest time to rest (median);
- whether the fit so far tells the hard records: the Spearman rank correlation over tests of
  the log evidence the estimator gains per second from a quarter to half the rest time (its
  one-step predictive density of the data then) with the root mean square of θf's error over
  its SD from half-time to rest (how far the record ends up outside its bands).

Run: ``.venv/bin/python bench/misses.py [--split dev|check|eval|fresh] [--kind
rate|video|digitised] [--n N]``.
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from physics_split import add_arguments, seeds_of
from scipy.special import ndtr
from scipy.stats import spearmanr

from fit.online import OnlineEstimator
from ingest.replay import run_record
from ingest.synth.physics_tests import KINDS, physics_record, physics_test

WITHIN = 0.1
"""The relative error the criterion allows from half-time on."""
JUMP_RAD = math.pi / 4
"""A change of θf between two updates counted as a jump: an eighth of a roll, rad."""
AT = (0.5, 0.7, 0.9)
"""The times (over the true rest time) the bias is read at."""


@dataclass(frozen=True)
class Miss:
    """One test's diagnostics (relative errors signed; times over the true rest time)."""

    rolled_at_half: float
    half_error: float
    half_sd_rel: float
    z_at: tuple[float, ...]
    worst: float
    worst_at: float
    evidence_per_s: float
    late_rms_z: float
    jumps: int


def diagnose(seed_kind: tuple[int, str]) -> Miss:
    """Run test ``seed``'s ``kind`` record and read its diagnostics."""
    seed, kind = seed_kind
    test = physics_test(seed)
    run = test.run
    rec = physics_record(test, kind)
    assert rec.roll_initiation is not None
    t0, rest = rec.roll_initiation.t_s, run.rest_s
    evidence: dict[float, float] = {}

    def observe(est: OnlineEstimator, t_s: float, _stream: int, _value: float) -> None:
        for frac in (0.25, 0.5):
            if frac not in evidence and t_s - t0 >= frac * rest:
                evidence[frac] = est.log_evidence

    estimates = run_record(rec, observe=observe).estimates
    t = np.array([e.t_s - t0 for e in estimates])
    thf, df = float(run.theta_rad[-1]), float(run.d_m[-1])
    thetaf = np.array([e.thetaf_rad for e in estimates])
    err = thetaf / thf - 1
    span = (t >= 0.25 * rest) & (t <= rest)
    z = np.array([(e.thetaf_rad - thf) / e.thetaf_sd_rad for e in estimates])
    err_d = np.array([e.df_m / df - 1 for e in estimates])
    half = int(np.argmin(np.abs(t - 0.5 * rest)))
    window = (t >= 0.5 * rest) & (t <= rest)
    both = np.maximum(np.abs(err), np.abs(err_d))
    worst = int(np.flatnonzero(window)[np.argmax(both[window])])
    i_half = int(np.searchsorted(run.t_s, 0.5 * rest))
    return Miss(
        rolled_at_half=float(run.theta_rad[min(i_half, run.t_s.size - 1)]) / thf,
        half_error=float(err[half]),
        half_sd_rel=estimates[half].thetaf_sd_rad / thf,
        z_at=tuple(float(z[int(np.argmin(np.abs(t - f * rest)))]) for f in AT),
        worst=float(both[worst]), worst_at=float(t[worst] / rest),
        evidence_per_s=(evidence[0.5] - evidence[0.25]) / (0.25 * rest),
        late_rms_z=float(np.sqrt(np.mean(z[window] ** 2))),
        jumps=int(np.count_nonzero(np.abs(np.diff(thetaf[span])) > JUMP_RAD)))


def report(kind: str, split: str, found: list[Miss]) -> str:
    """The summary of one kind's tests."""
    rolled = np.array([m.rolled_at_half for m in found])
    within = np.mean([abs(m.half_error) <= WITHIN for m in found])
    expected = np.mean([ndtr(WITHIN / m.half_sd_rel) - ndtr(-WITHIN / m.half_sd_rel)
                        for m in found])
    bias = np.median(np.array([m.z_at for m in found]), axis=0)
    missed = [m for m in found if m.worst > WITHIN]
    early = sum(m.worst_at <= 0.6 for m in missed)
    rho, p = spearmanr([m.evidence_per_s for m in found], [m.late_rms_z for m in found])
    bias_text = ", ".join(f"{b:+.2f} at {f:.1f}" for f, b in zip(AT, bias, strict=True))
    return (f"**{kind}**, {split} split ({len(found)} tests): at half the rest time the vehicle "
            f"has rolled a median {np.median(rolled):.0%} of its roll (10th percentile "
            f"{np.percentile(rolled, 10):.0%}). θf within 10 % at half-time in {within:.0%}; "
            f"its own bands expect {expected:.0%}. θf's error over its SD (median): "
            f"{bias_text} of the rest time. More than 10 % off from half-time: "
            f"{len(missed)} tests, {early} of them worst by 0.6 of the rest time"
            + (f" (worst at {', '.join(f'{m.worst_at:.2f}' for m in missed)})" if missed
               else "")
            + f". θf moves by more than an eighth of a roll between two updates a median "
            f"{np.median([m.jumps for m in found]):.0f} times per test from 1/4 of the rest "
            f"time to rest. The log evidence per second from 1/4 to 1/2 of the rest time against "
            f"θf's RMS error over SD from half-time to rest: Spearman ρ = {rho:+.2f} "
            f"(p = {p:.2f}).")


def main() -> None:
    """Print the split's diagnostics."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_arguments(ap, kind=None)
    args = ap.parse_args()
    seeds = seeds_of(ap, args)
    with ProcessPoolExecutor(args.jobs) as pool:
        for kind in [args.kind] if args.kind else KINDS:
            found = list(pool.map(diagnose, [(s, kind) for s in seeds]))
            print(report(kind, args.split, found))


if __name__ == "__main__":
    main()
