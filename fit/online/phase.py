"""The published phase: the most probable one, with hysteresis.

The particles give each phase a probability (`fit.online.predict.Prediction`); the label
changes only when another phase's probability exceeds the current one's by
`Tuning.phase_margin`, so that the label does not flicker where two phases are about equally
likely; rest, in addition, only once it has led so for `Tuning.rest_hold_s` (a rocking
vehicle's roll rate passes through zero without it being at rest). Any phase may follow any
other: a roll that resumes after rest was declared takes the label back to rolling.

What roll angles say about rest (`AngleStillness`): whether the angles of the last
`Tuning.rest_hold_s` roll at under `Tuning.rest_rate_rad_s`, which `fit.online.predict` asks
of the particles at their model's rest when no roll rate is measured.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np
from scipy.special import ndtr

from fit.model import Phase

QUARTER_RAD = math.pi / 2
"""A quarter roll, rad: the spacing of quarter-roll video angles."""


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


class AngleStillness:
    """What the roll angles say about rest: the probability that the vehicle rolls at under
    `rest_rate_rad_s` (rad/s).

    Angles read at regular times (digitised): from the slope of a least-squares line through
    the angles of the last `window_s` and its SD for a reading error of `angle_sd_rad` (rad);
    fewer than three angles in the window say nothing (1).

    Quarter-roll steps (video) carry no slope, only that the next step has not come: since
    the last step, Δt s ago, the vehicle has rolled less than a quarter roll, so its mean
    roll rate is under a quarter roll / Δt. With every rate up to that equally likely, the
    probability that it is under the rest rate is rest rate · Δt / quarter roll (at most 1):
    a still vehicle and one creeping at the rest rate look the same for 9 s.
    """

    def __init__(self, window_s: float, rest_rate_rad_s: float, angle_sd_rad: float) -> None:
        self.window_s = window_s
        self.rest_rate_rad_s = rest_rate_rad_s
        self.angle_sd_rad = angle_sd_rad
        self._angles: deque[tuple[float, float]] = deque()
        self._last_s = -math.inf

    def add(self, t_s: float, angle_rad: float) -> None:
        """A roll angle used by the estimator (s on the input clock, rad)."""
        self._angles.append((t_s, angle_rad))
        self._last_s = t_s

    def probability(self, t_s: float, stepped: bool) -> float:
        """P(the roll rate at ``t_s`` is below the rest rate); ``stepped``: the angles are
        quarter-roll steps."""
        if stepped:
            since = t_s - self._last_s
            return min(1.0, self.rest_rate_rad_s * since / QUARTER_RAD) if since >= 0 else 0.0
        while self._angles and self._angles[0][0] < t_s - self.window_s - 1e-9:
            self._angles.popleft()
        if len(self._angles) < 3:
            return 1.0
        t = np.array([a[0] for a in self._angles])
        y = np.array([a[1] for a in self._angles])
        dt = t - t.mean()
        spread = float(np.dot(dt, dt))
        if spread <= 0:
            return 1.0
        slope = float(np.dot(dt, y - y.mean())) / spread
        sd = self.angle_sd_rad / math.sqrt(spread)
        lim = self.rest_rate_rad_s
        return float(ndtr((lim - slope) / sd) - ndtr((-lim - slope) / sd))
