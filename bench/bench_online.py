"""Benchmark of the streaming estimator: cost per sample, and offline speed vs real time (1 kHz
roll-rate records, and records of roll angles only, with the full model's posterior (the
default) and with the closed form only).

Run: ``.venv/bin/python bench/bench_online.py``. Medians over repeats.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from fit.online import OnlineConfig, OnlineEstimator, estimate_record
from ingest.mcap_record import read_record

BAGS = Path(__file__).resolve().parents[1] / "bags"


def main() -> None:
    """Time the estimator on the 1 kHz records (after a warm-up run: imports are once)."""
    estimate_record(read_record(BAGS / "S3.mcap"))
    for name in ("S2", "S1", "A2"):
        record = read_record(BAGS / f"{name}.mcap")
        rate = record.roll_rate
        assert rate is not None and record.vehicle is not None
        times = []
        for _ in range(3):
            start = time.perf_counter()
            estimate_record(record)
            times.append(time.perf_counter() - start)
        t = statistics.median(times)
        span = float(rate.t_s[-1] - rate.t_s[0])
        print(f"{name}: rollover estimate over {span:.1f} s of 1 kHz data: median {t:.2f} s, "
              f"{span / t:.1f} × real time, {1e6 * t / rate.t_s.size:.0f} µs per sample "
              "(100 Hz predictions included)")
        est = OnlineEstimator(OnlineConfig(r_m=record.vehicle.r_m, k_m=record.vehicle.k_m,
                                           update_s=1e9))
        start = time.perf_counter()
        for t_s, w in zip(rate.t_s, rate.values, strict=True):
            est.push_roll_rate(float(t_s), float(w))
        per = (time.perf_counter() - start) / rate.t_s.size
        print(f"   without predictions (phase tracking only): {1e6 * per:.1f} µs per sample")
    for name in ("O5", "AN"):
        # roll angles only (digitised every 0.1 s, quarter-roll video): the estimator moves on
        # with the clock between them, a prediction every 10 ms
        record = read_record(BAGS / f"{name}.mcap")
        angle = record.roll_angle
        assert angle is not None
        span = float(angle.t_s[-1] - angle.t_s[0])
        medians = []
        for full in (False, True):  # the closed form only, then the default (the full model)
            times = []
            for _ in range(3):
                start = time.perf_counter()
                n = len(estimate_record(record, full_model=full))
                times.append(time.perf_counter() - start)
            t = statistics.median(times)
            medians.append(t)
            print(f"{name}{'' if full else ' (closed form only)'}: rollover estimate over "
                  f"{span:.1f} s of {angle.t_s.size} roll angles: median {t:.2f} s, "
                  f"{span / t:.1f} × real time, {1e6 * t / n:.0f} µs per prediction ({n})")
        print(f"   full model / closed form: {medians[1] / medians[0]:.2f}×")


if __name__ == "__main__":
    main()
