"""The streaming estimator against the truth: the rigid-body physics tests (an independent
source: not made from the model the estimator assumes) and the 12 records in bags/.

Run: ``.venv/bin/python bench/online_eval.py --physics eval`` (the evaluation split, the
numbers we report), ``--physics dev`` (the development split, to calibrate on), ``--physics
check`` (seeds a development choice was not made on, to check it), ``--bags`` (the 12 bags: it
reads the generator's truth for the true phase times), ``--kind`` to take one input kind (or a
failing sensor's: ``clipped``, ``dead``, ``clipped-only``), ``--n`` to take the first N seeds
of a split, ``--detect-events`` not to tell the estimator the trip and first contact,
``--rolling-shape paper`` to give the estimator the paper's constant deceleration (the bags'
own) instead of the physics bodies' shape prior, ``--set NAME=V`` to change a
`fit.online.Tuning` field, ``--jobs`` worker processes, ``--figure PNG`` to draw the bands'
coverage and the errors over the roll (`figure`).

Prints a row per test and a summary per input kind against the criteria: the worst error of df
and θf from half-time, how often the 1-σ and 2-σ bands hold the final values, the root mean
square of the standardised errors before rest (1 where the bands are as wide as the errors;
`fit.online.Tuning.band_scale`), θf at rest, when rest is declared against the true rest,
estimates whose θf is 2 SDs below the angle measured by then, the speed against real time, θf's
signed error at half-time against the yardstick line's, the yardsticks: what a line
(`yardsticks.yardstick`) and the rolling shape (`yardsticks.shape_yardstick`) fitted to the
true roll rate so far can say, and how the bands hold by stretch of the roll
(`stage_calibration`).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from yardsticks import line_thetaf, shape_yardstick, yardstick

from fit.model.units import rad_to_rolls
from fit.online import ROLLING_SHAPES, UPDATE_S, Estimate, OnlineEstimator, Tuning, rolling_shape
from fit.online.score import Score, score
from ingest.events import measured_roll_angle
from ingest.mcap_record import read_record
from ingest.record import TestRecord
from ingest.replay import run_record
from ingest.synth.physics_tests import (
    FAULT_KINDS,
    KINDS,
    LIVE_AT_REST,
    SPLITS,
    physics_record,
    physics_test,
)
from rollover_ros.commands.arg_types import update_interval_s

BAGS = Path(__file__).resolve().parents[1] / "bags"
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Result:
    """One test's score and run time."""

    test_id: str
    kind: str
    score: Score
    thetaf_rad: float
    real_time: float
    yardstick: float
    hindsight: float
    half_bias: float
    """θf's relative error (signed) at half the rest time."""
    line_half_bias: float
    """The same of the line through the true roll rate since the peak (`line_thetaf`)."""
    shape_yardstick: float
    """`shape_yardstick`: the power law at the prior's q fitted to the roll so far."""
    shape_hindsight: float
    """The same with the law fitted in hindsight, q free."""
    log_evidence: float
    """The estimator's log marginal likelihood of the record's data, nats."""
    trace: FloatArray
    """At each of `TRACE_AT` (times over the true rest time): θf's and df's errors over
    their SDs, and their relative errors (4 rows)."""
    skipped: int
    """Samples the estimator's screen skipped (`fit.online.Counters.total`)."""
    runs_taken: int
    """Runs of refused samples it took after all (`Counters.resync`)."""

    def row(self) -> str:
        """A table row."""
        s = self.score
        rest = ("never" if s.rest_declared_s is None else f"{s.rest_declared_s:+.2f} s")
        return (f"| {self.test_id} | {100 * s.worst_half_df:.0f} % | "
                f"{100 * s.worst_half_thetaf:.0f} % | {100 * s.band1_df:.0f} %, "
                f"{100 * s.band1_thetaf:.0f} % | {100 * s.band2_df:.0f} %, "
                f"{100 * s.band2_thetaf:.0f} % | {rad_to_rolls(s.rest_thetaf_rad):.3f} | {rest} "
                f"| {s.below_measured} | {self.skipped} ({self.runs_taken}) "
                f"| {self.real_time:.0f}× |")


HEADER = ("| test | worst df error from half-time | worst θf error | 1-σ band holds df, θf | "
          "2-σ band holds | θf error at rest, rolls | rest declared − true | θf 2 σ below "
          "angle reached | samples skipped (runs taken) | speed |\n"
          "|---|---|---|---|---|---|---|---|---|---|")


