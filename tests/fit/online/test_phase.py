"""fit.online.phase: the published label from the phase probabilities."""

from __future__ import annotations

import math

import pytest

from fit.model import Phase
from fit.online.phase import PhaseLabel, RestTime, with_trend


def test_the_label_changes_only_past_the_margin() -> None:
    label = PhaseLabel(margin=0.2, rest_hold_s=0.5)
    label.start(0.0)
    assert label.phase == Phase.AIRBORNE
    assert label.update(0.01, (0, 0.45, 0.55, 0, 0)) == Phase.AIRBORNE  # 0.1 ahead: no
    assert label.update(0.02, (0, 0.35, 0.65, 0, 0)) == Phase.SLIDING
    assert label.first_s[Phase.SLIDING] == 0.02


def test_rest_only_after_leading_for_the_hold_and_not_absorbing() -> None:
    label = PhaseLabel(margin=0.2, rest_hold_s=0.5)
    label.start(0.0)
    label.update(0.1, (0, 0, 0, 1, 0))
    assert label.phase == Phase.ROLLING
    # rest leads from 1.0 s; the zero crossing of a rocking roll (0.3 s) does not make rest
    for t in (1.0, 1.1, 1.2, 1.3):
        assert label.update(t, (0, 0, 0, 0.1, 0.9)) == Phase.ROLLING
    label.update(1.4, (0, 0, 0, 1, 0))
    for t in (2.0, 2.2, 2.4):
        assert label.update(t, (0, 0, 0, 0.1, 0.9)) == Phase.ROLLING
    assert label.update(2.5, (0, 0, 0, 0.1, 0.9)) == Phase.REST
    # the roll resumes: back to rolling at once
    assert label.update(3.0, (0, 0, 0, 0.8, 0.2)) == Phase.ROLLING
    assert label.first_s[Phase.REST] == 2.5


def test_the_hold_is_timed_by_the_held_probabilities_and_rest_declared_by_the_others() -> None:
    label = PhaseLabel(margin=0.2, rest_hold_s=0.5)
    label.start(0.0)
    label.update(0.1, (0, 0, 0, 1, 0))
    at_rest, moving = (0, 0, 0, 0.1, 0.9), (0, 0, 0, 0.9, 0.1)
    # the particles are at rest from 1.0 s, but the roll rate's trend says it moves until
    # 1.7 s: rest comes at 1.7 s (the hold ran from 1.0 s), not at 1.5 s nor at 2.2 s
    for t in (1.0, 1.2, 1.5, 1.6):
        assert label.update(t, moving, held=at_rest) == Phase.ROLLING
    assert label.update(1.7, at_rest, held=at_rest) == Phase.REST
    assert label.first_s[Phase.REST] == 1.7
    # leading for the hold in the others is not enough: the held ones time it
    other = PhaseLabel(margin=0.2, rest_hold_s=0.5)
    other.start(0.0)
    other.update(0.1, (0, 0, 0, 1, 0))
    for t in (1.0, 1.2, 1.5):
        assert other.update(t, at_rest, held=moving) == Phase.ROLLING


def test_the_rest_time_is_the_last_update_the_roll_rate_was_over_the_rest_rate() -> None:
    # the roll rate falls through the rest rate (0.1 rad/s) at 0.04 rad/s per update, SD 0.05:
    # over it with probability 0.5 last at 0.2 s (rate 0.12); with 0.84 last at 0.1 s (0.16,
    # a z of 1.2) and with 0.16 last at 0.3 s (0.08, a z of -0.4; 0.4 s: 0.04, -1.2)
    rest = RestTime(rest_rate_rad_s=0.1, update_s=0.1)
    with pytest.raises(ValueError):
        rest.rest()
    for k, rate in enumerate((0.20, 0.16, 0.12, 0.08, 0.04, 0.0, 0.0)):
        rest.update(0.1 * k, rate, 0.05)
    t_s, sd_s = rest.rest()
    assert t_s == pytest.approx(0.2)
    assert sd_s == pytest.approx(math.hypot(0.5 * (0.3 - 0.1), 0.1 / math.sqrt(12)))


def test_the_rest_band_widens_the_roll_rate_measured() -> None:
    # a rate measured to 0.01 rad/s, with a band of 0.05: the levels as for an SD of
    # hypot(0.01, 0.05) = 0.051 (over with 0.84 last at 0.1 s, 0.16 last at 0.3 s); without
    # the band the three levels all fall at 0.2 s, the last update over 0.1 + 0.01
    banded = RestTime(rest_rate_rad_s=0.1, update_s=0.1, band_rad_s=0.05)
    bare = RestTime(rest_rate_rad_s=0.1, update_s=0.1)
    for k, rate in enumerate((0.20, 0.16, 0.12, 0.08, 0.04, 0.0, 0.0)):
        banded.update(0.1 * k, rate, 0.01)
        bare.update(0.1 * k, rate, 0.01)
    assert banded.rest() == pytest.approx(
        (0.2, math.hypot(0.5 * (0.3 - 0.1), 0.1 / math.sqrt(12))))
    assert bare.rest() == pytest.approx((0.2, 0.1 / math.sqrt(12)))


def test_the_trend_moves_its_share_of_rest_to_rolling() -> None:
    # of P(rest) 0.8, the trend keeps 0.25 still: 0.6 moves on with the rolling, and the
    # probabilities still sum to 1
    out = with_trend((0.0, 0.0, 0.05, 0.15, 0.8), still=0.25)
    assert out[:3] == (0.0, 0.0, 0.05)
    assert out[Phase.ROLLING] == pytest.approx(0.75, abs=1e-12)
    assert out[Phase.REST] == pytest.approx(0.2, abs=1e-12)
    assert with_trend((0.0, 0.0, 0.0, 0.3, 0.7), still=1.0) == (0.0, 0.0, 0.0, 0.3, 0.7)
