"""fit.online.estimator with a failing roll-rate sensor: clipped samples are bounds on the
roll rate; a dead or clipped sensor leaves the roll to the streams still alive."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit.model import Phase
from fit.online import UPDATE_S, OnlineEstimator
from ingest.events import measured_roll_angle
from ingest.record import Channel, SampleFlag
from ingest.replay import pushers, record_config, record_samples, run_record
from ingest.synth.physics_tests import DEAD_AT, physics_record, physics_test


def test_with_a_failing_sensor_the_video_angles_carry_the_roll() -> None:
    # the same physics rollover with its roll-rate sensor clipped at 70 % of the largest
    # roll rate (a third of the roll left out) or dead from half the rest time, and
    # quarter-roll video beside it: the clipped stretches are bridged (θf at rest within
    # 0.5 % of the true total, where the usable roll rate integrates to a fifth less); with
    # the sensor dead the steps carry θf to within a quarter roll
    test = physics_test(1032)
    total = float(test.run.theta_rad[-1])
    rec = physics_record(test, "clipped")
    est = run_record(rec)
    assert rec.roll_rate is not None
    clipped = rec.roll_rate.count(SampleFlag.CLIPPED)
    assert est.counters.clipped == est.counters.total() == clipped > 1000  # each a bound
    last = est.estimates[-1]
    assert last.phase == Phase.REST
    assert abs(last.thetaf_rad - total) < 0.005 * total
    assert float(measured_roll_angle(rec)(np.array([last.t_s]))[0]) < 0.9 * total
    rec = physics_record(test, "dead")
    est = run_record(rec)
    dies = DEAD_AT * test.run.rest_s
    after = [e for e in est.estimates if e.t_s > dies]
    assert len(after) > 2.0 / UPDATE_S  # over 2 s of estimates after it dies
    assert abs(after[-1].thetaf_rad - total) < np.pi / 2
    assert after[-1].roll_angle_rad > float(measured_roll_angle(rec)(np.array([dies]))[0]) + 2


def test_a_clipped_roll_rate_is_a_bound_not_a_gap() -> None:
    # the clipped sensor alone (positions, no roll angles): each clipped sample says the roll
    # rate was at least the range limit, which fills in most of the roll the clipped
    # stretches hide (1.65 rad of 25.13 missing at rest without the bounds, 0.33 with
    # them); told the range (as the node is, `clip_limit_deg_s`) instead of the flags,
    # the estimator finds the same samples and makes the same estimates
    test = physics_test(1003)
    total = float(test.run.theta_rad[-1])
    rec = physics_record(test, "clipped-only")
    assert rec.roll_rate is not None
    rate = rec.roll_rate
    bounded = run_record(rec)
    flagged = rate.flags == SampleFlag.CLIPPED
    gap = run_record(rec.with_channels({"roll_rate": Channel(
        rate.t_s[~flagged], rate.values[~flagged], rate.unit, rate.source)}))
    missing = abs(gap.estimates[-1].thetaf_rad - total)
    assert missing > 0.05 * total
    assert abs(bounded.estimates[-1].thetaf_rad - total) < 0.3 * missing
    told = OnlineEstimator(replace(record_config(rec),
                                   clip_rad_s=float(np.abs(rate.values[flagged]).min())))
    push = pushers(told)
    for t, kind, value in record_samples(rec):
        push[2 if kind == 4 else kind](t, value)  # the clipped ones unflagged
    told.tick(rec.roll_rate.t_s[-1])
    assert told.counters.clipped == bounded.counters.clipped == int(flagged.sum())
    assert told.estimates[-1].thetaf_rad == pytest.approx(bounded.estimates[-1].thetaf_rad,
                                                          rel=1e-9)
