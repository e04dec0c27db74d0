"""What the roll angles say besides their values: whether they come at quarter-roll steps,
the interval the roll is in between two steps, and whether the vehicle is still.

Video analysis may give the total roll angle only where it crosses a multiple of a quarter
roll (every angle within `STEP_TOLERANCE_RAD` of one: quarter-roll steps); digitised graphs
give it at regular times. Between two steps the roll is past the last one and short of the
next; the estimator censors the particles' roll angle to short of the next
(`RollAngles.interval`), since a vehicle may rock back below the last step at the end.

Stillness (`RollAngles.still_probability`): the probability that the vehicle rolls at under
the rest rate, which `fit.online.predict` asks of the particles at their model's rest when no
roll rate is measured.

- Angles at regular times: from the slope of a least-squares line through the angles of the
  last `window_s` and its SD for their reading error; fewer than three angles in the window
  say nothing (1).
- Quarter-roll steps carry no slope, only that the next step has not come: since the last
  step, Δt s ago, the vehicle has rolled less than a quarter roll, so its mean roll rate is
  under a quarter roll / Δt. With every rate up to that equally likely, the probability that
  it is under the rest rate is rest rate · Δt / quarter roll (at most 1): a still vehicle and
  one creeping at the rest rate look the same for 9 s at 10 deg/s.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from scipy.special import ndtr

from fit.online.config import time_slack_s

QUARTER_RAD = math.pi / 2
"""A quarter roll, rad: the spacing of quarter-roll video angles."""
STEP_TOLERANCE_RAD = math.radians(0.5)
"""Roll angles all within this of a multiple of a quarter roll are quarter-roll steps."""


class RollAngles:
    """The roll angles seen (s on the input clock, rad, in the roll direction).

    Args:
        window_s: the angles at regular times that say whether the vehicle is still: those
            of the last this long, s.
        rest_rate_rad_s: the roll rate under which the vehicle is still, rad/s.
        angle_sd_rad: an angle's reading error, rad.
    """

    def __init__(self, window_s: float, rest_rate_rad_s: float, angle_sd_rad: float) -> None:
        self.window_s = window_s
        self.rest_rate_rad_s = rest_rate_rad_s
        self.angle_sd_rad = angle_sd_rad
        self.last_rad: float | None = None
        self._on_steps: bool | None = None
        self._window: deque[tuple[float, float]] = deque()
        self._last_s = -math.inf

    @property
    def stepped(self) -> bool:
        """Every angle so far (at least one) was at a quarter-roll step."""
        return bool(self._on_steps)

    def note(self, angle_rad: float) -> None:
        """An angle seen before roll initiation: it counts for `stepped` and `last_rad`."""
        steps = angle_rad / QUARTER_RAD
        on_step = abs(steps - round(steps)) * QUARTER_RAD <= STEP_TOLERANCE_RAD
        self._on_steps = on_step and self._on_steps is not False
        self.last_rad = angle_rad

    def add(self, t_s: float, angle_rad: float) -> None:
        """An angle used after roll initiation: as `note`, and for stillness."""
        self.note(angle_rad)
        self._window.append((t_s, angle_rad))
        self._last_s = t_s

    def interval(self) -> tuple[float, float] | None:
        """Quarter-roll steps: the roll angle now lies short of the next step (rad: from
        −inf; the last step's own angle says where the roll was then, and a vehicle may
        rock back below it); None for other angles, or none yet."""
        if not self.stepped or self.last_rad is None:
            return None
        return -math.inf, self.last_rad + QUARTER_RAD

    def still_probability(self, t_s: float) -> float:
        """P(the roll rate at ``t_s`` is below the rest rate), from the angles (module
        docstring); 1 when they say nothing."""
        cutoff = t_s - self.window_s - 1e-9 - time_slack_s(t_s)
        while self._window and self._window[0][0] < cutoff:
            self._window.popleft()
        if self.stepped:
            since = t_s - self._last_s
            return min(1.0, self.rest_rate_rad_s * since / QUARTER_RAD) if since >= 0 else 0.0
        if len(self._window) < 3:
            return 1.0
        t = np.array([a[0] for a in self._window])
        y = np.array([a[1] for a in self._window])
        dt = t - t.mean()
        spread = float(np.dot(dt, dt))
        if spread <= 0:
            return 1.0
        slope = float(np.dot(dt, y - y.mean())) / spread
        sd = self.angle_sd_rad / math.sqrt(spread)
        lim = self.rest_rate_rad_s
        return float(ndtr((lim - slope) / sd) - ndtr((-lim - slope) / sd))
