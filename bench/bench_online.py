"""Benchmark of the streaming estimator: speed against real time per input kind, the time of
one update (median, p99), and how the cost per sample grows with the record's length.

Run: ``.venv/bin/python bench/bench_online.py [--n N] [--repeat K] [--kinds KIND ...]
[--update-s S ...]``. On the first N (default 10) seeds of the physics evaluation split, per
input kind (1 kHz roll rate, quarter-roll video angles, digitised angles, positions with
each; with ``--kinds`` also the failing sensor's: clipped, dead, clipped-only) and per update
interval (default `fit.online.UPDATE_S`; several are run in turn on each record, so that
they compare within the run), each record run K times (default 3): the
median over the records of each one's fastest run's real-time factor (as `timeit` takes the
fastest: this machine's other load only slows a run, and it moves a run's speed by up to 2×)
and of its slowest run's, and over all the pushes that completed an update, the median and
99th percentile of the time of that push. Then one rate record made 5, 20 and 60 s long by
running its rest on (the sensor's noise at rest): the cost per sample and per update, and the
60 s record's updates timed by when in it they come. A fixed reference workload
(`reference_ms`) is timed between the records and before and after all the runs: this
machine's speed drifts by up to 2× within a run, and a kind's speed compares between runs
and days only with the reference measured alongside it. This machine's figures go in the
note.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import numpy as np
from scipy.special import ndtr

from fit.online import UPDATE_S
from fit.online.estimator import OnlineEstimator
from ingest.record import Channel, TestRecord
from ingest.replay import run_record
from ingest.synth.physics_tests import (
    EVAL_SEEDS,
    FAULT_KINDS,
    KINDS,
    physics_record,
    physics_test,
)
from rollover_ros.commands.arg_types import update_interval_s


def update_times(record: TestRecord, update_s: float = UPDATE_S
                 ) -> tuple[float, list[tuple[float, float]]]:
    """Replay ``record`` as `run_record` does (an estimate every ``update_s``), timing each
    push and tick; returns the real-time factor and, for the calls that completed an
    update, their sample's stamp and how long they took (s)."""
    est_holder: list[OnlineEstimator] = []
    original = OnlineEstimator.__init__
    times: list[tuple[float, float]] = []

    def timed(method_name: str) -> None:
        method = getattr(OnlineEstimator, method_name)

        def wrapper(self: OnlineEstimator, *args: float, **kwargs: bool) -> object:
            start = time.perf_counter()
            out = method(self, *args, **kwargs)
            if out:
                times.append((args[0], time.perf_counter() - start))
            return out

        setattr(OnlineEstimator, method_name, wrapper)

    def init(self: OnlineEstimator, *args: object, **kwargs: object) -> None:
        original(self, *args, **kwargs)  # type: ignore[arg-type]
        est_holder.append(self)

    saved = {name: getattr(OnlineEstimator, name)
             for name in ("push_roll_rate", "push_roll_angle", "push_position", "tick")}
    OnlineEstimator.__init__ = init  # type: ignore[method-assign]
    for name in saved:
        timed(name)
    try:
        start = time.perf_counter()
        run_record(record, update_s=update_s)
        elapsed = time.perf_counter() - start
    finally:
        OnlineEstimator.__init__ = original  # type: ignore[method-assign]
        for name, method in saved.items():
            setattr(OnlineEstimator, name, method)
    ests = est_holder[0].estimates
    return (ests[-1].t_s - ests[0].t_s) / elapsed, times


def at_length(record: TestRecord, seconds: float, rng: np.random.Generator) -> TestRecord:
    """The record's roll rate cut, or run on at rest (1 deg/s of noise), to ``seconds`` after
    roll initiation (at 0)."""
    rate = record.roll_rate
    assert rate is not None
    keep = rate.t_s <= seconds
    if not keep.all():
        return replace(record, roll_rate=Channel(rate.t_s[keep], rate.values[keep], rate.unit,
                                                 rate.source))
    t_more = np.arange(rate.t_s[-1] + 0.001, seconds, 0.001)
    values = np.concatenate([rate.values, rng.normal(0.0, np.radians(1.0), t_more.size)])
    return replace(record, roll_rate=Channel(np.concatenate([rate.t_s, t_more]), values,
                                             rate.unit, rate.source))


def reference_ms(repeat: int = 50) -> float:
    """This machine's speed now: the median time (ms) of a fixed workload shaped like one
    update — array arithmetic, exponentials, normal probabilities and weighted sums on 600
    values, 20 times over (600 whatever `Tuning.particles` is, so that the reference stays
    fixed when the estimator's tuning changes) — so that runs on days of different speed can
    be compared."""
    x = np.random.default_rng(1).standard_normal(600)
    w = np.full(600, 1 / 600)
    took = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(20):
            y = np.exp(-0.5 * x * x) * ndtr(x) + 0.3 * x - np.maximum(x, 0.1) / 1.7
            float(np.dot(w, y))
        took.append(time.perf_counter() - start)
    return 1e3 * statistics.median(took)


