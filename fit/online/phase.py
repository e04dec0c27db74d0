"""The published phase: the most probable one, with hysteresis.

The particles give each phase a probability (`fit.online.predict.Prediction`); the label
changes only when another phase's probability exceeds the current one's by
`Tuning.phase_margin`, so that the label does not flicker where two phases are about equally
likely; rest, in addition, only once it has led so for `Tuning.rest_hold_s` (a rocking
vehicle's roll rate passes through zero without it being at rest). Any phase may follow any
other: a roll that resumes after rest was declared takes the label back to rolling.
"""

from __future__ import annotations

from collections.abc import Sequence

from fit.model import Phase


class PhaseLabel:
    """The label and the times it first took each phase (s, on the input clock)."""

    def __init__(self, margin: float, rest_hold_s: float) -> None:
        self.margin = margin
        self.rest_hold_s = rest_hold_s
        self.phase = Phase.PRE_TRIP
        self.first_s: dict[Phase, float] = {}
        self._leading: tuple[Phase, float] | None = None

    def update(self, t_s: float, probability: Sequence[float]) -> Phase:
        """The label after an update with these probabilities (indexed by `Phase`)."""
        best = Phase(max(range(len(probability)), key=lambda i: probability[i]))
        current = probability[self.phase] if self.phase < len(probability) else 0.0
        if best == self.phase or probability[best] - current <= self.margin:
            self._leading = None
            return self.phase
        if self._leading is None or self._leading[0] != best:
            self._leading = (best, t_s)
        if best != Phase.REST or t_s - self._leading[1] >= self.rest_hold_s - 1e-9:
            self.phase = best
            self.first_s.setdefault(best, t_s)
            self._leading = None
        return self.phase

    def start(self, t_s: float) -> None:
        """Roll initiation: the label leaves pre-trip for airborne."""
        if self.phase == Phase.PRE_TRIP:
            self.phase = Phase.AIRBORNE
            self.first_s.setdefault(Phase.AIRBORNE, t_s)

