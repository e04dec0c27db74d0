"""A yardstick for the streaming estimator: how close to the record's measured θf and df the
full model can get from the roll angles and positions seen so far.

The Table 3 priors of f_s, h1/r and h2/r (as the estimator draws them) are run through the full
model (`fit.model`) with the record's given trip speed, roll rate and angle and first contact;
each draw is weighted by the likelihood of the roll angles (``--angle-sd-deg``, default 3°) and
positions (``--position-sd-m``, default 0.3 m, the estimator's) since roll initiation. This is
importance sampling of the posterior. It is not an online estimator: the effective sample size
(ESS) falls to tens out of 200,000 draws, so its SDs are not calibrated, and only the means are
scored. The score is the worst error from half-time (tf/2) on, at tf/2 and at each new angle or
position after it. That is the node issue's criterion for records of roll angles (the bags O5,
O6, T6 and AN; a roll-rate record is not handled here).

Run: ``.venv/bin/python bench/full_model_posterior.py [TEST ...] [--draws N]`` or
``... --fresh N [--angles] --positions N --seed S`` (fresh tests as in
``bench/online_eval.py``, digitised angles unless ``--angles``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import numpy.typing as npt

from fit.fitter import take_solution
from fit.model import RolloverParams, Solution, history, solve
from fit.paper import first_surface, published_tests
from fit.speed import Priors
from fit.units import deg_to_rad
from ingest.mcap_record import read_record
from ingest.record import TestRecord
from ingest.synth.quick import fresh_tests

BAGS = Path(__file__).resolve().parents[1] / "bags"
FloatArray = npt.NDArray[np.float64]


def posterior_draws(rec: TestRecord, n: int, seed: int = 0) -> Solution:
    """The valid prior draws through the full model, for the record's given trip state.

    Raises:
        ValueError: the record lacks its vehicle, roll initiation or first contact.
    """
    ri = rec.roll_initiation
    if (rec.vehicle is None or ri is None or ri.speed_m_s is None or ri.roll_rate_rad_s is None
            or ri.roll_angle_rad is None or rec.first_contact_s is None):
        raise ValueError(f"{rec.test_id}: needs its vehicle, trip state and first contact")
    surface = first_surface(rec.surface or "pavement")
    priors = Priors.from_tests(list(published_tests()),
                               surface if surface in ("pavement", "dirt") else "pavement")
    rng = np.random.default_rng(seed)
    r = rec.vehicle.r_m
    params = RolloverParams(
        r_m=r, k_m=rec.vehicle.k_m, v0_m_s=ri.speed_m_s, omega0_rad_s=abs(ri.roll_rate_rad_s),
        theta0_rad=abs(ri.roll_angle_rad), t1_s=rec.first_contact_s - ri.t_s,
        f_s=priors.f_s.draw(rng, n), h1_m=priors.h1_over_r.draw(rng, n) * r,
        h2_m=priors.h2_over_r.draw(rng, n) * r)
    sol = solve(params, invalid="mask")
    return take_solution(sol, np.flatnonzero(sol.valid))


def worst_from_half_time(rec: TestRecord, tf_s: float, angle_sd_rad: float,
                         position_sd_m: float, draws: int) -> tuple[float, float, float]:
    """The worst relative error of the posterior means of θf and df from tf/2 on (data up to
    each time), and the ESS at tf/2 (times from roll initiation)."""
    assert rec.roll_initiation is not None and rec.roll_angle is not None
    assert rec.total_roll_rad is not None and rec.rest_distance_m is not None
    t0 = rec.roll_initiation.t_s
    sol = posterior_draws(rec, draws)
    ang, pos = rec.roll_angle, rec.distance
    t_a = ang.t_s - t0
    keep = t_a >= 0
    t_a = t_a[keep]
    z_a = (history(sol, t_a).theta_rad - ang.values[keep] * (rec.roll_direction or 1)) \
        / angle_sd_rad
    t_p, z_p = np.zeros(0), np.zeros((sol.shape[0], 0))
    if pos is not None:
        t_p = pos.t_s - t0
        z_p = (history(sol, t_p[t_p >= 0]).d_m - pos.values[t_p >= 0]) / position_sd_m
        t_p = t_p[t_p >= 0]
    times = np.concatenate([[tf_s / 2], np.unique(np.concatenate([t_a, t_p]))])
    times = times[times >= tf_s / 2]
    worst = [0.0, 0.0]
    ess_half = float("nan")
    for i, t in enumerate(times):
        ll = (-0.5 * np.sum(z_a[:, t_a <= t] ** 2, axis=1)
              - 0.5 * np.sum(z_p[:, t_p <= t] ** 2, axis=1))
        w = np.exp(ll - ll.max())
        w /= w.sum()
        if i == 0:
            ess_half = float(1.0 / np.sum(w**2))
        for j, (x, measured) in enumerate(((sol.thetaf_rad, rec.total_roll_rad),
                                           (sol.df_m, rec.rest_distance_m))):
            worst[j] = max(worst[j], abs(float(np.sum(w * x)) / measured - 1))
    return worst[0], worst[1], ess_half


def main() -> None:
    """Score the bags named (default: those with roll angles and no roll rate) or fresh tests."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tests", nargs="*", default=["O5", "O6", "T6", "AN"])
    ap.add_argument("--draws", type=int, default=200_000)
    ap.add_argument("--angle-sd-deg", type=float, default=3.0)
    ap.add_argument("--position-sd-m", type=float, default=0.3)
    ap.add_argument("--fresh", type=int, default=0, metavar="N")
    ap.add_argument("--angles", action="store_true", help="fresh: quarter-roll video angles")
    ap.add_argument("--positions", type=int, default=6, metavar="N")
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    sd = deg_to_rad(args.angle_sd_deg)
    print(f"angle SD {args.angle_sd_deg}°, position SD {args.position_sd_m} m, "
          f"{args.draws} prior draws")
    print("| test | worst θf error from tf/2 | worst df error | ESS at tf/2 |\n|---|---|---|---|")
    if args.fresh:
        worst = []
        for sol, rec in fresh_tests(args.seed, args.fresh,
                                    rotation="angles" if args.angles else "digitised",
                                    positions=args.positions):
            w_th, w_d, ess = worst_from_half_time(rec, float(sol.tf_s), sd,
                                                  args.position_sd_m, args.draws)
            worst.append(max(w_th, w_d))
            print(f"| {rec.test_id} | {100 * w_th:.1f} % | {100 * w_d:.1f} % | {ess:.0f} |")
        print(f"\nwithin 10 % from half-time: {np.mean(np.array(worst) <= 0.10):.0%} of "
              f"{args.fresh}")
        return
    for test_id in args.tests:
        rec = read_record(BAGS / f"{test_id}.mcap")
        if rec.roll_angle is None:
            raise SystemExit(f"{test_id}: no roll angles (this yardstick reads angles only)")
        tf = json.loads((BAGS / "truth" / f"{test_id}.json").read_text())["model"]["tf_s"]
        w_th, w_d, ess = worst_from_half_time(rec, tf, sd, args.position_sd_m, args.draws)
        print(f"| {test_id} | {100 * w_th:.1f} % | {100 * w_d:.1f} % | {ess:.0f} |")


if __name__ == "__main__":
    main()
