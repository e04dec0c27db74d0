"""fit.online.trip: before roll initiation, the roll direction is found from roll rates
judged as every roll rate is, so that one wild sample does not decide it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit.model import Phase
from fit.online import OnlineConfig, OnlineEstimator
from fit.online.trip import BeforeTrip
from tests.fit.online.helpers import run_rates


@pytest.mark.parametrize(("wild", "reason"), [(1e30, "impossible"), (-1e30, "impossible"),
                                              (-500.0, "impossible"), (-100.0, "outlier"),
                                              (60.0, "outlier")])
def test_a_wild_roll_rate_while_the_direction_is_held_is_skipped(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator], wild: float,
        reason: str) -> None:
    # beyond 150 m/s over k (217 rad/s for S3's vehicle) impossible; under it, judged
    cfg, t, w, ref = clean
    assert cfg.trip_s is not None
    i = int(np.searchsorted(t, cfg.trip_s - 0.5))  # before trip, the roll rate still small
    assert abs(w[i]) < 1.0
    t2, w2 = np.insert(t, i, t[i] - 1e-4), np.insert(w, i, wild)
    est = run_rates(cfg, t2, w2)
    assert getattr(est.counters, reason) == 1 and est.counters.total() == 1
    rolled = [e for e in est.estimates if e.phase != Phase.PRE_TRIP]
    assert [e.thetaf_rad for e in rolled] == pytest.approx(
        [e.thetaf_rad for e in ref.estimates if e.phase != Phase.PRE_TRIP], rel=1e-9)
    assert rolled[-1].thetaf_rad > 0


def test_a_wild_first_roll_rate_is_dropped_when_the_stream_resyncs(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # nothing came before it to judge it by: the samples after it are refused until 20 in a
    # row agree (a resync), and then what was held with it is let go
    cfg, t, w, ref = clean
    t2, w2 = np.insert(t, 0, t[0] - 1e-3), np.insert(w, 0, -100.0)
    est = run_rates(cfg, t2, w2)
    assert est.counters.resync == 1 and est.counters.outlier == 19
    assert est.estimates[-1].thetaf_rad == pytest.approx(ref.estimates[-1].thetaf_rad,
                                                         rel=1e-6)


def test_roll_rates_are_held_until_the_direction_shows_then_released_as_they_come(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # -2 rad/s from the first sample: the integrated angle passes 10° (0.175 rad) after
    # 0.1 s; the rates held till then are released in the roll direction (+), the later ones
    # one by one
    cfg, _, _, ref = clean
    pre = BeforeTrip(replace(cfg, trip_s=None), ref.priors)
    rates = [(0.001 * i, -2.0) for i in range(200)]
    first = pre.release(rates[:50], None)
    assert first == [] and pre.direction == 0
    released = pre.release(rates[50:], None)
    assert pre.direction == -1
    assert released == [(t, 2.0) for t, _ in rates]


def test_a_gps_run_that_resynced_replaces_the_speeds_taken_before_it(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    cfg, _, _, ref = clean
    pre = BeforeTrip(cfg, ref.priors)
    pre.add_gps(0.0, 140.0)  # a wild first speed: nothing before it to judge it by
    assert pre.gps_gate(20.0)[0] == 140.0
    pre.add_gps(0.4, 20.2, run=[(0.1, 20.0), (0.2, 20.1), (0.3, 19.9)])
    assert list(pre.gps) == [(0.1, 20.0), (0.2, 20.1), (0.3, 19.9), (0.4, 20.2)]
    assert pre.gps_gate(20.0)[0] == pytest.approx(20.05)