def main() -> None:
    """Time the kinds, then the lengths."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10, help="evaluation seeds (default 10)")
    ap.add_argument("--repeat", type=int, default=3, metavar="K",
                    help="runs of each record (default 3)")
    ap.add_argument("--update-s", nargs="+", type=update_interval_s, default=[UPDATE_S],
                    metavar="S",
                    help=f"the times between estimates to time, s (default {UPDATE_S}, the "
                    "estimator's own; several: each record is run at each in turn, so that "
                    "their speeds compare within the run; the lengths at the first)")
    ap.add_argument("--kinds", nargs="+", choices=KINDS + FAULT_KINDS, default=list(KINDS),
                    metavar="KIND", help="input kinds to time (default: "
                    f"{' '.join(KINDS)}; also {', '.join(FAULT_KINDS)}: the failing sensor's)")
    args = ap.parse_args()
    intervals: list[float] = args.update_s
    run_record(physics_record(physics_test(EVAL_SEEDS[0]), "rate"))  # warm-up: imports
    before = reference_ms()  # the machine's speed (it drifts: also between the records)
    tests = [physics_test(seed) for seed in list(EVAL_SEEDS)[: args.n]]
    for kind in args.kinds:
        fastest: dict[float, list[float]] = {u: [] for u in intervals}
        slowest: dict[float, list[float]] = {u: [] for u in intervals}
        times: dict[float, list[float]] = {u: [] for u in intervals}
        refs = []
        for test in tests:
            record = physics_record(test, kind)
            for u in intervals:
                factors = []
                for _ in range(args.repeat):
                    factor, t = update_times(record, u)
                    factors.append(factor)
                    times[u] += [took for _, took in t]
                fastest[u].append(max(factors))
                slowest[u].append(min(factors))
            refs.append(reference_ms(10))
        for u in intervals:
            ms = 1e3 * np.array(times[u])
            label = kind if len(intervals) == 1 else f"{kind}, {1e3 * u:g} ms"
            speedup = statistics.median(fastest[u]) / statistics.median(fastest[intervals[0]])
            ratio = ("" if u == intervals[0] else
                     f"; {speedup:.2f} times the {1e3 * intervals[0]:g} ms updates' speed")
            print(f"{label:12s}: {statistics.median(fastest[u]):5.1f}× real time (median of "
                  f"{len(tests)} records' fastest of {args.repeat} runs, lowest "
                  f"{min(fastest[u]):.1f}×; of their slowest runs "
                  f"{statistics.median(slowest[u]):.1f}×); a push that completes an update: "
                  f"median {np.median(ms):.2f} ms, p99 {np.percentile(ms, 99):.2f} ms, max "
                  f"{ms.max():.2f} ms ({ms.size} updates); the reference workload between "
                  f"the records: median {statistics.median(refs):.2f} ms{ratio}")
    rng = np.random.default_rng(0)
    base = physics_record(tests[0], "rate")
    for seconds in (5.0, 20.0, 60.0):
        rec = at_length(base, seconds, rng)
        assert rec.roll_rate is not None
        runs: list[float] = []
        for _ in range(3):
            start = time.perf_counter()
            est = run_record(rec, update_s=intervals[0])
            runs.append(time.perf_counter() - start)
        took = statistics.median(runs)
        n = rec.roll_rate.t_s.size
        print(f"{tests[0].test_id}-rate run to {seconds:4.0f} s after roll initiation: "
              f"{n} samples in {took:.2f} s, {1e6 * took / n:.1f} µs per sample, "
              f"{1e3 * took / len(est.estimates):.2f} ms per estimate")
    # the same 60 s record's updates by when they come (3 runs): the cost does not grow
    # with history
    long = at_length(base, 60.0, rng)
    stamp, took_s = np.array([x for _ in range(3)
                              for x in update_times(long, intervals[0])[1]]).T
    spans = [(0.0, 5.0), (5.0, 20.0), (20.0, 40.0), (40.0, 60.0)]
    print("its updates (3 runs), median time of the push that completed one: " + ", ".join(
        f"{lo:.0f}–{hi:.0f} s {1e3 * np.median(took_s[(stamp >= lo) & (stamp < hi)]):.2f} ms"
        for lo, hi in spans))
    print(f"this machine's speed: the reference workload (`reference_ms`) took {before:.2f} ms "
          f"before these runs and {reference_ms():.2f} ms after them")


if __name__ == "__main__":
    main()
