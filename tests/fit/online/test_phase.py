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
