"""The rolling phase's shape q and the settling after it on the physics development split:
the prior of `fit.online.Tuning.shape_median` and `shape_sd_log`, and `settle_sd_rad`,
`settle_sd_m`; and the roll-rate staircase about the fitted shape.

For each test, the true roll rate (the engine's, every step, no noise) from the peak to
rest is fitted in hindsight by least squares with ω2·(1 − τ/T)^q (τ from the peak;
`fit.online.trajectory`): q = 1 is the paper's constant deceleration, q = ½ a kinetic
energy that falls linearly in time. The prior is the fitted q's median and the SD of log q
(half the distance between its 16th and 84th percentiles). The evaluation split is never
used here; ``--check`` fits the check split instead, to see whether the prior holds there.

The staircase (`staircase`): the true roll rate less that fitted law, from the peak to
rest: its SD, and its correlation time, the lag at which its autocorrelation first falls to
1/e (for an AR(1), whose autocorrelation is exp(−lag/τc), τc). Set beside
`fit.online.Tuning.fast_tau_s`, which is the estimator's discrepancy's about the model's own
line, not about this fit in hindsight.

The settling (`settling`): from the first time after the peak the true roll rate is under
the rest rate (`fit.online.Tuning.rest_rate_rad_s`) to rest, how far the roll angle and the
CG still go; the tuning's numbers are their root mean squares. Where the vehicle comes to
rest (`rest_face`): on a face (a whole number of quarter rolls from upright) or off one.

Run: ``.venv/bin/python bench/rolling_shape.py [--check] [--n N]``.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.optimize import curve_fit

from fit.model.units import rad_to_rolls
from fit.online import Tuning
from ingest.synth.physics_tests import CHECK_SEEDS, DEV_SEEDS, PhysicsTest, physics_test


def power_law(x: np.ndarray, w2: float, span_s: float, q: float) -> np.ndarray:
    """The rolling shape's roll rate ω2·(1 − τ/T)^q at times ``x`` = τ from the peak (rad/s;
    0 past T = ``span_s``)."""
    return np.asarray(w2 * np.clip(1 - x / span_s, 0.0, None) ** q)


def fitted_law(test: PhysicsTest) -> tuple[float, float, float]:
    """ω2 (rad/s), T (s) and q of the least-squares power law through one test's true roll
    rate from the peak to rest."""
    run = test.run
    span = (run.t_s >= test.peak_s) & (run.t_s <= run.rest_s)
    tau = run.t_s[span] - test.peak_s
    omega = run.omega_rad_s[span]
    (w2, span_s, q), _ = curve_fit(power_law, tau, omega,
                                   p0=(float(omega[:50].mean()), float(tau[-1]), 1.0),
                                   bounds=([0.0, 0.1, 0.1], [100.0, 30.0, 4.0]), maxfev=5000)
    return float(w2), float(span_s), float(q)


LAG_STEP_S = 0.005
"""The spacing of the lags the staircase's autocorrelation is read at, s."""
ONE_OVER_E = math.exp(-1.0)
"""The autocorrelation an AR(1) has after one correlation time."""