def physics_one(seed: int, kind: str, tuning: Tuning | None = None,
                estimator_seed: int = 0, detect: bool = False,
                update_s: float = UPDATE_S) -> Result:
    """Run and score one physics test of one input kind (with the default tuning, or
    ``tuning``; the estimator's particles drawn with ``estimator_seed``; ``detect``: not
    told the trip, first contact and trip state, which it then finds itself; an estimate
    every ``update_s``)."""
    test = physics_test(seed)
    rec = physics_record(test, kind)
    start = time.perf_counter()
    est = run_record(rec, tuning=tuning, seed=estimator_seed, use_given_events=not detect,
                     update_s=update_s)
    elapsed = time.perf_counter() - start
    span = est.estimates[-1].t_s - est.estimates[0].t_s
    run = test.run
    s = score(est.estimates, 0.0, float(run.d_m[-1]), float(run.theta_rad[-1]), run.rest_s,
              measured_roll_angle(rec), angle_sd_rad=angle_error(rec, est))
    thf = float(run.theta_rad[-1])
    half = 0.5 * run.rest_s
    at_half = min(est.estimates, key=lambda e: abs(e.t_s - half))
    line = line_thetaf(test, half)
    return Result(rec.test_id, kind, s, thf, span / elapsed,
                  yardstick(test), yardstick(test, hindsight=True), at_half.thetaf_rad / thf - 1,
                  float("nan") if line is None else line / thf - 1,
                  shape_yardstick(test, (tuning or Tuning()).shape_median),
                  shape_yardstick(test, None, hindsight=True), est.log_evidence,
                  _trace(est.estimates, run.rest_s, thf, float(run.d_m[-1])),
                  est.counters.total(), est.counters.resync)


TRACE_AT = np.linspace(0.02, 1.2, 60)
"""The times of `Result.trace`, as fractions of the true rest time."""


def _trace(estimates: list[Estimate], rest_s: float, thf: float, df: float) -> FloatArray:
    t = np.array([e.t_s for e in estimates])
    picked = [estimates[int(np.argmin(np.abs(t - f * rest_s)))] for f in TRACE_AT]
    return np.array([[(e.thetaf_rad - thf) / e.thetaf_sd_rad for e in picked],
                     [(e.df_m - df) / e.df_sd_m for e in picked],
                     [e.thetaf_rad / thf - 1 for e in picked],
                     [e.df_m / df - 1 for e in picked]])


def angle_error(rec: TestRecord, est: OnlineEstimator) -> float:
    """The error of the roll angle measured in ``rec`` (`ingest.events.measured_roll_angle`),
    rad: the reading error ``est`` took for its roll angles, or 0 for an integrated roll
    rate."""
    return 0.0 if rec.roll_rate is not None else est.cfg.angle_error_rad


