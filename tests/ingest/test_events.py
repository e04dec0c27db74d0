"""ingest.events: the running integral of the roll rate, the roll angle measured by a time, rest."""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid

from ingest.events import measured_roll_angle, running_integral
from ingest.record import Channel, RollInitiation, TestRecord


def test_the_running_integral_is_scipys_cumulative_trapezoid() -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.0005, 0.0015, 5000))  # uneven steps, as logs have
    y = np.sin(7 * t) + rng.normal(0, 0.1, t.size)
    want = cumulative_trapezoid(y, t, initial=0)
    np.testing.assert_allclose(running_integral(y, t), want, rtol=1e-12, atol=1e-15)
    ramp = running_integral(np.full(11, 2.0), np.linspace(0.0, 1.0, 11))
    np.testing.assert_allclose(ramp, 2.0 * np.linspace(0.0, 1.0, 11), rtol=1e-15)
    assert running_integral(np.array([5.0]), np.array([1.0])).tolist() == [0.0]


def test_the_measured_roll_angle_is_the_latest_reading() -> None:
    # roll angles that rock back (90°, 120°, then 100°): what was measured by a time is the
    # latest reading, not the largest; before the first, the angle at roll initiation; with a
    # roll rate, its integral from that angle
    angles = Channel(np.array([1.0, 1.5, 2.0]), np.radians([90.0, 120.0, 100.0]), "rad", "video")
    rec = TestRecord("X", roll_initiation=RollInitiation(0.5, roll_angle_rad=0.3),
                     roll_angle=angles)
    at = measured_roll_angle(rec)
    np.testing.assert_allclose(at(np.array([0.2, 0.6, 1.2, 1.7, 3.0])),
                               [0.3, np.radians(90.0), np.radians(120.0), np.radians(100.0),
                                np.radians(100.0)], rtol=1e-15)
    rate = Channel(np.linspace(0.5, 1.5, 101), np.full(101, 2.0), "rad/s", "sensor")
    with_rate = TestRecord("X", roll_initiation=RollInitiation(0.5, roll_angle_rad=0.3),
                           roll_rate=rate)
    np.testing.assert_allclose(measured_roll_angle(with_rate)(np.array([0.0, 0.5, 1.0])),
                               [0.3, 1.3, 2.3], rtol=1e-12)


def _rest_of(w_deg_s: np.ndarray, t: np.ndarray) -> float | None:
    """The rest `detect_events` finds in a 1 kHz roll rate (deg/s, 1 deg/s of noise)."""
    from ingest.events import detect_events

    noisy = np.radians(w_deg_s + np.random.default_rng(9).normal(0.0, 1.0, t.size))
    rec = TestRecord("X", roll_initiation=RollInitiation(0.0, roll_angle_rad=0.3),
                     roll_rate=Channel(t, noisy, "rad/s", "sensor"))
    return detect_events(rec).rest_s


def test_rest_is_where_the_roll_rate_stays_low_and_does_not_trend_away() -> None:
    # a roll decelerating at 200 deg/s² from 300 deg/s to 0 at 1.5 s: at rest from 1.45 s,
    # when it falls under 10 deg/s. The same roll rocking back instead, through 0 at
    # 15 deg/s² for 0.9 s (under 10 deg/s for 1.1 s, longer than the hold), then landing,
    # under 10 deg/s again from 2.478 s and still by 2.7 s: at rest only once the rock is
    # over (without the trend, at 1.45 s)
    t = np.round(np.arange(0.0, 5.0, 0.001), 6)
    stop = np.maximum(300.0 - 200.0 * t, 0.0)
    assert abs((_rest_of(stop, t) or 0.0) - 1.45) < 0.01
    tau = t - 1.5
    rock = np.where((tau >= 0) & (tau < 0.9), -15.0 * tau, stop)
    rock = np.where((tau >= 0.9) & (tau < 1.2), -13.5 * (1.2 - tau) / 0.3, rock)
    rest = _rest_of(rock, t)
    assert rest is not None and 2.47 <= rest <= 2.6


def test_totals_taken_from_data_that_end_before_rest_are_said_to_be_so() -> None:
    # the decelerating roll above, recorded to 5 s (at rest from 1.45 s) and cut at 1.2 s
    # (still at 60 deg/s): the total roll angle is the integrated roll rate either way, and
    # only the cut one says it is what was reached by then
    from ingest.events import rest_from_roll_rate
    from ingest.part import Part
    from ingest.readers import assemble

    t = np.round(np.arange(0.0, 5.0, 0.001), 6)
    w = np.radians(np.maximum(300.0 - 200.0 * t, 0.0)
                   + np.random.default_rng(9).normal(0.0, 1.0, t.size))
    for end_s, ends_rolling in ((5.0, False), (1.2, True)):
        keep = t <= end_s
        rate = Channel(t[keep], w[keep], "rad/s", "sensor")
        assert (rest_from_roll_rate(rate) is None) == ends_rolling
        rec = assemble(Part(source="x", channels={"roll_rate": rate}))
        assert rec.total_roll_rad is not None
        assert abs(rec.total_roll_rad - np.trapezoid(w[keep], t[keep])) < 1e-9
        said = [m for m in rec.warnings if m.startswith("the data end before rest")]
        assert said == ([
            "the data end before rest (the roll rate does not stay under 10 deg/s for 0.5 s "
            "after its peak): the total roll angle from the last data is what was reached "
            "by then, not the final value"] if ends_rolling else [])
