"""fit.online.estimator on the clock a live source stamps with: the same estimates on an
epoch clock (ROS stamps, s since 1970) as on the record's times from 0."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from fit.online import UPDATE_S, OnlineEstimator
from ingest.mcap_record import read_record
from ingest.replay import pushers, record_config, record_samples

BAGS = Path(__file__).resolve().parents[3] / "bags"


def _run(name: str, shift_s: float) -> OnlineEstimator:
    record = read_record(BAGS / f"{name}.mcap")
    cfg = record_config(record)
    assert cfg.trip_s is not None and cfg.first_contact_s is not None
    est = OnlineEstimator(replace(cfg, trip_s=cfg.trip_s + shift_s,
                                  first_contact_s=cfg.first_contact_s + shift_s))
    push = pushers(est)
    for t, kind, value in record_samples(record):
        push[kind](t + shift_s, value)
    return est


@pytest.mark.parametrize("name", ["A1", "S3"])
def test_stamps_on_an_epoch_clock_give_the_records_estimates(name: str) -> None:
    # A1's roll rate comes at 100 Hz, a sample on every update time: at 1.3e9 s a stamp
    # is only good to 0.24 µs, and without a slack of that size pre-trip estimates are
    # dropped and samples fall in the wrong update
    shift = read_record(BAGS / f"{name}.mcap").clock_origin_ns / 1e9
    assert shift > 1e9
    here, epoch = _run(name, 0.0), _run(name, shift)
    assert len(epoch.estimates) == len(here.estimates) > 5.0 / UPDATE_S  # over 5 s of them
    assert [e.phase for e in epoch.estimates] == [e.phase for e in here.estimates]
    assert [e.t_s - shift for e in epoch.estimates] == pytest.approx(
        [e.t_s for e in here.estimates], abs=1e-6)
    # the times relative to roll initiation still differ in their last bits, and a
    # resampling step can turn that into another draw of the particles: the predictions
    # agree to 0.1 % (their SDs, the particles' spread, only as one draw with another)
    for field in ("df_m", "thetaf_rad"):
        assert [getattr(e, field) for e in epoch.estimates] == pytest.approx(
            [getattr(e, field) for e in here.estimates], rel=1e-3, nan_ok=True), field