def summary(kind: str, results: list[Result]) -> str:
    """The criteria over the tests of one input kind."""
    s = [r.score for r in results]
    n = len(s)
    worst = np.mean([x.worst_half <= 0.10 for x in s])
    b1 = np.array([[x.band1_df, x.band1_thetaf] for x in s])
    b2 = np.array([[x.band2_df, x.band2_thetaf] for x in s])
    rms = np.sqrt(np.nanmean([[x.z2_df, x.z2_thetaf] for x in s], axis=0))
    rest_err = np.array([x.rest_thetaf_rad for x in s])
    thf = np.array([r.thetaf_rad for r in results])
    live = kind in LIVE_AT_REST
    limit = 0.01 * thf if live else np.full(n, np.pi / 2)
    at_rest = np.mean(np.nan_to_num(rest_err, nan=np.inf) <= limit)
    early = np.mean([x.rest_declared_s is not None and x.rest_declared_s < -0.2 for x in s])
    never = np.mean([x.rest_declared_s is None for x in s])
    below = sum(x.below_measured for x in s)
    skipped = [r for r in results if r.skipped]
    speed = np.median([r.real_time for r in results])
    rest_rule = "1 % of the total" if live else "a quarter roll"
    thetaf_only = np.mean([x.worst_half_thetaf <= 0.10 for x in s])
    line = np.mean([r.yardstick <= 0.10 for r in results])
    shape = np.mean([r.shape_yardstick <= 0.10 for r in results])
    shape_known = np.mean([r.shape_hindsight <= 0.10 for r in results])
    known = np.mean([r.hindsight <= 0.10 for r in results])
    bias = np.median([r.half_bias for r in results])
    line_bias = np.nanmedian([r.line_half_bias for r in results])
    stages = "; ".join(f"{lo:.0%}–{hi:.0%}: {a:.0%}, {b:.0%} and {c:.1%}, {d:.1%}"
                       for lo, hi, (a, b, c, d) in stage_calibration(results))
    return (f"**{kind}** ({n} tests): worst error of df and θf from half-time ≤ 10 % in "
            f"{worst:.0%} (θf alone {thetaf_only:.0%}); 1-σ bands hold (median) df "
            f"{np.median(b1[:, 0]):.0%}, θf {np.median(b1[:, 1]):.0%} (lowest "
            f"{b1[:, 0].min():.0%}, {b1[:, 1].min():.0%}); "
            f"2-σ (median) {np.median(b2[:, 0]):.0%}, {np.median(b2[:, 1]):.0%}; the root "
            f"mean square of the standardised errors before the true rest df {rms[0]:.2f}, θf "
            f"{rms[1]:.2f}; θf at rest "
            f"within {rest_rule} in {at_rest:.0%}; rest declared more than 0.2 s before the "
            f"true rest in {early:.0%}, not before the data end in {never:.0%}; estimates with "
            f"θf 2 σ below the angle measured: {below}; samples skipped by the screen: "
            f"{sum(r.skipped for r in skipped)}, in {len(skipped)} of {n} tests (runs of "
            f"refused samples taken after all: {sum(r.runs_taken for r in skipped)}); speed "
            f"(median) {speed:.0f}× real time. "
            f"Yardstick: a line through the true roll rate since the peak puts θf within 10 % "
            f"from half-time in {line:.0%}; the line through the whole roll, in hindsight, in "
            f"{known:.0%}; the rolling shape at the prior's q fitted to the true roll rate so "
            f"far, in {shape:.0%} (fitted in hindsight, q free: {shape_known:.0%}). At "
            f"half-time θf is off by {bias:+.0%} (median; the line "
            f"since the peak: {line_bias:+.0%}). Estimates whose df, θf error is within 1 SD, "
            f"and beyond 3 SDs, by time over the true rest time: {stages}")


STAGES = ((0.1, 0.5), (0.5, 0.8), (0.8, 1.0), (1.0, 1.2))
"""Stretches of the roll, as fractions of the true rest time (`stage_calibration`)."""


def stage_calibration(results: list[Result]
                      ) -> list[tuple[float, float, tuple[float, float, float, float]]]:
    """For each of `STAGES`, over the tests' traced estimates in it (`Result.trace`): the
    share whose df error and whose θf error are within 1 SD, and beyond 3 SDs."""
    out = []
    for lo, hi in STAGES:
        at = (lo <= TRACE_AT) & (hi > TRACE_AT)
        z_df = np.abs(np.concatenate([r.trace[1, at] for r in results]))
        z_th = np.abs(np.concatenate([r.trace[0, at] for r in results]))
        out.append((lo, hi, (float(np.mean(z_df <= 1)), float(np.mean(z_th <= 1)),
                             float(np.mean(z_df > 3)), float(np.mean(z_th > 3)))))
    return out