def staircase(test: PhysicsTest, law: tuple[float, float, float]) -> tuple[float, float]:
    """The SD (rad/s) of one test's true roll rate less its fitted ``law`` (`fitted_law`'s
    ω2, T, q) from the peak to rest, and the lag (s) at which that residual's
    autocorrelation first falls to 1/e (linear between the lags `LAG_STEP_S` apart; NaN if
    it does not within half the span)."""
    run = test.run
    span = (run.t_s >= test.peak_s) & (run.t_s <= run.rest_s)
    t = run.t_s[span]
    # on an even grid, so that a lag is a fixed number of samples
    grid = np.arange(t[0], t[-1], LAG_STEP_S)
    residual = np.interp(grid, t, run.omega_rad_s[span] - power_law(t - test.peak_s, *law))
    residual = residual - residual.mean()
    var = float(np.mean(residual**2))
    previous = 1.0
    for k in range(1, grid.size // 2):
        acf = float(np.mean(residual[:-k] * residual[k:])) / var
        if acf <= ONE_OVER_E:
            return float(np.sqrt(var)), LAG_STEP_S * (k - 1 + (previous - ONE_OVER_E)
                                                      / (previous - acf))
        previous = acf
    return float(np.sqrt(var)), float("nan")


def settling(test: PhysicsTest) -> tuple[float, float, float]:
    """The roll angle (rad) and CG distance (m) one test's vehicle still goes (signed), and
    the time it takes (s), from the first time after the peak its true roll rate is under
    the rest rate to rest."""
    run = test.run
    slow = (run.t_s >= test.peak_s) & (np.abs(run.omega_rad_s) < Tuning().rest_rate_rad_s)
    i = int(np.flatnonzero(slow)[0])
    return (float(run.theta_rad[-1] - run.theta_rad[i]), float(run.d_m[-1] - run.d_m[i]),
            float(run.rest_s - run.t_s[i]))


def rest_face(test: PhysicsTest) -> tuple[float, float]:
    """Where one test's vehicle comes to rest: its final roll angle's distance from the
    nearest whole quarter roll, and from the quarter roll nearest the farthest angle it
    reached (rad, signed)."""
    quarter = np.pi / 2
    final = float(test.run.theta_rad[-1])
    farthest = float(test.run.theta_rad.max())
    return (final - quarter * round(final / quarter),
            final - quarter * round(farthest / quarter))


def main() -> None:
    """Fit every test of the split and print the shape's prior and the settling."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="the check split instead")
    ap.add_argument("--n", type=int, help="the first N seeds")
    args = ap.parse_args()
    seeds = list(CHECK_SEEDS if args.check else DEV_SEEDS)[: args.n]
    tests = [physics_test(s) for s in seeds]
    laws = [fitted_law(t) for t in tests]
    q = np.array([law[2] for law in laws])
    lo, mid, hi = np.percentile(np.log(q), [16, 50, 84])
    print(f"{'check' if args.check else 'development'} split, {len(q)} tests "
          f"(seeds {seeds[0]}-{seeds[-1]}): fitted q from {q.min():.2f} to {q.max():.2f}, "
          f"10-90 % {np.percentile(q, 10):.2f}-{np.percentile(q, 90):.2f}, "
          f"{np.mean(q >= 1):.0%} at least 1 (the paper's)")
    print(f"prior: shape_median = {np.exp(mid):.2f}, shape_sd_log = {(hi - lo) / 2:.2f}")
    sd, lag = np.array([staircase(t, law) for t, law in zip(tests, laws, strict=True)]).T
    print(f"staircase: the roll rate less the fitted law has an SD of {np.median(sd):.2f} "
          f"rad/s (median), and its autocorrelation falls to 1/e after "
          f"{np.nanmedian(lag):.2f} s (median; 10-90 % {np.nanpercentile(lag, 10):.2f}-"
          f"{np.nanpercentile(lag, 90):.2f} s)")
    theta, dist, took = np.array([settling(t) for t in tests]).T
    print(f"settling: the roll angle goes {rad_to_rolls(np.median(theta)):+.3f} roll (median; "
          f"{np.count_nonzero(theta < 0)} of {len(tests)} tests rock back), the CG "
          f"{np.median(dist):+.2f} m, in {np.median(took):.2f} s; "
          f"settle_sd_rad = {np.sqrt(np.mean(theta**2)):.2f} "
          f"({rad_to_rolls(np.sqrt(np.mean(theta**2))):.3f} roll), "
          f"settle_sd_m = {np.sqrt(np.mean(dist**2)):.2f}")
    off, from_farthest = np.abs(np.array([rest_face(t) for t in tests])).T
    face = off <= np.radians(0.5)
    on_it = face & (from_farthest <= np.radians(0.5))
    others = (f"; the others {np.degrees(off[~face]).min():.0f}-"
              f"{np.degrees(off[~face]).max():.0f} deg off one" if not face.all() else "")
    print(f"at rest: {np.count_nonzero(face)} of {len(tests)} tests within 0.5 deg of a whole "
          f"quarter roll (a face: wheels, side, roof), "
          f"{np.count_nonzero(on_it)} of them on the one nearest the farthest angle "
          f"reached{others}; rest_on_face = {np.mean(on_it):.3f}")


if __name__ == "__main__":
    main()
