"""Whether a measured roll rate's trend keeps the vehicle still.

A vehicle at rest has neither a roll rate nor a roll acceleration. One that rocks back off a
face, or balances on an edge, comes to a roll rate of zero and is carried on through it by
gravity: on the physics tests such a turning point can keep the roll rate under the rest
rate for longer than the rest hold (`Tuning.rest_hold_s`), so the particles, which judge the
roll rate now, find the vehicle at rest while its roll rate is still gaining. The trend of
the roll rate over the hold tells the two apart.

`RateStillness.still_probability` fits a straight line (least squares) to the roll-rate
samples of the last ``window_s`` and gives the probability that the line's value
``horizon_s`` on is within ± the rest rate, for the line's uncertainty there (from its
residual scatter: the sensor's noise and whatever the vehicle's rocking adds). The samples
are kept as sums per update interval, and the window's as running sums, so an update costs
the same at any sample rate and window. The estimator lets it hold back only the declaration
of rest, not the hold's start (`fit.online.phase.PhaseLabel`), so that a vehicle which has
stopped is declared at rest as soon as without it. `line_still_probability` is the same
judgement on arrays, which `ingest.events` makes of a whole record's candidate rests.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.special import ndtr

from fit.online.config import time_slack_s

Values = npt.NDArray[np.float64] | float
"""A number, or an array of them."""
_Sums = tuple[int, float, float, float, float, float]
"""Of some samples (u: their time less a reference, s; ω, rad/s): n, Σu, Σω, Σu², Σuω, Σω²."""
ZERO: _Sums = (0, 0.0, 0.0, 0.0, 0.0, 0.0)
REBUILD_AFTER = 512
"""The running sums are summed afresh from the intervals after this many are let go, so that
the rounding of adding and taking away does not build up over a long record."""


def _plus(a: _Sums, b: _Sums, sign: int = 1) -> _Sums:
    """``a`` + ``sign`` · ``b``, term by term."""
    return (a[0] + sign * b[0], a[1] + sign * b[1], a[2] + sign * b[2], a[3] + sign * b[3],
            a[4] + sign * b[4], a[5] + sign * b[5])


def _shifted(sums: _Sums, off_s: float) -> _Sums:
    """``sums`` about a reference ``off_s`` s later (u → u + off)."""
    n, su, sw, suu, suw, sww = sums
    return (n, su + n * off_s, sw, suu + 2 * off_s * su + n * off_s * off_s, suw + off_s * sw,
            sww)


def line_still_probability(n: Values, mean_u: Values, mean_w: Values, sxx: Values,
                           sxw: Values, sww: Values, horizon_s: float,
                           rest_rate_rad_s: float) -> Values:
    """P(a least-squares line through n roll rates w (rad/s) at times u (s, about the moment
    asked; ``mean_u``, ``mean_w`` their means, ``sxx`` = Σ(u − ū)², ``sxw`` = Σ(u − ū)(w −
    w̄), ``sww`` = Σ(w − w̄)²) is within ± ``rest_rate_rad_s`` ``horizon_s`` after that
    moment), for the line's uncertainty there: the SD of its value from the residual scatter.
    Elementwise on arrays; n ≥ 3 and sxx > 0."""
    slope = sxw / sxx
    sse = np.maximum(sww - slope * sxw, 0.0)
    ahead = horizon_s - mean_u
    value = mean_w + slope * ahead
    sd = np.sqrt(sse / (n - 2) * (1.0 / n + ahead * ahead / sxx))
    inside = np.abs(value) < rest_rate_rad_s
    safe = np.where(sd > 0, sd, 1.0)
    p = ndtr((rest_rate_rad_s - value) / safe) - ndtr((-rest_rate_rad_s - value) / safe)
    return np.where(sd > 0, p, inside.astype(float))


class RateStillness:
    """The roll-rate samples of the last ``window_s`` (s on the input clock, rad/s).

    Args:
        window_s: the samples the trend is fitted to: those of the last this long, s.
        horizon_s: how far on the trend is carried, s.
        rest_rate_rad_s: the roll rate under which the vehicle is still, rad/s.
    """

    def __init__(self, window_s: float, horizon_s: float, rest_rate_rad_s: float) -> None:
        self.window_s = window_s
        self.horizon_s = horizon_s
        self.rest_rate_rad_s = rest_rate_rad_s
        self._bins: deque[tuple[float, _Sums]] = deque()
        """Per update interval: its end T, s, and its samples' sums about T."""
        self._ref_s = 0.0
        self._total = ZERO
        """The sums of every interval held, about ``_ref_s``."""
        self._dropped = 0

    def add(self, t_s: float, samples: Sequence[tuple[float, float]]) -> None:
        """The roll-rate samples (time s, rate rad/s) of the update interval ending at
        ``t_s``; those older than ``window_s`` before it are let go."""
        self._drop(t_s)
        if not samples:
            return
        su = sw = suu = suw = sww = 0.0
        for t, w in samples:
            u = t - t_s
            su += u
            sw += w
            suu += u * u
            suw += u * w
            sww += w * w
        sums = (len(samples), su, sw, suu, suw, sww)
        if not self._bins:
            self._ref_s, self._total = t_s, ZERO
        self._bins.append((t_s, sums))
        self._total = _plus(self._total, _shifted(sums, t_s - self._ref_s))

    def _drop(self, t_s: float) -> None:
        """Let go of the intervals that ended ``window_s`` or more before ``t_s``."""
        bins, cutoff = self._bins, t_s - self.window_s + 1e-9 + time_slack_s(t_s)
        while bins and bins[0][0] <= cutoff:
            tb, sums = bins.popleft()
            self._total = _plus(self._total, _shifted(sums, tb - self._ref_s), -1)
            self._dropped += 1
        if self._dropped >= REBUILD_AFTER and bins:
            self._ref_s, self._dropped = bins[-1][0], 0
            total = ZERO
            for tb, sums in bins:
                total = _plus(total, _shifted(sums, tb - self._ref_s))
            self._total = total

    def still_probability(self, t_s: float) -> float:
        """P(the line through the roll rates of the last ``window_s`` before ``t_s`` is
        within ± the rest rate ``horizon_s`` after it, `line_still_probability`); 1 where
        they are fewer than 3 or have no spread in time. Lets go of the older samples, as
        `add` does."""
        self._drop(t_s)
        n, su, sw, suu, suw, sww = _shifted(self._total, self._ref_s - t_s)
        if n < 3 or not self._bins:
            return 1.0
        mu, mw = su / n, sw / n
        sxx = suu - n * mu * mu
        if sxx <= 1e-12:
            return 1.0
        return float(line_still_probability(n, mu, mw, sxx, suw - n * mu * mw,
                                            sww - n * mw * mw, self.horizon_s,
                                            self.rest_rate_rad_s))