def figure(results: list[Result], kinds: tuple[str, ...], title: str, path: Path) -> None:
    """Per input kind, over the time since roll initiation (as a fraction of the true rest
    time): the share of tests whose 1-σ and 2-σ bands hold the final θf and df, and the median
    and 90th percentile of their relative errors. PNG at ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4.2 * len(kinds), 6.4), layout="constrained")
    axes = fig.subplots(2, len(kinds), squeeze=False, sharex=True)
    for col, kind in enumerate(kinds):
        tr = np.array([r.trace for r in results if r.kind == kind])
        top, bottom = axes[0, col], axes[1, col]
        top.axhspan(55, 85, color="0.9", label="1-σ target 55–85 %")
        for row, name, colour in ((0, "θf", "C0"), (1, "df", "C1")):
            z = np.abs(tr[:, row, :])
            top.plot(TRACE_AT, 100 * np.mean(z <= 1, axis=0), color=colour, label=f"{name} 1 σ")
            top.plot(TRACE_AT, 100 * np.mean(z <= 2, axis=0), color=colour, ls="--",
                     label=f"{name} 2 σ")
            err = 100 * np.abs(tr[:, row + 2, :])
            bottom.plot(TRACE_AT, np.median(err, axis=0), color=colour,
                        label=f"{name} median")
            bottom.plot(TRACE_AT, np.percentile(err, 90, axis=0), color=colour, ls=":",
                        label=f"{name} 90th percentile")
        bottom.axhline(10, color="0.5", lw=0.8)
        top.set(title=f"{kind} ({tr.shape[0]} tests)", ylim=(0, 102),
                ylabel="tests whose band holds the final value, %")
        bottom.set(ylim=(0, 60), xlabel="time since roll initiation / true rest time",
                   ylabel="|error| of the prediction, %")
        for ax in (top, bottom):
            ax.axvline(0.5, color="0.5", lw=0.8)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    axes[1, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(title)
    fig.savefig(path, dpi=90)


def physics(split: str, kinds: tuple[str, ...], n: int | None, jobs: int,
            figure_path: Path | None = None, estimator_seed: int = 0,
            shape: str = ROLLING_SHAPES[0], changed: dict[str, Any] | None = None,
            detect: bool = False, update_s: float = UPDATE_S) -> None:
    """Evaluate one split of the physics tests (and draw `figure` at ``figure_path``), the
    estimator's particles drawn with ``estimator_seed``, the rolling shape's prior
    ``shape``, the `Tuning` fields in ``changed`` set, the events found by the estimator
    where ``detect``, an estimate every ``update_s``."""
    seeds = list(SPLITS[split])[:n]
    jobs_list = [(seed, kind) for kind in kinds for seed in seeds]
    tuning = replace(rolling_shape(shape), **(changed or {}))
    with ProcessPoolExecutor(jobs) as pool:
        results = list(pool.map(physics_one, *zip(*jobs_list, strict=True),
                                [tuning] * len(jobs_list),
                                [estimator_seed] * len(jobs_list),
                                [detect] * len(jobs_list),
                                [update_s] * len(jobs_list)))
    for kind in kinds:
        mine = [r for r in results if r.kind == kind]
        print(f"\n{kind}, {split} split (seeds {seeds[0]}–{seeds[-1]}):\n\n{HEADER}")
        print("\n".join(r.row() for r in mine))
    print()
    for kind in kinds:
        print(summary(kind, [r for r in results if r.kind == kind]) + "\n")
    if figure_path is not None:
        figure(results, kinds, f"Streaming estimator on the physics {split} split (seeds "
               f"{seeds[0]}–{seeds[-1]}), SYNTHETIC", figure_path)
        print(f"figure: {figure_path}")


BAG_HEADER = ("| test | phase right | wrong (true → published) | rolling declared − true "
              "peak | df, θf error then | worst error from half-time | 1-σ band holds df, "
              "θf | θf 2 σ below angle reached |\n|---|---|---|---|---|---|---|---|")


def bag_one(path: Path, detect: bool, tuning: Tuning, update_s: float = UPDATE_S) -> str:
    """Run and score one bag with ``tuning``, an estimate every ``update_s``."""
    rec = read_record(path)
    truth = json.loads((BAGS / "truth" / f"{rec.test_id}.json").read_text())["model"]
    assert rec.roll_initiation is not None
    assert rec.rest_distance_m is not None and rec.total_roll_rad is not None
    t0 = rec.roll_initiation.t_s
    est = run_record(rec, use_given_events=not detect, tuning=tuning, update_s=update_s)
    times = (truth["t1_s"], truth["t2_s"], truth["tf_s"])
    s = score(est.estimates, t0, rec.rest_distance_m, rec.total_roll_rad, truth["tf_s"],
              measured_roll_angle(rec), times, truth["t2_s"], angle_error(rec, est))
    declared = ("never" if s.rolling_declared_s is None
                else f"{1000 * s.rolling_declared_s:+.0f} ms")
    wrong = ", ".join(f"{a.name.lower()} → {b.name.lower()} {100 * share:.1f} %"
                      for a, b, share in s.phase_wrong) or "none"
    return (f"| {rec.test_id} | {100 * s.phase_right:.1f} % | {wrong} | {declared} | "
            f"{100 * s.then_df:.0f} %, {100 * s.then_thetaf:.0f} % | "
            f"{100 * s.worst_half:.1f} % | {100 * s.band1_df:.0f} %, "
            f"{100 * s.band1_thetaf:.0f} % | {s.below_measured} |")


def bags(detect: bool, jobs: int, shape: str = ROLLING_SHAPES[0],
         changed: dict[str, Any] | None = None, update_s: float = UPDATE_S) -> None:
    """Evaluate every record in bags/ (with the rolling shape's prior ``shape``,
    `fit.online.rolling_shape`, the `fit.online.Tuning` fields ``changed``, an estimate
    every ``update_s``)."""
    paths = sorted(BAGS.glob("*.mcap"))
    tuning = replace(rolling_shape(shape), **(changed or {}))
    with ProcessPoolExecutor(jobs) as pool:
        rows = list(pool.map(bag_one, paths, [detect] * len(paths), [tuning] * len(paths),
                             [update_s] * len(paths)))
    print(BAG_HEADER)
    print("\n".join(rows))


def tuning_numbers() -> dict[str, type]:
    """The numeric `fit.online.Tuning` fields a command line may set, and their types
    (``int`` or ``float``, as their defaults)."""
    default = Tuning()
    return {f.name: type(getattr(default, f.name)) for f in fields(Tuning)
            if isinstance(getattr(default, f.name), int | float)}


def main() -> None:
    """Parse the arguments and evaluate."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    what = ap.add_mutually_exclusive_group()
    seeds = {name: f"{r.start}-{r.stop - 1}" for name, r in SPLITS.items()}
    what.add_argument("--physics", choices=tuple(SPLITS),
                      help=f"a split of the physics tests (dev: seeds {seeds['dev']}, to "
                      f"develop on; check: {seeds['check']}, to check a choice made on dev; "
                      f"eval: {seeds['eval']} and fresh: {seeds['fresh']}, the two "
                      f"evaluation splits, only reported on)")
    what.add_argument("--bags", action="store_true", help="the 12 records in bags/ (default)")
    ap.add_argument("--kind", choices=KINDS + FAULT_KINDS,
                    help="one input kind (default: the three of KINDS); clipped and dead: "
                         "the roll-rate sensor's range 70 %% of the test's largest roll "
                         "rate, or the sensor dead from half the rest time, with "
                         "quarter-roll video angles beside it; clipped-only: clipped, "
                         "without them")
    ap.add_argument("--n", type=int, help="the first N seeds of the split")
    ap.add_argument("--detect-events", action="store_true",
                    help="do not tell the estimator the trip, first contact and trip state "
                    "(it finds them itself, as the node does)")
    ap.add_argument("--estimator-seed", type=int, default=0, metavar="S",
                    help="physics: the seed of the estimator's particles (default 0, as "
                    "run_record and the node draw them); another shows how much of a number "
                    "is the particles' luck")
    ap.add_argument("--rolling-shape", choices=ROLLING_SHAPES, default=ROLLING_SHAPES[0],
                    help="the rolling shape's prior (fit.online.rolling_shape; default "
                    f"{ROLLING_SHAPES[0]}): paper gives every particle the paper's constant "
                    "deceleration, the bags' own")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=V",
                    help="a fit.online.Tuning field set to V (repeatable), to see what a "
                    "tuned number does")
    ap.add_argument("--update-s", type=update_interval_s, default=UPDATE_S, metavar="S",
                    help=f"the time between estimates, s (default {UPDATE_S}, the "
                    "estimator's own: fit.online.UPDATE_S)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--figure", type=Path, metavar="PNG",
                    help="physics: draw the bands' coverage and the errors over the roll")
    args = ap.parse_args()
    numbers = tuning_numbers()
    changed: dict[str, Any] = {}
    for item in args.set:
        name, _, value = item.partition("=")
        if name not in numbers or not value:
            ap.error(f"--set {item}: not NAME=V with NAME a number of fit.online.Tuning")
        try:
            changed[name] = numbers[name](value)
        except ValueError:
            ap.error(f"--set {item}: {value!r} is not a number")
    if args.physics:
        physics(args.physics, (args.kind,) if args.kind else KINDS, args.n, args.jobs,
                args.figure, args.estimator_seed, args.rolling_shape, changed,
                args.detect_events, args.update_s)
    else:
        bags(args.detect_events, args.jobs, args.rolling_shape, changed, args.update_s)


if __name__ == "__main__":
    main()
