"""fit.online.phase: the published label from the phase probabilities."""

from __future__ import annotations

from fit.model import Phase
from fit.online.phase import PhaseLabel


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
