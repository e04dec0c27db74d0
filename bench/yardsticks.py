"""Yardsticks for the streaming estimator on a physics test: what a line, and the rolling
shape, fitted to the true roll rate so far (no noise, every sample) would say of θf from half
the rest time on. No estimator sees them: they say how far the roll's remaining deceleration
strays from the one so far, the bound `bench/online_eval.py` sets the estimator beside.
Angles in rad, times in s from roll initiation.

Run: ``.venv/bin/python bench/yardsticks.py [--check] [--n N]`` prints the shape
yardsticks on the development split (the check split with ``--check``): at the prior's q,
with q fitted to the roll so far too, and fitted in hindsight.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from rolling_shape import fitted_law, power_law
from scipy.optimize import curve_fit

from fit.online import Tuning
from ingest.synth.physics_tests import CHECK_SEEDS, DEV_SEEDS, PhysicsTest, physics_test


def line_thetaf(test: PhysicsTest, t_s: float, hindsight: bool = False) -> float | None:
    """θf from a line through the true roll rate (no noise, every sample) since the peak, by
    ``t_s`` (``hindsight``: to rest): the true angle at ``t_s`` + ω²/(2·|slope|), rad; None
    with under 20 samples since the peak."""
    run = test.run
    span = (run.t_s >= test.peak_s) & (run.t_s <= (run.rest_s if hindsight else t_s))
    if span.sum() < 20:
        return None
    slope = np.polyfit(run.t_s[span], run.omega_rad_s[span], 1)[0]
    i = int(np.searchsorted(run.t_s, t_s))
    w = max(float(run.omega_rad_s[i]), 0.0)
    return float(run.theta_rad[i] + w * w / (2 * max(-slope, 1e-3)))


def yardstick(test: PhysicsTest, hindsight: bool = False) -> float:
    """What a line can do: from the true roll rate (no noise, every sample), a least-squares
    line since the peak, and θf = the true angle now + ω²/(2·|slope|), every 0.1 s from
    half the rest time on; the largest relative error of θf. No estimator sees this: it says
    how far the roll's remaining deceleration strays from the one so far. ``hindsight``: the
    line through the whole roll from the peak to rest instead (the best constant
    deceleration, known in advance)."""
    run = test.run
    worst = 0.0
    for t in np.arange(0.5 * run.rest_s, run.rest_s, 0.1):
        thf = line_thetaf(test, float(t), hindsight)
        if thf is not None:
            worst = max(worst, abs(thf / run.theta_rad[-1] - 1))
    return worst


def _shape_fit(test: PhysicsTest, t_s: float, q: float | None
               ) -> tuple[float, float, float] | None:
    """ω2 (rad/s), T (s) and q of the power law ω2·(1 − τ/T)^q (`rolling_shape.power_law`, τ
    from the peak) at ``q`` (None: q fitted too, within 0.1–4 as `rolling_shape.fitted_law`
    fits it), fitted by least squares to the true roll rate (no noise, every tenth engine
    step) from the peak to ``t_s``; None where the fit does not converge."""
    run = test.run
    span = (run.t_s >= test.peak_s) & (run.t_s <= t_s)
    tau = run.t_s[span][::10] - test.peak_s
    omega = run.omega_rad_s[span][::10]
    start = [float(np.clip(omega[:5].mean(), 0.01, 99.0)),
             float(np.clip(1.5 * tau[-1], 0.5, 59.0))]
    try:
        if q is None:
            (w2, span_s, shape), _ = curve_fit(
                power_law, tau, omega, p0=[*start, 1.0],
                bounds=([0.0, 0.1, 0.1], [100.0, 60.0, 4.0]), maxfev=5000)
            return float(w2), float(span_s), float(shape)
        at_q, _ = curve_fit(lambda x, w2, span_s: power_law(x, w2, span_s, q), tau, omega,
                            p0=start, bounds=([0.0, 0.1], [100.0, 60.0]), maxfev=5000)
    except RuntimeError:
        return None
    return float(at_q[0]), float(at_q[1]), q


def shape_yardstick(test: PhysicsTest, q: float | None, hindsight: bool = False) -> float:
    """What the rolling shape can say from the roll so far: every 0.1 s from half the rest
    time on, θf = the true angle then + the roll to the end of the power law at ``q`` (None:
    q fitted too) fitted to the true roll rate from the peak to then (`_shape_fit`;
    ω2·T/(q + 1)·(1 − τ/T)^(q + 1)); the largest relative error of θf. The noise, the
    sampling and the model's other unknowns are left out. ``hindsight`` (with ``q`` None):
    the law with q free fitted once from the peak to rest (`rolling_shape.fitted_law`, the
    fit the shape's prior comes from). Moments whose fit does not converge are left out."""
    run = test.run
    whole = fitted_law(test) if hindsight else None
    worst = 0.0
    for t in np.arange(0.5 * run.rest_s, run.rest_s, 0.1):
        if np.count_nonzero((run.t_s >= test.peak_s) & (run.t_s <= t)) < 200:
            continue
        fitted = whole if whole is not None else _shape_fit(test, float(t), q)
        if fitted is None:
            continue
        w2, span_s, shape = fitted
        left = max(1 - (t - test.peak_s) / span_s, 0.0)
        thf = run.theta_rad[int(np.searchsorted(run.t_s, t))] + (
            w2 * span_s / (shape + 1) * left ** (shape + 1))
        worst = max(worst, abs(thf / run.theta_rad[-1] - 1))
    return worst


def _one(seed: int) -> tuple[float, float, float]:
    """One test's shape yardsticks: at the prior's q, q fitted so far, q in hindsight."""
    test = physics_test(seed)
    return (shape_yardstick(test, Tuning().shape_median), shape_yardstick(test, None),
            shape_yardstick(test, None, hindsight=True))


def main() -> None:
    """Print, for a split, the share of tests each shape yardstick puts within 10 %."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="the check split instead")
    ap.add_argument("--n", type=int, help="the first N seeds")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = ap.parse_args()
    seeds = list(CHECK_SEEDS if args.check else DEV_SEEDS)[: args.n]
    with ProcessPoolExecutor(args.jobs) as pool:
        worst = np.array(list(pool.map(_one, seeds)))
    within = np.mean(worst <= 0.10, axis=0)
    print(f"{'check' if args.check else 'development'} split, {len(seeds)} tests (seeds "
          f"{seeds[0]}-{seeds[-1]}): θf within 10 % from half-time by the power law fitted "
          f"to the true roll rate so far at the prior's q ({Tuning().shape_median}): "
          f"{within[0]:.0%}; with q fitted too: {within[1]:.0%}; fitted once to the whole "
          f"roll in hindsight (q free): {within[2]:.0%}")


if __name__ == "__main__":
    main()
