"""The rolling phase's shape q on the physics development split: the prior of
`fit.online.Tuning.shape_median` and `shape_sd_log`.

For each test, the true roll rate (the engine's, every step, no noise) from the peak to
rest is fitted in hindsight by least squares with ω2·(1 − τ/T)^q (τ from the peak;
`fit.online.trajectory`): q = 1 is the paper's constant deceleration, q = ½ a kinetic
energy that falls linearly in time. The prior is the fitted q's median and the SD of log q
(half the distance between its 16th and 84th percentiles). The evaluation split is never
used here; ``--check`` fits the check split instead, to see whether the prior holds there.

Run: ``.venv/bin/python bench/rolling_shape.py [--check] [--n N]``.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import curve_fit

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


def fitted_shape(seed: int) -> float:
    """The q of the least-squares power law through one test's true roll rate from the peak
    to rest (`fitted_law`)."""
    return fitted_law(physics_test(seed))[2]


def main() -> None:
    """Fit every test of the split and print the prior."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="the check split instead")
    ap.add_argument("--n", type=int, help="the first N seeds")
    args = ap.parse_args()
    seeds = list(CHECK_SEEDS if args.check else DEV_SEEDS)[: args.n]
    q = np.array([fitted_shape(s) for s in seeds])
    lo, mid, hi = np.percentile(np.log(q), [16, 50, 84])
    print(f"{'check' if args.check else 'development'} split, {len(q)} tests "
          f"(seeds {seeds[0]}-{seeds[-1]}): fitted q from {q.min():.2f} to {q.max():.2f}, "
          f"10-90 % {np.percentile(q, 10):.2f}-{np.percentile(q, 90):.2f}, "
          f"{np.mean(q >= 1):.0%} at least 1 (the paper's)")
    print(f"prior: shape_median = {np.exp(mid):.2f}, shape_sd_log = {(hi - lo) / 2:.2f}")


if __name__ == "__main__":
    main()
