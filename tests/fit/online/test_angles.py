"""fit.online.angles: quarter-roll steps, the interval between them, and stillness from the
roll angles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fit.online.angles import RollAngles


def _stillness(rate_deg_s: float, noise_deg: float, seed: int = 0) -> float:
    """P(still) from 0.5 s of angles at 10 Hz rolling at ``rate_deg_s`` with reading noise."""
    still = RollAngles(0.5, math.radians(10.0), math.radians(2.0))
    rng = np.random.default_rng(seed)
    for t in np.arange(0.0, 1.01, 0.1):
        still.add(float(t), math.radians(100.0 + rate_deg_s * t + rng.normal(0.0, noise_deg)))
    return still.still_probability(1.0)


def test_still_angles_say_rest_and_rolling_ones_do_not() -> None:
    # the slope's SD over 6 angles 0.1 s apart with 2° errors is 4.8 deg/s: at rest the
    # probability of |ω| < 10 deg/s is Φ(10/4.8) − Φ(−10/4.8) = 0.96; at 30 deg/s about 0
    assert _stillness(0.0, 0.0) == pytest.approx(0.963, abs=0.002)
    assert _stillness(10.0, 0.0) == pytest.approx(0.5, abs=0.01)
    assert _stillness(30.0, 2.0) < 0.01
    assert _stillness(-30.0, 2.0) < 0.01  # rocking back is motion too


def test_stillness_without_evidence_is_one() -> None:
    still = RollAngles(0.5, math.radians(10.0), math.radians(2.0))
    assert still.still_probability(1.0) == 1.0
    still.add(1.0, math.radians(100.0))
    still.add(1.1, math.radians(100.0))
    assert still.still_probability(1.1) == 1.0  # two angles: no slope


def test_quarter_roll_steps_say_still_only_as_the_time_without_one_grows() -> None:
    # no step for Δt s: the mean roll rate is under 90°/Δt, each rate up to it as likely, so
    # P(under 10 deg/s) = 10·Δt/90: 1/9 after 1 s, certain only after 9 s
    still = RollAngles(0.5, math.radians(10.0), math.radians(2.0))
    still.add(1.0, math.pi)
    assert still.still_probability(1.0) == 0.0  # a step now: it moves
    assert still.still_probability(2.0) == pytest.approx(1 / 9, rel=1e-9)
    assert still.still_probability(5.5) == pytest.approx(0.5, rel=1e-9)
    assert still.still_probability(12.0) == 1.0
    still.add(12.0, 1.5 * math.pi)  # the next step starts it again
    assert still.still_probability(12.5) == pytest.approx(0.5 / 9, rel=1e-9)


def test_steps_are_angles_all_at_quarter_rolls_and_give_the_interval_to_the_next() -> None:
    angles = RollAngles(0.5, math.radians(10.0), math.radians(2.0))
    assert not angles.stepped and angles.interval() is None  # none yet
    angles.note(math.pi / 2)  # before roll initiation: counts too
    angles.add(1.0, math.pi + math.radians(0.4))  # within the 0.5° tolerance
    assert angles.stepped
    # short of the next step; not bounded below (a vehicle may rock back below the last)
    assert angles.interval() == (-math.inf, pytest.approx(1.5 * math.pi + math.radians(0.4)))
    angles.add(1.1, math.radians(200.0))  # one angle off a step: these are not steps
    assert not angles.stepped and angles.interval() is None
    angles.add(1.2, 1.5 * math.pi)  # and stay not steps
    assert not angles.stepped
