"""How the streaming estimator does against the node issue's criteria: on the 12 records in
bags/ (it reads the generator's truth for the true phase times: an evaluation, not a fit), and
with ``--fresh N`` on N new synthetic tests it was not tuned on (random parameters as in
`ingest.synth.quick`, a 1 kHz roll-rate sensor or, with ``--angles``, quarter-roll video
angles, with ``--digitised``, roll angles read off a graph every 0.1 s, with ``--dead-rate``,
a roll-rate sensor dying before the peak and quarter-roll video angles).

Run: ``.venv/bin/python bench/online_eval.py [[--detect-events] [--leave-one-out] | --fresh N
[--angles | --digitised | --dead-rate] [--positions N] [--seed S]] [--closed-form]``. Prints one
row per test: phase accuracy (samples more than 50 ms from a true phase change), when rolling
is declared relative to the true peak, the prediction errors of df and θf at that moment and the
largest from halfway through the roll on, and how often the 1-σ bands hold the measured values;
for fresh tests a summary.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fit.model import Phase
from fit.online import estimate_record
from ingest.mcap_record import read_record
from ingest.record import TestRecord
from ingest.synth.quick import fresh_tests

BAGS = Path(__file__).resolve().parents[1] / "bags"


@dataclass(frozen=True)
class Row:
    """One test against the criteria (fractions, seconds)."""

    test_id: str
    phase_right: float
    declared_s: float | None  # rolling declared − true peak
    then: tuple[float, float] | None  # |df|, |θf| relative errors when declared
    worst_half: float
    band: tuple[float, float]

    def markdown(self) -> str:
        """The row of the table."""
        declared = "never" if self.declared_s is None else f"{1000 * self.declared_s:+.0f} ms"
        then = "—" if self.then is None else (f"{100 * self.then[0]:.0f} %, "
                                              f"{100 * self.then[1]:.0f} %")
        return (f"| {self.test_id} | {100 * self.phase_right:.1f} % | {declared} | {then} | "
                f"{100 * self.worst_half:.0f} % | {100 * self.band[0]:.0f} %, "
                f"{100 * self.band[1]:.0f} % |")


def evaluate(rec: TestRecord, t1: float, t2: float, tf: float, detect: bool = False,
             leave_out: bool = False, full_model: bool = True) -> Row:
    """Run the estimator over ``rec`` and score it; t1, t2, tf: the true first contact, end of
    sliding and rest, s from roll initiation. ``detect``: the estimator is not told the
    record's roll initiation, first contact and trip speed (as the node, unless given them).
    ``leave_out``: the priors from the other Table 3 tests (the record made from one).
    ``full_model``: False for the closed form only (`OnlineConfig.full_model`)."""
    assert rec.roll_initiation is not None
    assert rec.rest_distance_m is not None and rec.total_roll_rad is not None
    t0 = rec.roll_initiation.t_s
    ests = estimate_record(rec, use_given_events=not detect,
                           prior_leave_out=(rec.test_id,) if leave_out else (),
                           full_model=full_model)
    t = np.array([e.t_s - t0 for e in ests])
    phase = np.array([int(e.phase) for e in ests])
    true_phase = np.select([t < 0, t < t1, t < t2, t < tf], [0, 1, 2, 3], 4)
    far = np.min(np.abs(t[:, None] - np.array([0, t1, t2, tf])[None, :]), axis=1) > 0.05
    acc = float(np.mean(phase[far] == true_phase[far]))
    df, thf = rec.rest_distance_m, rec.total_roll_rad
    at = next((e for e in ests if e.phase >= Phase.ROLLING), None)
    half = [e for e, te in zip(ests, t, strict=True) if te >= 0.5 * tf]
    post = [e for e, te in zip(ests, t, strict=True) if te >= 0 and np.isfinite(e.df_m)]
    worst = max(max(abs(e.df_m / df - 1), abs(e.thetaf_rad / thf - 1)) for e in half)
    band_d = float(np.mean([abs(e.df_m - df) <= e.df_sd_m for e in post]))
    band_t = float(np.mean([abs(e.thetaf_rad - thf) <= e.thetaf_sd_rad for e in post]))
    return Row(rec.test_id, acc, None if at is None else at.t_s - t0 - t2,
               None if at is None else (abs(at.df_m / df - 1), abs(at.thetaf_rad / thf - 1)),
               worst, (band_d, band_t))


HEADER = ("| test | phase right | rolling declared − true peak | df, θf error then | worst "
          "error from half-time | 1-σ band holds df, θf |\n|---|---|---|---|---|---|")


def bags(detect: bool, leave_out: bool, full_model: bool = True) -> None:
    """Evaluate every record in bags/."""
    print(HEADER)
    for path in sorted(BAGS.glob("*.mcap")):
        rec = read_record(path)
        truth = json.loads((BAGS / "truth" / f"{rec.test_id}.json").read_text())["model"]
        print(evaluate(rec, truth["t1_s"], truth["t2_s"], truth["tf_s"], detect,
                       leave_out, full_model).markdown())


def fresh(n: int, seed: int, rotation: str, positions: int = 0,
          full_model: bool = True) -> None:
    """Evaluate n new synthetic tests (with ``positions`` video positions) and summarise."""
    rows = []
    print(HEADER)
    for sol, rec in fresh_tests(seed, n, rotation=rotation, positions=positions):
        row = evaluate(rec, float(sol.t1_s), float(sol.t2_s), float(sol.tf_s),
                       full_model=full_model)
        rows.append(row)
        print(row.markdown())
    lag = np.array([np.inf if r.declared_s is None else r.declared_s for r in rows])
    print(f"\n{n} fresh tests ({rotation}, {positions} positions, seed {seed}): rolling "
          f"declared within 150 ms of the true peak in {np.mean(np.abs(lag) <= 0.15):.0%}, "
          f"early by more than 150 ms in "
          f"{np.mean(lag < -0.15):.0%}, never in {np.mean(~np.isfinite(lag)):.0%}; median "
          f"lag {1000 * np.median(lag[np.isfinite(lag)]):+.0f} ms; phase right ≥ 95 % in "
          f"{np.mean([r.phase_right >= 0.95 for r in rows]):.0%}; df and θf within 25 % when "
          f"declared in {np.mean([r.then is not None and max(r.then) <= 0.25 for r in rows]):.0%}"
          f"; worst error from half-time "
          f"≤ 10 % in {np.mean([r.worst_half <= 0.10 for r in rows]):.0%}; both bands ≥ 60 % in "
          f"{np.mean([min(r.band) >= 0.6 for r in rows]):.0%}")


def main() -> None:
    """Parse the arguments and evaluate."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fresh", type=int, default=0, help="N new synthetic tests instead")
    ap.add_argument("--seed", type=int, default=7)
    rotation = ap.add_mutually_exclusive_group()
    rotation.add_argument("--angles", action="store_true", help="fresh tests with video angles")
    rotation.add_argument("--digitised", action="store_true",
                          help="fresh tests with roll angles digitised every 0.1 s")
    rotation.add_argument("--dead-rate", action="store_true",
                          help="fresh tests with a roll-rate sensor that dies between first "
                               "contact and the peak, and video angles")
    ap.add_argument("--positions", type=int, default=0, metavar="N",
                    help="fresh tests with N video positions (0.3 m of error; default none)")
    ap.add_argument("--detect-events", action="store_true",
                    help="bags/: do not tell the estimator the trip, contact and speed")
    ap.add_argument("--leave-one-out", action="store_true",
                    help="bags/: priors from the other 11 Table 3 tests, not the one the "
                         "record was made from")
    ap.add_argument("--closed-form", action="store_true",
                    help="from roll angles alone, the closed form only, not the full model's "
                         "posterior (OnlineConfig(full_model=False))")
    args = ap.parse_args()
    if args.fresh:
        fresh(args.fresh, args.seed,
              "digitised" if args.digitised else "angles" if args.angles
              else "dead-rate" if args.dead_rate else "rate",
              args.positions, not args.closed_form)
    else:
        bags(args.detect_events, args.leave_one_out, not args.closed_form)


if __name__ == "__main__":
    main()
