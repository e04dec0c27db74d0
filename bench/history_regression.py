"""A yardstick that does not use the estimator's model: how well a regression learned from
the physics generator's own rollovers tells θf from the roll so far. No estimator sees it;
it says how much of the roll's end the history of the roll holds for any predictor of its
kind, not only for the rolling shape (`bench/yardsticks.py`).

For each test of a split, at every 0.1 s from 0.2 s after the peak to the true rest, the
features of the motion so far (no rest time, which no estimator knows). ``--kind rate``
(the default) takes the true motion, noise-free, at every engine step: log ω, log v, the
log mean deceleration of the roll rate since the peak and the log slopes of least-squares
lines through it over the last 0.5 s and 1 s, log θ, log ω at the peak, log of the time
since the peak, log v/(ω·r), the surface, (log ω)² and log ω · log mean deceleration.
``--kind video`` takes the quarter-roll video angles the video kind's records hold (frame
times, 30 fps) and the true CG speed: the mean roll rates over the last two quarter rolls,
the fastest a roll still short of the next step can be (a quarter roll over the time since
the last step), the largest quarter-roll rate (the peak), the log mean deceleration from it,
log of the last step's angle, of the time since it and of the time since the peak, the
surface, log v, and the last rate's square and product with the deceleration. The target is
the log of the roll still to come from the angle known (θ; the last step's for video), θf
− θ (moments with under 0.01 rad to come are left out of the fit). A least-squares fit on
the training split's moments (``--train generator``: 2000 further tests of the generator,
`GENERATOR_SEEDS`, apart from every split, so that the fit is not short of examples; about
2 minutes); θf = θ + exp(the fitted value). Printed per split: the share
of tests whose worst |θf error| from half the rest time on is within 10 % (every 0.1 s, as
`bench/yardsticks.py` scores), and the share within 10 % at half-time. The training split's
own numbers are in-sample. Both kinds include the CG speed at every moment, more than six
video positions give, and the rate kind has no noise: the yardstick has more than a
sensor's data.

Run: ``.venv/bin/python bench/history_regression.py [--kind rate|video] [--train
dev|dev+check|generator] [--n N] [--jobs J]``. Nothing here is tuned on what it prints, so the
evaluation split may be run.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import partial

import numpy as np
import numpy.typing as npt
from physics_split import check_n

from ingest.synth.physics_tests import SPLITS, PhysicsTest, physics_test

FloatArray = npt.NDArray[np.float64]
FLOOR = 0.05
"""The smallest roll rate (rad/s), speed (m/s) and deceleration (rad/s²) taken as they are
before their logs: under it, it."""
STEP_S = 0.1
"""The moments' spacing, s."""
WITHIN = 0.1
"""The relative error the criterion allows from half-time on."""
N_FEATURES = 12
"""The features of a moment, for either kind."""
GENERATOR_SEEDS = range(10000, 12000)
"""The tests ``--train generator`` fits on: none is in a split."""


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


def _rate_row(test: PhysicsTest, t: float) -> tuple[list[float], float]:
    """The rate kind's features at time ``t`` (s) and the true roll angle then (rad)."""
    run = test.run
    ts, w, th, v = run.t_s, run.omega_rad_s, run.theta_rad, run.v_m_s
    i_peak, i = (int(np.searchsorted(ts, x)) for x in (test.peak_s, t))
    w_peak = float(w[i_peak])
    w_now = max(float(w[i]), FLOOR)
    mean_decel = max((w_peak - w_now) / (t - test.peak_s), FLOOR)
    recent = []
    for window_s in (0.5, 1.0):
        j = max(int(np.searchsorted(ts, t - window_s)), i_peak)
        slope = _slope(ts[j:i], w[j:i])
        recent.append(slope if np.isfinite(slope) else mean_decel)
    log_w, log_decel = np.log(w_now), np.log(mean_decel)
    speed = max(float(v[i]), FLOOR)
    return [log_w, np.log(speed), log_decel, np.log(recent[0]), np.log(recent[1]),
            np.log(max(float(th[i]), 1e-3)), np.log(w_peak), np.log(t - test.peak_s),
            np.log(speed / (w_now * test.case.r_m)), float(test.case.surface == "dirt"),
            log_w * log_w, log_w * log_decel], float(th[i])


