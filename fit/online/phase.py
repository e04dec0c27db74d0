"""The published phase: the most probable one, with hysteresis.

The particles give each phase a probability (`fit.online.predict.Prediction`); the label
changes only when another phase's probability exceeds the current one's by
`Tuning.phase_margin`, so that the label does not flicker where two phases are about equally
likely; rest, in addition, only once it has led so for `Tuning.rest_hold_s` (a rocking
vehicle's roll rate passes through zero without it being at rest). With a roll rate the hold
is timed by the particles' probabilities and rest declared by those that also weigh the roll
rate's trend (`fit.online.rate_still`): a vehicle whose trend says it moves on is not
declared at rest, and one that has stopped is declared when the hold ends, as without the
trend. Any phase may follow any other: a roll that resumes after rest was declared takes the
label back to rolling.

`RestTime` keeps when the vehicle came to rest, for the estimates once rest is declared.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from scipy.special import ndtr

from fit.model import Phase
from fit.online.config import time_slack_s


class PhaseLabel:
    """The label and the times it first took each phase (s, on the input clock)."""

    def __init__(self, margin: float, rest_hold_s: float) -> None:
        self.margin = margin
        self.rest_hold_s = rest_hold_s
        self.phase = Phase.PRE_TRIP
        self.first_s: dict[Phase, float] = {}
        self._rest_since: float | None = None

    def update(self, t_s: float, probability: Sequence[float],
               held: Sequence[float] | None = None) -> Phase:
        """The label after an update with these probabilities (indexed by `Phase`);
        ``held``: the probabilities whose lead of rest the hold times, where not these
        (rest is then declared once they have led for the hold and these lead)."""
        held = probability if held is None else held
        if not self._leads(held, Phase.REST):
            self._rest_since = None
        elif self._rest_since is None:
            self._rest_since = t_s
        best = Phase(max(range(len(probability)), key=lambda i: probability[i]))
        if not self._leads(probability, best):
            return self.phase
        held_s = self.rest_hold_s - 1e-9 - time_slack_s(t_s)
        if best != Phase.REST or (self._rest_since is not None and
                                  t_s - self._rest_since >= held_s):
            self.phase = best
            self.first_s.setdefault(best, t_s)
            self._rest_since = None
        return self.phase

    def _leads(self, probability: Sequence[float], phase: Phase) -> bool:
        """``phase`` is the most probable, not the label, and more probable than the label by
        more than the margin."""
        current = probability[self.phase] if self.phase < len(probability) else 0.0
        return (phase != self.phase and probability[phase] == max(probability)
                and probability[phase] - current > self.margin)

    def start(self, t_s: float) -> None:
        """Roll initiation: the label leaves pre-trip for airborne."""
        if self.phase == Phase.PRE_TRIP:
            self.phase = Phase.AIRBORNE
            self.first_s.setdefault(Phase.AIRBORNE, t_s)


def with_trend(probability: tuple[float, float, float, float, float], still: float
               ) -> tuple[float, float, float, float, float]:
    """The phase probabilities (indexed by `Phase`) with a roll rate's trend: of those at
    rest, the share that the trend says move on (1 less its probability ``still``,
    `fit.online.rate_still.RateStillness.still_probability`) are rolling."""
    moving = probability[Phase.REST] * (1.0 - still)
    return (probability[0], probability[1], probability[2], probability[3] + moving,
            probability[4] - moving)


class RestTime:
    """When the vehicle came to rest, as `ingest.events` marks it in a record: the last
    update at which the filtered roll rate was over the rest rate with probability 0.5, its
    SD half the time between the last at which it was so with probability 0.84 and with
    0.16, and the update interval's own (its width over √12). The probability is of the
    filtered roll rate with the SD of what the update's roll-rate samples measured
    (`fit.online.filtering.Filter.measured_sd_rad_s`; without any, the filtered rate's
    own), widened by a band about the rest rate (`fit.online.config.Tuning.rest_band_rad_s`)
    within which the roll rate's fall under it is not the vehicle's rest to better than
    that. With a roll-rate sensor it thus does not depend on the update interval, as the
    filtered rate's own SD does (it holds the step the rate may have taken since the
    samples).

    Args:
        rest_rate_rad_s: the roll rate under which the vehicle is at rest, rad/s.
        update_s: the update interval, s.
        band_rad_s: the band's SD, rad/s.
    """

    def __init__(self, rest_rate_rad_s: float, update_s: float, band_rad_s: float = 0.0
                 ) -> None:
        self.rest_rate_rad_s = rest_rate_rad_s
        self.update_s = update_s
        self.band_rad_s = band_rad_s
        self._moving_s: list[float] | None = None
        """The last updates at which the roll rate was over the rest rate with probability
        0.84, 0.5 and 0.16 (s, input clock)."""

    def update(self, t_s: float, omega_rad_s: float, omega_sd_rad_s: float) -> None:
        """The filtered roll rate and its SD (rad/s) at the update ``t_s`` (s)."""
        sd = math.hypot(omega_sd_rad_s, self.band_rad_s)
        over = float(ndtr((abs(omega_rad_s) - self.rest_rate_rad_s) / max(sd, 1e-9)))
        if self._moving_s is None:
            self._moving_s = [t_s, t_s, t_s]
        for i, level in enumerate((0.84, 0.5, 0.16)):
            if over >= level:
                self._moving_s[i] = t_s

    def rest(self) -> tuple[float, float]:
        """The time of rest and its SD (s, input clock). Raises ValueError before the
        first update."""
        if self._moving_s is None:
            raise ValueError("no update yet")
        surely, median, maybe = self._moving_s
        return median, math.hypot(0.5 * (maybe - surely), self.update_s / math.sqrt(12))
