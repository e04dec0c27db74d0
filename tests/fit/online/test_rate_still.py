"""fit.online.rate_still: whether a roll rate's trend keeps the vehicle still."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ndtr

from fit.online.rate_still import RateStillness

LIM = math.radians(7.0)


def _fed(t: np.ndarray, w: np.ndarray, interval_s: float = 0.01) -> RateStillness:
    """A tracker (0.5 s window, 0.5 s horizon, 7 deg/s) fed ``w`` (rad/s) at ``t`` (s), in
    update intervals of ``interval_s`` ending at whole multiples of it."""
    still = RateStillness(0.5, 0.5, LIM)
    ends = np.ceil(t / interval_s - 1e-9) * interval_s
    for end in np.unique(ends):
        pick = np.isclose(ends, end)
        still.add(float(end), list(zip(t[pick].tolist(), w[pick].tolist(), strict=True)))
    return still


def _rates(w_of_t: object, noise_deg_s: float = 1.0, seed: int = 0
           ) -> tuple[np.ndarray, np.ndarray]:
    """1 kHz samples over 0–2 s of ``w_of_t(t)`` (deg/s) with white noise."""
    t = np.round(np.arange(0.001, 2.0005, 0.001), 6)
    w = np.asarray(w_of_t(t)) + np.random.default_rng(seed).normal(0.0, noise_deg_s, t.size)  # type: ignore[operator]
    return t, np.radians(w)


def test_a_still_vehicle_and_a_steady_creep_under_the_rest_rate_are_still() -> None:
    for level in (0.0, 3.0, -3.0):
        t, w = _rates(lambda t, v=level: np.full(t.shape, v))
        assert _fed(t, w).still_probability(2.0) > 0.999


def test_a_turning_point_is_not_still_though_its_rate_is_under_the_rest_rate() -> None:
    # a rock back through zero at 16 deg/s²: over the last 0.5 s the rate went from −4 to
    # +4 deg/s, and the trend carries it to +12 deg/s 0.5 s on
    for sign in (1.0, -1.0):
        t, w = _rates(lambda t, s=sign: s * 16.0 * (t - 1.75))
        still = _fed(t, w)
        assert np.degrees(np.abs(w[t > 1.5])).max() < 7.0
        assert still.still_probability(2.0) < 1e-6


def test_the_probability_is_the_lines_at_the_horizon_for_its_uncertainty() -> None:
    # the line fitted by numpy to the samples of the last 0.5 s, its value 0.5 s on and the
    # SD of that value (residual scatter): the tracker's probability is theirs, to 1e-9
    t, w = _rates(lambda t: 6.3 + 0.4 * (t - 1.0), noise_deg_s=3.0, seed=5)
    still = _fed(t, w)
    keep = t > 1.5 + 1e-9
    x, y = t[keep] - 2.0, w[keep]
    slope, intercept = np.polyfit(x, y, 1)
    resid = y - (slope * x + intercept)
    s2 = float(resid @ resid) / (x.size - 2)
    sd = math.sqrt(s2 * (1 / x.size + (0.5 - x.mean()) ** 2 / float(((x - x.mean()) ** 2).sum())))
    value = intercept + slope * 0.5
    want = float(ndtr((LIM - value) / sd) - ndtr((-LIM - value) / sd))
    assert 0.01 < want < 0.99  # a case where the uncertainty matters
    assert still.still_probability(2.0) == pytest.approx(want, abs=1e-9)


def test_the_trend_ages_out_of_the_window() -> None:
    # a steep trend that ended 0.5 s ago, then still: still again
    t, w = _rates(lambda t: np.where(t < 1.5, 40.0 * (1.5 - t), 0.0))
    assert _fed(t[t <= 1.6], w[t <= 1.6]).still_probability(1.6) < 0.01
    assert _fed(t, w).still_probability(2.0) > 0.999


def test_without_three_samples_the_trend_says_nothing() -> None:
    still = RateStillness(0.5, 0.5, LIM)
    assert still.still_probability(1.0) == 1.0
    still.add(1.0, [(0.995, 0.0), (1.0, 0.05)])
    assert still.still_probability(1.0) == 1.0
    still.add(1.01, [])
    assert still.still_probability(1.01) == 1.0


def test_over_a_long_record_the_running_sums_stay_the_windows() -> None:
    # 60 s of a noisy rate wandering up to 200 deg/s and back (the sums are let go of and
    # rebuilt thousands of times): at the end, the same probability as from the last
    # 0.5 s's samples alone, to 1e-9
    t = np.round(np.arange(0.001, 60.0005, 0.001), 6)
    w = np.radians(200.0 * np.sin(t / 7.0) ** 2 + 6.5
                   + np.random.default_rng(7).normal(0.0, 3.0, t.size))
    w[t > 59.0] = np.radians(6.9 + np.random.default_rng(8).normal(0.0, 3.0, int((t > 59.0).sum())))
    keep = t > 59.5 + 1e-9
    fresh = _fed(t[keep], w[keep])
    want = fresh.still_probability(60.0)
    assert 0.01 < want < 0.99
    assert _fed(t, w).still_probability(60.0) == pytest.approx(want, abs=1e-9)


def test_the_probability_is_elementwise_on_arrays() -> None:
    from fit.online.rate_still import line_still_probability

    # n, ū (s), w̄ (rad/s), Σ(u − ū)², Σ(u − ū)(w − w̄), Σ(w − w̄)²
    cols = np.array([[50, -0.25, 0.05, 0.52, 0.02, 0.01], [500, -0.2, 0.11, 10.0, -0.3, 2.0],
                     [10, -0.3, -0.05, 0.01, 0.0, 0.0], [10, -0.3, -0.2, 0.01, 0.0, 0.0]]).T
    one = [float(line_still_probability(float(n), float(mu), float(mw), float(sxx),
                                        float(sxw), float(sww), 0.5, LIM))
           for n, mu, mw, sxx, sxw, sww in cols.T]
    many = line_still_probability(cols[0], cols[1], cols[2], cols[3], cols[4], cols[5], 0.5,
                                  LIM)
    np.testing.assert_allclose(np.asarray(many), one, rtol=0, atol=1e-15)
    # no scatter: the line's value alone decides (−2.9 deg/s is under 7 deg/s, −11.5 not)
    assert one[2:] == [1.0, 0.0]