def _video_row(test: PhysicsTest, t: float) -> tuple[list[float], float] | None:
    """The video kind's features at time ``t`` (s) and the last quarter-roll step's angle
    (rad); None before three steps."""
    known = test.video_angles.t_s <= t
    if int(known.sum()) < 3:
        return None
    step_t, step_rad = test.video_angles.t_s[known], test.video_angles.values[known]
    rates = np.maximum(np.diff(step_rad) / np.diff(step_t), FLOOR)
    fastest = int(np.argmax(rates))
    peak_s = 0.5 * (step_t[fastest] + step_t[fastest + 1])
    mean_decel = max((rates[fastest] - rates[-1]) / max(step_t[-1] - peak_s, STEP_S / 2),
                     FLOOR)
    since_step = max(t - step_t[-1], STEP_S / 10)
    log_w, log_decel = np.log(rates[-1]), np.log(mean_decel)
    speed = max(float(np.interp(t, test.run.t_s, test.run.v_m_s)), FLOOR)
    return [log_w, np.log(rates[-2]), np.log((np.pi / 2) / since_step), np.log(rates[fastest]),
            log_decel, np.log(step_rad[-1]), np.log(since_step), np.log(t - test.peak_s),
            float(test.case.surface == "dirt"), np.log(speed), log_w * log_w,
            log_w * log_decel], float(step_rad[-1])


ROWS = {"rate": _rate_row, "video": _video_row}
"""Each kind's features at a moment (the module docstring lists them)."""


def moments(seed: int, kind: str = "rate") -> Moments:
    """The features of test ``seed`` at each moment, as ``kind`` sees its motion (see the
    module docstring)."""
    test = physics_test(seed)
    rows, angles, at = [], [], []
    for t in np.arange(test.peak_s + 0.2, test.run.rest_s, STEP_S):
        row = ROWS[kind](test, float(t))
        if row is not None:
            rows.append(row[0])
            angles.append(row[1])
            at.append(t / test.run.rest_s)
    return Moments(np.array(at), np.array(rows).reshape(len(rows), N_FEATURES), np.array(angles),
                   float(test.run.theta_rad[-1]))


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
    ap.add_argument("--kind", choices=tuple(ROWS), default="rate",
                    help="the motion as the roll-rate kind (true, noise-free) or as the "
                         "quarter-roll video kind sees it (default rate)")
    ap.add_argument("--train", choices=("dev", "dev+check", "generator"), default="dev",
                    help="the split(s) the regression is fitted on, or 'generator': 2000 "
                         "further tests apart from every split (default dev)")
    ap.add_argument("--n", type=int, help="the first N seeds of each split")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = ap.parse_args()
    check_n(ap, args.n)
    names = tuple(SPLITS)
    with ProcessPoolExecutor(args.jobs) as pool:
        splits = {name: list(pool.map(partial(moments, kind=args.kind),
                                            list(SPLITS[name])[: args.n]))
                  for name in names}
        if args.train == "generator":
            splits["generator"] = list(pool.map(partial(moments, kind=args.kind),
                                                GENERATOR_SEEDS, chunksize=20))
    train = args.train.split("+")
    beta = fit([m for name in train for m in splits[name]])
    print(f"a regression of log(θf − θ) on the roll so far as the {args.kind} kind "
          f"sees it, fitted on "
          f"{' and '.join(train)} ({sum(len(splits[n]) for n in train)} tests):")
    for name in names:
        worst, half = within(beta, splits[name])
        note = " (in-sample)" if name in train else ""
        print(f"  {name}{note}, {len(splits[name])} tests: θf within 10 % from half-time "
              f"in {worst:.0%}; at half-time in {half:.0%}")


if __name__ == "__main__":
    main()
