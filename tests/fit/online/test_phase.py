"""fit.online.phase: the published label from the phase probabilities."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fit.model import Phase
from fit.online.phase import AngleStillness, PhaseLabel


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


def _stillness(rate_deg_s: float, noise_deg: float, seed: int = 0) -> float:
    """P(still) from 0.5 s of angles at 10 Hz rolling at ``rate_deg_s`` with reading noise."""
    still = AngleStillness(0.5, math.radians(10.0), math.radians(2.0))
    rng = np.random.default_rng(seed)
    for t in np.arange(0.0, 1.01, 0.1):
        still.add(float(t), math.radians(100.0 + rate_deg_s * t + rng.normal(0.0, noise_deg)))
    return still.probability(1.0, stepped=False)


def test_still_angles_say_rest_and_rolling_ones_do_not() -> None:
    # the slope's SD over 6 angles 0.1 s apart with 2° errors is 4.8 deg/s: at rest the
    # probability of |ω| < 10 deg/s is Φ(10/4.8) − Φ(−10/4.8) = 0.96; at 30 deg/s about 0
    assert _stillness(0.0, 0.0) == pytest.approx(0.963, abs=0.002)
    assert _stillness(10.0, 0.0) == pytest.approx(0.5, abs=0.01)
    assert _stillness(30.0, 2.0) < 0.01
    assert _stillness(-30.0, 2.0) < 0.01  # rocking back is motion too


def test_stillness_without_evidence_is_one() -> None:
    still = AngleStillness(0.5, math.radians(10.0), math.radians(2.0))
    assert still.probability(1.0, stepped=False) == 1.0
    still.add(1.0, math.pi)
    still.add(1.1, math.pi)
    assert still.probability(1.1, stepped=False) == 1.0  # two angles: no slope


def test_quarter_roll_steps_say_still_only_as_the_time_without_one_grows() -> None:
    # no step for Δt s: the mean roll rate is under 90°/Δt, each rate up to it as likely, so
    # P(under 10 deg/s) = 10·Δt/90: 1/9 after 1 s, certain only after 9 s
    still = AngleStillness(0.5, math.radians(10.0), math.radians(2.0))
    still.add(1.0, math.pi)
    assert still.probability(1.0, stepped=True) == 0.0  # a step now: it moves
    assert still.probability(2.0, stepped=True) == pytest.approx(1 / 9, rel=1e-9)
    assert still.probability(5.5, stepped=True) == pytest.approx(0.5, rel=1e-9)
    assert still.probability(12.0, stepped=True) == 1.0
    still.add(12.0, 1.5 * math.pi)  # the next step starts it again
    assert still.probability(12.5, stepped=True) == pytest.approx(0.5 / 9, rel=1e-9)
