"""A yardstick that does not use the estimator's model: how well a regression learned from
the physics generator's own rollovers tells θf from the roll so far. No estimator sees it;
it says how much of the roll's end the history of the roll holds for any predictor of its
kind, not only for the rolling shape (`bench/yardsticks.py`).

For each test of a split, at every 0.1 s from 0.2 s after the peak to the true rest, the
features of the true motion so far (noise-free, every engine step; no rest time, which no
estimator knows): log ω, log v, the log mean deceleration of the roll rate since the peak
and the log slopes of least-squares lines through it over the last 0.5 s and 1 s, log θ,
log ω at the peak, log of the time since the peak, log v/(ω·r), the surface, (log ω)² and
log ω · log mean deceleration. The target is the log of the roll still to come, θf − θ
(moments with under 0.01 rad to come are left out of the fit). A least-squares fit on the
training split's moments; θf = θ + exp(the fitted value). Printed per split: the share of
tests whose worst |θf error| from half the rest time on is within 10 % (every 0.1 s, as
`bench/yardsticks.py` scores), and the share within 10 % at half-time. The training split's
own numbers are in-sample. The features include the CG speed at every moment, more than six
video positions give: the yardstick has more than a sensor's data, and no noise.

Run: ``.venv/bin/python bench/history_regression.py [--train dev|dev+check] [--n N]
[--jobs J]``. Nothing here is tuned on what it prints, so the evaluation split may be run.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from physics_split import check_n

from ingest.synth.physics_tests import SPLITS, physics_test

FloatArray = npt.NDArray[np.float64]
FLOOR = 0.05
"""The smallest roll rate (rad/s), speed (m/s) and deceleration (rad/s²) taken as they are
before their logs: under it, it."""
STEP_S = 0.1
"""The moments' spacing, s."""
WITHIN = 0.1
"""The relative error the criterion allows from half-time on."""
N_FEATURES = 12
"""The features of a moment (the module docstring lists them)."""


@dataclass(frozen=True)
class Moments:
    """One test's moments: their times over the true rest time, features (rows), the true
    roll angle then (rad), and the test's θf (rad)."""

    at: FloatArray
    features: FloatArray
    theta_rad: FloatArray
    thetaf_rad: float


def _slope(t: FloatArray, w: FloatArray) -> float:
    """The deceleration (rad/s², at least `FLOOR`) of a least-squares line through ``w``."""
    return max(-float(np.polyfit(t, w, 1)[0]), FLOOR) if t.size >= 5 else float("nan")


def moments(seed: int) -> Moments:
    """The features of test ``seed``'s true motion at each moment (see the module
    docstring)."""
    test = physics_test(seed)
    run = test.run
    ts, w, th, v = run.t_s, run.omega_rad_s, run.theta_rad, run.v_m_s
    i_peak = int(np.searchsorted(ts, test.peak_s))
    w_peak = float(w[i_peak])
    dirt = float(test.case.surface == "dirt")
    rows, angles, at = [], [], []
    for t in np.arange(test.peak_s + 0.2, run.rest_s, STEP_S):
        i = int(np.searchsorted(ts, t))
        w_now = max(float(w[i]), FLOOR)
        mean_decel = max((w_peak - w_now) / (t - test.peak_s), FLOOR)
        recent = []
        for window_s in (0.5, 1.0):
            j = max(int(np.searchsorted(ts, t - window_s)), i_peak)
            slope = _slope(ts[j:i], w[j:i])
            recent.append(slope if np.isfinite(slope) else mean_decel)
        log_w, log_decel = np.log(w_now), np.log(mean_decel)
        rows.append([log_w, np.log(max(float(v[i]), FLOOR)), log_decel, np.log(recent[0]),
                     np.log(recent[1]), np.log(max(float(th[i]), 1e-3)), np.log(w_peak),
                     np.log(t - test.peak_s),
                     np.log(max(float(v[i]), FLOOR) / (w_now * test.case.r_m)), dirt,
                     log_w * log_w, log_w * log_decel])
        angles.append(float(th[i]))
        at.append(t / run.rest_s)
    return Moments(np.array(at), np.array(rows).reshape(len(rows), N_FEATURES), np.array(angles),
                   float(th[-1]))


def design(features: FloatArray) -> FloatArray:
    """The regression's columns: a constant and the features."""
    return np.column_stack([np.ones(features.shape[0]), features])


def fit(tests: list[Moments]) -> FloatArray:
    """The least-squares coefficients of log(θf − θ) on the features, over every moment of
    ``tests`` with at least 0.01 rad still to come."""
    x = np.vstack([design(m.features) for m in tests])
    left = np.concatenate([m.thetaf_rad - m.theta_rad for m in tests])
    keep = left >= 0.01
    beta, *_ = np.linalg.lstsq(x[keep], np.log(left[keep]), rcond=None)
    return np.asarray(beta)


def within(beta: FloatArray, tests: list[Moments]) -> tuple[float, float]:
    """The shares of ``tests`` whose worst |θf error| from half-time on, and whose error at
    half-time, are within `WITHIN`."""
    worst, half = [], []
    for m in tests:
        error = np.abs((m.theta_rad + np.exp(design(m.features) @ beta)) / m.thetaf_rad - 1)
        scored = m.at >= 0.5
        if not scored.any():
            continue
        worst.append(float(error[scored].max()) <= WITHIN)
        half.append(float(error[int(np.argmax(scored))]) <= WITHIN)
    return float(np.mean(worst)), float(np.mean(half))


def main() -> None:
    """Fit on the training split(s) and print each split's shares."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--train", choices=("dev", "dev+check"), default="dev",
                    help="the split(s) the regression is fitted on (default dev)")
    ap.add_argument("--n", type=int, help="the first N seeds of each split")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = ap.parse_args()
    check_n(ap, args.n)
    names = tuple(SPLITS)
    with ProcessPoolExecutor(args.jobs) as pool:
        splits = {name: list(pool.map(moments, list(SPLITS[name])[: args.n]))
                  for name in names}
    train = args.train.split("+")
    beta = fit([m for name in train for m in splits[name]])
    print(f"a regression of log(θf − θ) on the noise-free roll so far, fitted on "
          f"{' and '.join(train)} ({sum(len(splits[n]) for n in train)} tests):")
    for name in names:
        worst, half = within(beta, splits[name])
        note = " (in-sample)" if name in train else ""
        print(f"  {name}{note}, {len(splits[name])} tests: θf within 10 % from half-time "
              f"in {worst:.0%}; at half-time in {half:.0%}")


if __name__ == "__main__":
    main()
