"""The streaming estimator: phase and rest predictions while a rollover happens.

Pure Python and numpy (no ROS): the node feeds it samples as they arrive; `rollover estimate`
feeds it a record. It keeps the phase (pre-trip, airborne, sliding, rolling, rest) and, at
every update, predictions of the rest distance df, the total roll angle θf and the rest time
tf, each with a standard deviation:

- before the peak roll rate, from the trip speed (GPS before trip, or given), the roll rate
  and angle at trip, the first-contact time, the roll acceleration measured since first
  contact (from the roll rate, or from roll angles with the given state at trip), and priors
  for f_s (by surface), h1/r and h2/r from the paper's Table 3: prior draws weighted by how well
  they match the measured roll acceleration and any positions since trip (video, digitised),
  each run through the model;
- from the peak on, the kinematic constraint v2 = ω2·r fixes the end of sliding (speed and
  distance at t2 follow from v0, t1, t2 and ω2), and the roll deceleration measured since the
  peak, combined with the prior of h2/r, pins the rolling phase down:
  tf = t2 + ω2/|α2|, θf = θ2 + ω2²/(2|α2|), df = d2 + r·(θf − θ2).

The peak is found as a knot in the roll angle (the roll rate rising before it, falling after),
or from the smoothed roll rate's fall below its running maximum, whichever shows first; from
roll angles alone, by the posterior probability that the knot is past by now, the prior draws'
end of sliding as its prior (`OnlineEstimator._find_peak`). Between sparse roll angles the
estimator moves on with the clock (`OnlineEstimator.tick`, every `OnlineConfig.update_s` in
`run_record`).

Roll rates are positive in the roll direction (found from the data); samples that are NaN,
out of order, duplicated, clipped (at a given limit) or stuck are counted and skipped; where the
roll rate is missing, roll angles (video, integrated) give it by local regression.
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt
from scipy.special import erfc

from fit.fitter import FitError, flatten, take, take_solution
from fit.model import Phase, RolloverParams, Solution, history, solve
from fit.online_full import FullModelSampler, FullPosterior, censored
from fit.paper import first_surface, published_tests
from fit.speed import Priors
from fit.units import G_STANDARD_M_S2, deg_to_rad

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class OnlineConfig:
    """What the estimator is told (SI; times on the input clock).

    Attributes:
        r_m, k_m: the vehicle.
        surface: "pavement" or "dirt" (selects the f_s prior).
        trip_s, first_contact_s, v0_m_s: given where known (else detected / from GPS).
        omega0_rad_s, theta0_rad: the roll rate (in the roll direction) and the roll angle at
            roll initiation, given where known (else from the data).
        clip_rad_s: the roll-rate sensor's range limit (samples at it are clipped), or None.
        update_s: time between two predictions.
        prior_leave_out: Table 3 test ids left out of the prior population (to evaluate the
            estimator on a bag made from a test with priors that test is not part of).
        full_model: from roll angles alone after the peak (no roll rate since it), with
            roll initiation, first contact and the trip speed given, the rolling phase's
            predictions from the full model's posterior (`fit.online_full`), their SDs at
            least the closed form's; False: the closed form only. On the bags it meets every
            criterion, O6 included (the closed form: 20 % off from half-time); on fresh
            synthetic tests from angles it is within 10 % from half-time more often, its
            bands holding about as often (docs/online.md).

    Raises:
        FitError: r_m, k_m or update_s not a positive number, or fewer than 100 prior draws.
    """

    r_m: float
    k_m: float
    surface: str = "pavement"
    trip_s: float | None = None
    first_contact_s: float | None = None
    v0_m_s: float | None = None
    omega0_rad_s: float | None = None
    theta0_rad: float | None = None
    g_m_s2: float = G_STANDARD_M_S2
    clip_rad_s: float | None = None
    update_s: float = 0.01
    trip_angle_rad: float = deg_to_rad(45.0)
    rest_rate_rad_s: float = deg_to_rad(10.0)
    rest_hold_s: float = 0.3
    smooth_s: float = 0.15
    peak_drop_rad_s: float = deg_to_rad(8.0)
    peak_drop_rel: float = 0.015
    contact_dev_rad_s: float = deg_to_rad(15.0)
    prior_draws: int = 4000
    seed: int = 0
    prior_leave_out: tuple[str, ...] = ()
    full_model: bool = True

    def __post_init__(self) -> None:
        for name in ("r_m", "k_m", "update_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise FitError(f"online estimator: {name} must be a positive number, got "
                               f"{value}")
        if self.prior_draws < 100:
            raise FitError(f"online estimator: prior_draws must be at least 100, got "
                           f"{self.prior_draws}")


@dataclass(frozen=True)
class Estimate:
    """One update (SI; times on the input clock).

    ``df_m`` is the predicted rest distance from the trip point, ``thetaf_rad`` the predicted
    total roll angle, ``tf_s`` the predicted time of rest; ``*_sd`` their standard deviations.
    ``f_s``, ``h1_m``, ``h2_m`` are the parameters inferred so far (means).
    """

    t_s: float
    phase: Phase
    df_m: float
    df_sd_m: float
    thetaf_rad: float
    thetaf_sd_rad: float
    tf_s: float
    tf_sd_s: float
    speed_m_s: float
    distance_m: float
    roll_rate_rad_s: float
    roll_angle_rad: float
    f_s: float
    h1_m: float
    h2_m: float
    trip_s: float | None
    first_contact_s: float | None
    peak_s: float | None


@dataclass
class Counters:
    """What the estimator skipped, for diagnostics."""

    nonfinite: int = 0
    out_of_order: int = 0
    duplicate: int = 0
    clipped: int = 0
    stuck: int = 0
    gps_no_fix: int = 0


class OnlineEstimator:
    """Feed samples in time order (out-of-order ones are skipped); read `estimates`."""

    def __init__(self, config: OnlineConfig) -> None:
        self.cfg = config
        self.priors = Priors.from_tests(
            [t for t in published_tests() if t.test_id not in config.prior_leave_out],
            config.surface)
        rng = np.random.default_rng(config.seed)
        n = config.prior_draws
        self._draw_fs = self.priors.f_s.draw(rng, n)
        self._draw_h1 = self.priors.h1_over_r.draw(rng, n) * config.r_m
        self._draw_h2 = self.priors.h2_over_r.draw(rng, n) * config.r_m
        self._rng = rng
        self.counters = Counters()
        self.estimates: list[Estimate] = []
        self._t: list[float] = []
        self._w: list[float] = []
        self._theta: list[float] = []
        self._angle_t: list[float] = []
        self._angle: list[float] = []
        self._gps: deque[tuple[float, float]] = deque(maxlen=50)
        self._positions: list[tuple[float, float]] = []
        self._window: deque[tuple[float, float]] = deque()
        self._window_sum = 0.0
        self._direction = 0
        self._last_t = -np.inf
        self._last_raw = np.nan
        self._same = 0
        self.phase = Phase.PRE_TRIP
        self.trip_s = config.trip_s
        self.first_contact_s = config.first_contact_s
        self.peak_s: float | None = None
        self._peak_w = 0.0
        self._trough_t = -np.inf
        self._clipped: tuple[float, float] | None = None
        self._peak_t = 0.0
        self._w_contact: float | None = None
        self._t2_early = -np.inf
        self._t2_prior: tuple[FloatArray, FloatArray] | None = None
        self._theta2 = 0.0
        self._theta_sd = THETA_SD_RAD
        self._peak_from_angles = False
        self._next_kink_check = -np.inf
        self._next_event_check = -np.inf
        self._w_smooth = 0.0
        self._w0: float | None = None
        self._full_sampler: tuple[tuple[float, ...], FullModelSampler] | None = None
        # (key, posterior, standard normals for the final readings' errors, drawn once per
        # posterior so that estimates do not jitter from tick to tick)
        self._full_cache: tuple[object, FullPosterior | None, FloatArray, FloatArray] | None \
            = None
        self._theta0: float | None = None
        self._quiet_since: float | None = None
        self._rest_s: float | None = None
        self._p_stopped = 0.0  # the share of the after-peak draws at rest by now
        self._next_update = -np.inf

    # ----- input -------------------------------------------------------------------------
    def push_gps_speed(self, t_s: float, speed_m_s: float, fix: bool = True) -> None:
        """A GPS speed sample; used only before roll initiation."""
        if not (np.isfinite(t_s) and np.isfinite(speed_m_s)):
            self.counters.nonfinite += 1
            return
        if not fix:
            self.counters.gps_no_fix += 1
            return
        if self.trip_s is None or t_s < self.trip_s:
            self._gps.append((t_s, speed_m_s))

    def push_position(self, t_s: float, distance_m: float) -> None:
        """A CG position (video analysis, digitised): the distance from the trip point along
        the path, m. Until the peak it weighs the prior draws by how well they match it."""
        if not (np.isfinite(t_s) and np.isfinite(distance_m)):
            self.counters.nonfinite += 1
            return
        if self._positions and t_s <= self._positions[-1][0]:
            self.counters.out_of_order += 1
            return
        self._positions.append((t_s, distance_m))

    def push_roll_angle(self, t_s: float, angle_rad: float) -> list[Estimate]:
        """A roll angle sample (total, from level; REP 103 sign or roll direction)."""
        if not (np.isfinite(t_s) and np.isfinite(angle_rad)):
            self.counters.nonfinite += 1
            return []
        if self._angle_t and t_s <= self._angle_t[-1]:
            self.counters.out_of_order += 1
            return []
        self._angle_t.append(t_s)
        self._angle.append(angle_rad)
        if self._direction == 0 and abs(angle_rad - self._angle[0]) > deg_to_rad(20):
            self._direction = 1 if angle_rad > self._angle[0] else -1
        if self._t and self._t[-1] >= t_s - 0.05:
            return []  # the roll rate is flowing: it drives the updates
        return self._advance(t_s)

    def push_roll_rate(self, t_s: float, rate_rad_s: float) -> list[Estimate]:
        """A roll-rate sample (REP 103, rad/s). Returns the estimates this sample produced."""
        if not (np.isfinite(t_s) and np.isfinite(rate_rad_s)):
            self.counters.nonfinite += 1
            return []
        if t_s < self._last_t:
            self.counters.out_of_order += 1
            return []
        if t_s == self._last_t:
            self.counters.duplicate += 1
            return []
        self._last_t = t_s
        if self.cfg.clip_rad_s is not None and abs(rate_rad_s) >= self.cfg.clip_rad_s:
            self.counters.clipped += 1
            if self.phase == Phase.SLIDING:
                self._clipped = (t_s if self._clipped is None else self._clipped[0], t_s)
            return self._advance(t_s)
        self._same = self._same + 1 if rate_rad_s == self._last_raw else 0
        self._last_raw = rate_rad_s
        if self._same >= 50:
            self.counters.stuck += 1
            return self._advance(t_s)
        if self._direction == 0 and abs(rate_rad_s) > deg_to_rad(30):
            self._direction = 1 if rate_rad_s > 0 else -1
        w = rate_rad_s * (self._direction or 1)
        theta = self._theta[-1] + 0.5 * (w + self._w[-1]) * (t_s - self._t[-1]) if self._t \
            else 0.0
        if self._t and t_s - self._t[-1] > 0.05:
            # a gap: bridge the angle with the video angles if there are any
            angle = self._angle_at(t_s)
            if angle is not None:
                theta = angle
                # the integrated angle now carries the video angle's error (its timing error
                # times the roll rate, for quarter-roll steps)
                near = np.asarray(self._angle[-8:]) * (self._direction or 1)
                err = (abs(w) * VIDEO_TIME_SD_S if _fixed_steps(near) else PEAK_SD_ANGLE_RAD)
                self._theta_sd = float(np.hypot(THETA_SD_RAD, err))
        self._t.append(t_s)
        self._w.append(w)
        self._theta.append(theta)
        # the moving average over `smooth_s`, kept as a running sum
        self._window.append((t_s, w))
        self._window_sum += w
        while self._window[0][0] < t_s - self.cfg.smooth_s:
            self._window_sum -= self._window.popleft()[1]
        return self._advance(t_s)

    def tick(self, t_s: float) -> list[Estimate]:
        """Time passes without a new sample: between sparse roll angles (video, digitised), or
        where the roll rate stops, advance the phase and the predictions to ``t_s`` (the roll
        angle extrapolated along the local roll rate). Nothing before the newest sample."""
        if not np.isfinite(t_s) or t_s <= max(self._angle_t[-1] if self._angle_t else -np.inf,
                                               self._last_t):
            return []
        return self._advance(t_s)

    # ----- state -------------------------------------------------------------------------
    def _angle_at(self, t_s: float) -> float | None:
        if len(self._angle_t) < 2 or not (self._angle_t[0] <= t_s <= self._angle_t[-1] + 0.2):
            return None
        return float(np.interp(t_s, self._angle_t, self._angle)) * (self._direction or 1)

    def _angle_crossing(self, angle_rad: float, fallback: float) -> float:
        """When the roll angles (in the roll direction) first reached ``angle_rad``, linearly
        between samples; the first sample's time if it is past it; ``fallback`` if none is."""
        th = np.asarray(self._angle) * (self._direction or 1)
        above = np.flatnonzero(th >= angle_rad)
        if above.size == 0:
            return fallback
        i = int(above[0])
        if i == 0:
            return float(self._angle_t[0])
        t0, t1 = self._angle_t[i - 1], self._angle_t[i]
        return float(t0 + (angle_rad - th[i - 1]) / (th[i] - th[i - 1]) * (t1 - t0))

    def _next_step(self) -> float | None:
        """Where the roll angles come at fixed steps (quarter-roll video), the next step's
        angle, rad in the roll direction; else None."""
        angles = np.asarray(self._angle[-8:]) * (self._direction or 1)
        if angles.size < 3 or not _fixed_steps(angles):
            return None
        return float(angles[-1] + np.median(np.diff(angles)))

    def _last_step_done(self, thetaf_rad: float) -> bool:
        """Whether the roll angles come at fixed steps and ``thetaf_rad`` (predicted) is less
        than one step past the newest."""
        nxt = self._next_step()
        return nxt is not None and thetaf_rad < nxt

    def _rate_flowing(self, t_s: float) -> bool:
        """Whether roll-rate samples are arriving (the last one less than 50 ms ago)."""
        return bool(self._t) and t_s - self._t[-1] < 0.05

    def _contact_knot(self, t_s: float) -> float | None:
        """First contact from a roll-rate sensor, or None: a knot in the roll angle integrated
        since roll initiation (at most `CONTACT_SEARCH_S` back, resampled at 5 ms), steady roll
        rate before it (θ linear) and a changing one after (θ + d·max(t − τ, 0)²), that beats
        a straight line by `CONTACT_F` times the residual variance (at least
        `CONTACT_SD_RAD`²), `CONTACT_MIN_AFTER_S` or more before ``t_s``."""
        if self.trip_s is None or not self._rate_flowing(t_s):
            return None
        # from 20 ms after roll initiation: a detected one may leave the ramp's last ms in
        i = bisect.bisect_left(self._t, max(self.trip_s + 0.02, t_s - CONTACT_SEARCH_S))
        t = np.asarray(self._t[i:])
        if t.size < 20 or t[-1] - t[0] < 0.06:
            return None
        grid = np.arange(t[-1], t[0], -0.005)[::-1]
        theta = np.interp(grid, t, np.asarray(self._theta[i:]))
        taus = np.arange(grid[0] + 0.02, grid[-1] - CONTACT_MIN_AFTER_S, 0.005)
        fits = _hinge_fits(grid, theta, taus, curved_before=False)
        if fits is None:
            return None
        sse = fits[1]
        sse_line = _poly_sse(grid, theta, 1)
        j = int(np.argmin(sse))
        var = max(float(sse[j]) / max(grid.size - 4, 1), CONTACT_SD_RAD**2)
        return float(taus[j]) if sse_line - float(sse[j]) > CONTACT_F * var else None

    def _recent_rate(self, t_s: float, span_s: float, fallback: float) -> float:
        """The mean roll rate of the last ``span_s`` (at least 5 samples), else ``fallback``."""
        if not self._rate_flowing(t_s):
            return fallback
        i = bisect.bisect_left(self._t, t_s - span_s)
        return float(np.mean(self._w[i:])) if len(self._t) - i >= 5 else fallback

    def _ramp_end(self, t_s: float) -> float:
        """When the roll rate, levelled at ``t_s``, last was `LEVEL_TOL_RAD_S` or more below
        its level (the mean of the last `LEVEL_WINDOW_S`), searched back at most 0.5 s; else
        the start of that window. The end of the tripping ramp: roll initiation, s."""
        level = self._recent_rate(t_s, LEVEL_WINDOW_S, 0.0)
        i = bisect.bisect_left(self._t, t_s - 0.5)
        below = np.flatnonzero(np.asarray(self._w[i:]) < level - LEVEL_TOL_RAD_S)
        return float(self._t[i + below[-1]]) if below.size else t_s - LEVEL_WINDOW_S

    def _levelled(self, t_s: float) -> bool:
        """Whether the roll rate of the last `LEVEL_WINDOW_S` is level: its fitted slope under
        `LEVEL_RAD_S2` in magnitude."""
        i = bisect.bisect_left(self._t, t_s - LEVEL_WINDOW_S)
        if len(self._t) - i < 10:
            return False
        slope, _ = _slope(np.asarray(self._t[i:]), np.asarray(self._w[i:]))
        return abs(slope) < LEVEL_RAD_S2

    def _rate_now(self, t_s: float) -> tuple[float, float] | None:
        """(roll rate, roll angle) at t_s: the smoothed roll rate where recent, else from the
        roll angles by local regression (with fewer than 3 of them since roll initiation, the
        given state there, as if airborne)."""
        if self._rate_flowing(t_s):
            return self._window_sum / len(self._window), self._theta[-1]
        if len(self._angle_t) >= 3:
            ta = np.asarray(self._angle_t)
            keep = ta >= ta[-1] - 0.35
            if keep.sum() < 3:
                keep[-3:] = True
            th = np.asarray(self._angle)[keep] * (self._direction or 1)
            slope = float(np.polyfit(ta[keep] - ta[-1], th, 1)[0])
            # between samples (`tick`), the angle carried on along that roll rate
            ahead = min(max(t_s - ta[-1], 0.0), EXTRAPOLATE_MAX_S)
            angle = float(th[-1]) + max(slope, 0.0) * ahead
            nxt = self._next_step()
            # at fixed steps (quarter-roll video): short of the next step, not yet come
            return slope, angle if nxt is None else min(angle, nxt)
        cfg = self.cfg
        if (self.trip_s is not None and t_s >= self.trip_s and cfg.omega0_rad_s is not None
                and cfg.theta0_rad is not None
                and (self.phase <= Phase.AIRBORNE or self._angle_t)):
            # too few angles yet: the given state at roll initiation, carried on as airborne
            return cfg.omega0_rad_s, cfg.theta0_rad + cfg.omega0_rad_s * (t_s - self.trip_s)
        return None

    def _advance(self, t_s: float) -> list[Estimate]:
        now = self._rate_now(t_s)
        if now is None:
            return []
        w, theta = now
        self._w_smooth = w
        cfg = self.cfg
        if self.phase == Phase.PRE_TRIP:
            if self.trip_s is None and theta >= cfg.trip_angle_rad:
                if not self._rate_flowing(t_s):
                    # from roll angles: where they crossed the trip angle (the first angle if
                    # it is past it already: digitised graphs begin at roll initiation)
                    self.trip_s = self._angle_crossing(cfg.trip_angle_rad, t_s)
                elif theta >= TRIP_ANGLE_MAX_RAD:
                    self.trip_s = t_s
                elif t_s >= self._next_event_check:  # every 2 ms, not every sample
                    self._next_event_check = t_s + 0.002
                    if self._levelled(t_s):
                        # roll initiation: the roll rate has stopped rising (the tripping is
                        # over, the vehicle airborne at a steady roll rate); before, the angle
                        # passed 45° on the tripping ramp and the rest of the ramp passed for
                        # first contact
                        self.trip_s = self._ramp_end(t_s)
            if self.trip_s is not None and t_s >= self.trip_s:
                self.phase = Phase.AIRBORNE
                self._w0, self._theta0 = self._recent_rate(t_s, LEVEL_WINDOW_S, w), theta
                if cfg.omega0_rad_s is not None:
                    self._w0 = cfg.omega0_rad_s
                if cfg.theta0_rad is not None:
                    self._theta0 = cfg.theta0_rad
        if self.phase == Phase.AIRBORNE:
            if self._w0 is None:
                self._w0 = w
            # first contact: the mean roll rate of the last `CONTACT_WINDOW_S` off its airborne
            # value (not the 0.15 s smoothed rate: it lags), or, mostly sooner, a knot in the
            # integrated angle (`_contact_knot`); checked every 5 and 20 ms, not at every
            # sample of a 10 kHz stream
            if self.first_contact_s is None and t_s >= self._next_event_check:
                self._next_event_check = t_s + 0.005
                w_recent = self._recent_rate(t_s, CONTACT_WINDOW_S, w)
                if abs(w_recent - self._w0) > max(cfg.contact_dev_rad_s, 0.05 * self._w0):
                    self.first_contact_s = t_s - (0.5 * CONTACT_WINDOW_S
                                                  if self._rate_flowing(t_s) else 0.0)
            if self.first_contact_s is None and t_s >= self._next_kink_check:
                self._next_kink_check = t_s + 0.02
                self.first_contact_s = self._contact_knot(t_s)
            if self.first_contact_s is not None and t_s >= self.first_contact_s:
                self.phase = Phase.SLIDING
        if self.phase == Phase.SLIDING:
            if self._w_contact is None:
                self._w_contact = w
            if w > self._peak_w:
                self._peak_w, self._peak_t = w, t_s
            elif w < 0.8 * self._peak_w:
                # a fall well below the running maximum without a peak before it (the roll
                # nearly stopping after landing, as in the paper's S0): start over from here
                self._peak_w, self._peak_t = w, t_s
                if self._rate_flowing(t_s):
                    # and search for the knot after it (from a roll-rate sensor only: rates
                    # from sparse angles scatter too much for it)
                    self._trough_t = t_s
            if t_s >= self._next_kink_check and t_s - (self.first_contact_s or t_s) > 0.15:
                self._next_kink_check = t_s + 0.02
                found = self._find_peak(t_s)
                if found is not None:
                    self.phase = Phase.ROLLING
                    self.peak_s, self._peak_w, self._theta2 = found
                    self._peak_from_angles = not self._rate_flowing(t_s)
        elif self.phase == Phase.ROLLING:
            # from roll angles the rate is already a regression over 0.35 s: hold less
            hold = cfg.rest_hold_s if self._rate_flowing(t_s) else 0.1
            if w < cfg.rest_rate_rad_s:
                self._quiet_since = self._quiet_since if self._quiet_since is not None else t_s
                if t_s - self._quiet_since >= hold - 1e-6:
                    self.phase, self._rest_s = Phase.REST, t_s
            else:
                self._quiet_since = None
            last = self.estimates[-1] if self.estimates else None
            if (last is not None and last.phase == Phase.ROLLING and last.tf_s <= t_s
                    and w < REST_NEAR * cfg.rest_rate_rad_s):
                # the rolling phase's own prediction says it has ended and the roll rate is
                # nearly down: at rest (the hold above lags by its length)
                self.phase, self._rest_s = Phase.REST, t_s
            elif (last is not None and last.phase == Phase.ROLLING
                  and (last.tf_s <= t_s or (self._p_stopped >= 0.5 and self._overdue(t_s)))
                  and not self._rate_flowing(t_s) and self._last_step_done(last.thetaf_rad)):
                # roll angles at fixed steps only: less than a step left to roll, no more
                # angles will come, and past the predicted rest time or, with the next angle
                # overdue, more than half the draws at rest by now (the mean rest time of
                # draws carried on from a fit past the newest angle stays ahead of the clock:
                # before, such a roll stayed "rolling" until the data ended)
                self.phase, self._rest_s = Phase.REST, t_s
        if t_s < self._next_update:
            return []
        self._next_update = t_s + cfg.update_s
        est = self._predict(t_s, w, theta)
        self.estimates.append(est)
        return [est]

    def _find_peak(self, t_s: float) -> tuple[float, float, float] | None:
        """The peak roll rate, once the data show it. Returns (t2, ω2, θ2) or None.

        With a roll rate, whichever shows first of:
        - a knot in the roll angle (`_hinge_peak`) over the integrated roll rate (impact bursts
          integrate to nothing) resampled at 10 ms, not earlier than the prior's early end of
          sliding (`PEAK_PRIOR_QUANTILE`);
        - the roll rate smoothed over `smooth_s` fallen below its running maximum since first
          contact by `peak_drop_rad_s` or `peak_drop_rel` (having risen above its value at
          contact first); the peak put half the smoothing window before the maximum.
        After the roll rate clipped at the sensor's limit since contact: once it is back below
        the limit, in the middle of the clipped stretch.
        Without one: from the roll-angle samples (video, digitised), `_angle_peak`, or as a
        last resort a knot of the right shape `PEAK_LATE_AFTER_S` back."""
        start = max(self.first_contact_s or -np.inf, t_s - PEAK_WINDOW_S, self._trough_t)
        if self._rate_flowing(t_s) and self._clipped is not None and self.cfg.clip_rad_s:
            if self._w_smooth < self.cfg.clip_rad_s - self.cfg.peak_drop_rad_s:
                # the roll rate back below the sensor's limit after clipping since contact:
                # the peak was in the clipped stretch (put in its middle, ω2 at the limit)
                t2 = 0.5 * (self._clipped[0] + self._clipped[1])
                return t2, self.cfg.clip_rad_s, self._theta_at(t2, self._theta[-1])
            return None
        if self._rate_flowing(t_s):
            i = bisect.bisect_left(self._t, start)
            t = np.asarray(self._t[i:])
            if t.size >= 2 and t[-1] - t[0] >= 0.2:
                grid = np.arange(t[-1], t[0], -0.01)[::-1]
                theta = np.interp(grid, t, np.asarray(self._theta[i:]))
                found = self._hinge_peak(grid, theta, PEAK_SD_RATE_RAD, PEAK_CORR_RATE,
                                         PEAK_MIN_AFTER_RATE_S, self._t2_early,
                                         PEAK_MAX_AFTER_RATE_S)
                if found is not None:
                    return found
            risen = self._peak_w > 1.05 * (self._w_contact or 0.0)
            if risen and self._peak_w - self._w_smooth > max(
                    self.cfg.peak_drop_rad_s, self.cfg.peak_drop_rel * self._peak_w):
                t2 = self._peak_t - 0.5 * self.cfg.smooth_s
                return t2, self._peak_w, self._theta_at(t2, self._theta[-1])
            return None
        ta = np.asarray(self._angle_t)
        sel = ta >= start
        if sel.sum() < PEAK_MIN_ANGLES:
            return None
        t, theta = ta[sel], np.asarray(self._angle)[sel] * (self._direction or 1)
        found = self._angle_peak(t, theta, t_s)
        if found is None and t.size >= PEAK_MIN_ANGLES + 2:
            # the last resort for sparse, scattered angles: a knot of the right shape a while
            # back, however weak
            kink = _hinge_angle(t, theta, PEAK_LATE_AFTER_S, min_turn=0.0)
            if kink is not None and self._prior_before(kink.tau_s) >= PEAK_LATE_PRIOR:
                # (not a knot the prior draws put before nearly all their ends of sliding)
                found = (kink.tau_s, kink.rate_rad_s, kink.angle_rad)
        return found

    def _prior_before(self, t_s: float) -> float:
        """The prior draws' probability (weighted) that sliding ended before ``t_s``."""
        if self._t2_prior is None:
            return 1.0
        t2s, w = self._t2_prior
        return float(np.sum(w[t2s < t_s]))

    def _angle_peak(self, t: FloatArray, theta: FloatArray, now_s: float
                    ) -> tuple[float, float, float] | None:
        """The peak from sparse roll angles (rad, s): the posterior probability that the knot
        of the roll rate lies before ``now_s`` (at or after the newest sample; knots after the
        newest sample have the likelihood of no knot), from the prior draws' end of sliding
        (each smoothed by `PEAK_PRIOR_SMOOTH_S`) and the likelihood of each knot on a 10 ms grid
        (the C¹ piecewise-quadratic fit; a knot whose fit does not rise before and fall after
        counts as no knot), the residual SD at least `PEAK_SD_ANGLE_RAD` (for angles at fixed
        steps, at least the roll rate times `VIDEO_TIME_SD_S`). At `PEAK_POSTERIOR` or more:
        the knot at the posterior median. Returns (t2, ω2, θ2)."""
        if self._t2_prior is None:
            return None
        taus = np.arange(t[0] + 0.1, t[-1] - 0.005, 0.01)
        fits = _hinge_fits(t, theta, taus)
        if fits is None:
            return None
        coef, sse = fits
        sse_one = _poly_sse(t, theta, 2)
        shaped = (2 * coef[:, 2] > PEAK_MIN_RISE_RAD_S2) & (
            2 * (coef[:, 2] + coef[:, 3]) < -PEAK_MIN_RISE_RAD_S2)
        sse = np.where(shaped, sse, sse_one)
        floor = _angle_floor(t, theta)
        var = max(float(sse.min()) / max(t.size - 5, 1), floor**2)
        ref = min(float(sse.min()), sse_one)
        like = np.exp(-0.5 * (sse - ref) / var)
        like_none = np.exp(-0.5 * (sse_one - ref) / var)
        t2s, w = self._t2_prior
        h = PEAK_PRIOR_SMOOTH_S
        dens = np.sum(w[None, :] * np.exp(-0.5 * ((taus[:, None] - t2s[None, :]) / h) ** 2),
                      axis=1) / (h * np.sqrt(2 * np.pi)) * 0.01

        def prior_after(x: FloatArray) -> FloatArray:  # the prior mass after each time x
            return np.asarray(np.sum(
                w[None, :] * 0.5 * erfc((x[:, None] - t2s[None, :]) / (h * np.sqrt(2))), axis=1),
                dtype=np.float64)

        # knots between the newest sample and now: no data on them (the likelihood of no knot)
        gap_t = np.arange(t[-1], max(now_s, t[-1]) + 0.005, 0.005)
        after = prior_after(gap_t)
        gap = (after[0] - after) * like_none  # the posterior mass in [t[-1], gap_t]
        post = dens * like
        total = float(post.sum())
        passed = total + float(gap[-1])
        if passed / (total + float(after[0]) * like_none) < PEAK_POSTERIOR:
            return None
        if total >= 0.5 * passed:  # the posterior median among the knots the data test
            j = min(int(np.searchsorted(np.cumsum(post), 0.5 * passed)), taus.size - 1)
            return float(taus[j]), float(coef[j, 1]), float(coef[j, 0])
        # the median after the newest sample: the roll rate and angle of one parabola there
        t2 = float(gap_t[min(int(np.searchsorted(gap, 0.5 * passed - total)), gap_t.size - 1)])
        one = np.polyfit(t - t[-1], theta, 2)
        return t2, float(np.polyval(np.polyder(one), t2 - t[-1])), float(
            np.polyval(one, t2 - t[-1]))

    @staticmethod
    def _hinge_peak(t: FloatArray, theta: FloatArray, floor: float, corr: float,
                    min_after: float, earliest: float, max_after: float = np.inf
                    ) -> tuple[float, float, float] | None:
        """A knot in the roll angle θ(t) (rad, s) taken for the peak: the best C¹ piecewise-
        quadratic fit rising before the knot and falling after it (by `PEAK_MIN_RISE_RAD_S2`),
        explaining the angles better than one parabola by `PEAK_F` times the residual variance
        (at least ``floor``², times ``corr`` samples per independent residual), the knot
        ``min_after`` to ``max_after`` before the last sample and not before ``earliest``.
        Returns (t2, ω2, θ2) or None."""
        kink = _hinge_angle(t, theta, min_after, max_after, PEAK_MIN_RISE_RAD_S2)
        if kink is None:
            return None
        var = max(kink.sse / max(t.size - 5, 1), floor**2) * corr
        if kink.sse_one - kink.sse > PEAK_F * var and kink.tau_s >= earliest:
            return kink.tau_s, kink.rate_rad_s, kink.angle_rad
        return None

    def _theta_at(self, t_s: float, fallback: float) -> float:
        if self._t and self._t[0] <= t_s <= self._t[-1] and len(self._t) > 1:
            return float(np.interp(t_s, self._t, self._theta))
        angle = self._angle_at(t_s)
        return angle if angle is not None else fallback

    @property
    def trip_speed_assumed(self) -> bool:
        """True while the predictions use `ASSUMED_V0_M_S`: no trip speed was given, no GPS
        speed came before trip (the node's GPS diagnostic says so) and too few positions came
        after it (`trip_speed_from_positions`)."""
        return (self.cfg.v0_m_s is None and not self._gps
                and self.trip_speed_from_positions is None)

    @property
    def trip_speed_from_positions(self) -> float | None:
        """The trip speed from the positions of the first `POSITION_SPEED_SPAN_S` after roll
        initiation (m/s), where neither a given one nor GPS has it: the fit d ≈ d0 + v0·s −
        c·max(s − s1, 0)²/2, s from roll initiation, s1 at first contact (steady speed while
        airborne, a steady deceleration since); at least 3 positions, else None."""
        if self.cfg.v0_m_s is not None or self._gps or self.trip_s is None:
            return None
        trip = self.trip_s
        pos = np.asarray([p for p in self._positions
                          if trip <= p[0] <= trip + POSITION_SPEED_SPAN_S]).reshape(-1, 2)
        if pos.shape[0] < 3:
            return None
        s = pos[:, 0] - trip
        s1 = 0.0 if self.first_contact_s is None else max(self.first_contact_s - trip, 0.0)
        design = np.stack([np.ones_like(s), s, -0.5 * np.maximum(s - s1, 0.0) ** 2], axis=1)
        coef = np.linalg.lstsq(design, pos[:, 1], rcond=None)[0]
        v0 = float(coef[1])
        return v0 if v0 > 0 else None

    def _v0(self) -> tuple[float, bool]:
        """The trip speed the predictions use (m/s): given, else GPS before trip, else from the
        positions after it, else `ASSUMED_V0_M_S`; and whether it is that assumed one (as
        `trip_speed_assumed`, with the positions fitted once)."""
        if self.cfg.v0_m_s is not None:
            return self.cfg.v0_m_s, False
        if self._gps:
            arr = np.asarray(self._gps)
            last = arr[arr[:, 0] >= arr[-1, 0] - 0.5]
            return float(np.mean(last[:, 1])), False
        from_positions = self.trip_speed_from_positions
        return ((ASSUMED_V0_M_S, True) if from_positions is None else (from_positions, False))

    # ----- prediction --------------------------------------------------------------------
    def _predict(self, t_s: float, w: float, theta: float) -> Estimate:
        v0, assumed = self._v0()
        trip = self.trip_s
        w0 = self._w0 if self._w0 is not None else w
        th0 = self._theta0 if self._theta0 is not None else theta
        t1_rel = (self.first_contact_s - trip) if (self.first_contact_s is not None and
                                                  trip is not None) else float(
            self.priors.t1_s.quantile(0.5))
        nan = float("nan")
        if trip is None or self.phase == Phase.PRE_TRIP:
            return Estimate(t_s, self.phase, nan, nan, nan, nan, nan, nan, v0, 0.0, w, theta,
                            nan, nan, nan, trip, self.first_contact_s, None)
        if self.peak_s is not None:
            draws, speed, distance = self._after_peak(t_s, trip, v0, assumed, t1_rel, theta)
            wts = draws.pop("w")
            h1 = nan
        else:
            params, weights = self._draws_before_peak(v0, w0, th0, t1_rel)
            sol = solve(params, invalid="mask")
            if not assumed:
                weights = self._position_weights(t_s, trip, sol, weights)
            ok = sol.valid & (weights > 0)
            if not ok.any():
                return Estimate(t_s, self.phase, nan, nan, nan, nan, nan, nan, v0, nan, w,
                                theta, nan, nan, nan, trip, self.first_contact_s, None)
            wts = weights[ok] / weights[ok].sum()
            draws = {"df": sol.df_m[ok], "thf": sol.thetaf_rad[ok], "tf": sol.tf_s[ok],
                     "f_s": self._draw_fs[ok], "h2": self._draw_h2[ok]}
            h1 = float(np.sum(wts * self._draw_h1[ok]))
            self._t2_prior = (trip + sol.t2_s[ok], wts)
            order = np.argsort(sol.t2_s[ok])
            k = int(np.searchsorted(np.cumsum(wts[order]), PEAK_PRIOR_QUANTILE))
            self._t2_early = trip + float(sol.t2_s[ok][order][min(k, order.size - 1)])
            best = int(np.flatnonzero(ok)[np.argmax(weights[ok])])
            one = solve(take(flatten(params, weights.shape), np.array(best)))
            h = history(one, np.array(min(max(t_s - trip, 0.0), float(one.tf_s))))
            speed, distance = float(h.v_m_s), float(h.d_m)

        def stat(x: FloatArray) -> tuple[float, float]:
            return _weighted_mean_sd(x, wts)

        df, df_sd = stat(draws["df"])
        thf, thf_sd = stat(draws["thf"])
        tf, tf_sd = stat(draws["tf"])
        if self.phase == Phase.REST:
            nxt = self._missing_step(t_s)
            if nxt is not None:
                # quarter-roll video: at rest between the newest step and the next, where
                # the censored draws say (not the angle carried on along the roll rate)
                thf = min(max(thf, self._angle_rolled(-1)), nxt)
                thf_sd = max(thf_sd, deg_to_rad(5.0))
            else:
                thf, thf_sd = max(theta, thf), min(thf_sd, deg_to_rad(5.0))
            speed = 0.0
            if not self._rate_flowing(t_s):
                w = 0.0  # from roll angles: at rest, not the last regression slope carried on
        return Estimate(t_s, self.phase, df, df_sd, thf, thf_sd, trip + tf, tf_sd, speed,
                        distance, w, theta, stat(draws["f_s"])[0], h1, stat(draws["h2"])[0],
                        trip, self.first_contact_s, self.peak_s)

    def _draws_before_peak(self, v0: float, w0: float, th0: float, t1_rel: float
                           ) -> tuple[RolloverParams, FloatArray]:
        cfg = self.cfg
        r, k, g = cfg.r_m, cfg.k_m, cfg.g_m_s2
        weights = np.ones(self._draw_fs.size)
        measured = self._sliding_acceleration()
        if measured is not None:
            slope, sd = measured
            alpha_model = g / k**2 * (self._draw_fs * r - self._draw_h1)
            scale = np.hypot(sd, 0.15 * abs(slope) + deg_to_rad(30.0))
            weights = np.exp(-0.5 * ((alpha_model - slope) / scale) ** 2)
        params = RolloverParams(r_m=r, k_m=k, v0_m_s=v0, omega0_rad_s=max(w0, 1e-3),
                                theta0_rad=th0, t1_s=max(t1_rel, 0.0), f_s=self._draw_fs,
                                h1_m=self._draw_h1, h2_m=self._draw_h2, g_m_s2=g)
        return params, weights

    def _position_weights(self, t_s: float, trip: float, sol: Solution,
                          weights: FloatArray) -> FloatArray:
        """``weights`` times the likelihood of the positions since roll initiation under each
        valid draw (each position's error `POSITION_SD_M` and `POSITION_REL` of its distance,
        for the model's own error and that of the trip speed); invalid draws get 0. Not to be
        called while the trip speed is assumed (the positions would mostly measure the speed
        the draws do not vary); ``weights`` unchanged where even the best draw misses the
        positions by more than `POSITION_MAX_Z` errors on average (the events or the speed are
        off, not the draws)."""
        pos = self._positions_since(trip, t_s)
        ok = sol.valid & (weights > 0)
        if pos.shape[0] == 0 or not ok.any():
            return weights
        idx = np.flatnonzero(ok)
        d_model = history(take_solution(sol, idx), pos[:, 0] - trip).d_m
        sd = np.hypot(POSITION_SD_M, POSITION_REL * pos[:, 1])
        loglik = -0.5 * np.sum(((d_model - pos[None, :, 1]) / sd[None, :]) ** 2, axis=1)
        if -2 * loglik.max() / pos.shape[0] > POSITION_MAX_Z**2:
            return weights
        out = np.zeros_like(weights)
        out[idx] = weights[idx] * np.exp(loglik - loglik.max())
        return out

    def _sliding_acceleration(self) -> tuple[float, float] | None:
        """The roll acceleration since first contact and its standard error (rad/s²): the slope
        of the roll rate (more than 20 samples over 0.1 s; its SE counting one independent
        residual per 50 ms, for impact bursts: with the SE of independent samples, S3's df
        dipped to 0.77 of the measured 0.1 s after contact, now 0.83), else from the roll
        angles since roll initiation (`_angle_acceleration`); None before."""
        contact = self.first_contact_s
        if self.phase != Phase.SLIDING or contact is None:
            return None
        i = bisect.bisect_left(self._t, contact)  # the samples since contact, not all
        if len(self._t) - i > 20 and self._t[-1] - contact > 0.1:
            ts = np.asarray(self._t[i:])
            slope, sd = _slope(ts, np.asarray(self._w[i:]))
            return slope, sd * _burst_inflation(ts)
        return self._angle_acceleration(contact)

    def _angle_acceleration(self, contact: float) -> tuple[float, float] | None:
        """The roll acceleration since ``contact`` from the roll angles (rad/s², its SE): the
        model's shape from roll initiation on, a steady roll rate while airborne and a steady
        roll acceleration since contact, θ ≈ a + b·s + c·max(s, 0)²/2, s = t − contact, fitted
        by weighted least squares: angles at fixed steps (quarter-roll video) carry the
        frame timing error (`VIDEO_TIME_SD_S`) times the roll rate, others `PEAK_SD_ANGLE_RAD`;
        the SE from that error or from the residuals, whichever is larger. The roll angle and
        rate at roll initiation, where given, count as two more observations. Needs angles
        `ANGLE_ALPHA_AFTER_S` or more after contact (2 of them, 1 with both given) and one
        observation more than the three unknowns, else None."""
        ta = np.asarray(self._angle_t)
        start = self.trip_s if self.trip_s is not None else contact - 0.3
        sel = ta >= start
        t, th = ta[sel], np.asarray(self._angle)[sel] * (self._direction or 1)
        s = t - contact
        if t.size == 0 or s[-1] < ANGLE_ALPHA_AFTER_S:
            return None
        design = np.stack([np.ones_like(s), s, 0.5 * np.maximum(s, 0.0) ** 2], axis=1)
        # the given state at roll initiation as two more observations: θ(trip) and ω while
        # airborne (the design's rows at s = trip − contact)
        extra_rows, extra_obs, extra_sd = [], [], []
        cfg = self.cfg
        if cfg.theta0_rad is not None and self.trip_s is not None:
            extra_rows.append([1.0, self.trip_s - contact, 0.0])
            extra_obs.append(cfg.theta0_rad)
            extra_sd.append(GIVEN_ANGLE_SD_RAD)
        if cfg.omega0_rad_s is not None:
            extra_rows.append([0.0, 1.0, 0.0])
            extra_obs.append(cfg.omega0_rad_s)
            extra_sd.append(max(GIVEN_RATE_REL * cfg.omega0_rad_s, deg_to_rad(10.0)))
        if int(np.sum(s > 0)) < 2 - len(extra_obs) // 2 or t.size + len(extra_obs) < 4:
            return None
        fixed = _fixed_steps(np.asarray(self._angle))
        sd = np.full(t.size, PEAK_SD_ANGLE_RAD)
        rows = np.vstack([design, np.reshape(extra_rows, (-1, 3))])
        obs = np.concatenate([th, extra_obs])
        coef = np.linalg.lstsq(rows, obs, rcond=None)[0]
        for _ in range(2 if fixed else 1):
            if fixed:
                rate = np.abs(coef[1] + coef[2] * np.maximum(s, 0.0))
                sd = np.maximum(rate * VIDEO_TIME_SD_S, PEAK_SD_ANGLE_RAD)
            sd_all = np.concatenate([sd, extra_sd])
            wd = rows / sd_all[:, None]
            coef = np.linalg.lstsq(wd, obs / sd_all, rcond=None)[0]
        chi2 = float(np.sum(((obs - rows @ coef) / sd_all) ** 2))
        dof = obs.size - 3
        scale = max(1.0, chi2 / dof)
        cov = np.linalg.inv(wd.T @ wd) * scale
        return float(coef[2]), float(np.sqrt(cov[2, 2]))

    def _after_peak(self, t_s: float, trip: float, v0: float, v0_assumed: bool, t1_rel: float,
                    theta: float) -> tuple[dict[str, FloatArray], float, float]:
        """From the peak on, in closed form from the current state: the remaining roll with
        the roll deceleration α2, ``θf = θ + ω²/(2|α2|)``, ``tf = t + ω/|α2|``, and, rolling
        without sliding, ``df = d + r·(θf − θ)``. The distance now is d2 + r·(θ − θ2), where the
        sliding phase ended with v2 = ω2·r and the speed fell linearly from v0 to v2 over
        [t1, t2] whatever h1 did (a1 = −f_s·g in every sliding part), so
        d2 = d1 + (v0 + v2)/2·(t2 − t1). α2 and ω come from a line fitted to the roll rate since
        the peak (or a parabola to the roll angles), α2 combined with the h2/r prior (a
        Student-t, `_robust_posterior`), ω2 dated back along the line; draws carry their
        uncertainties and those of v0 (1 %), θ (`THETA_SD_RAD`, more after a gap bridged with
        video angles) and t2 (20 ms). For a peak found from roll angles, the peak's time and
        angle are refitted with the angles since (`_knot_from_angles`) and carry their SEs;
        with no roll rate since, α2 and the roll rate and angle now come from that refit too
        (its rolling parabola held C¹ to the sliding one at the peak: on fresh synthetic tests
        from angles it is within 10 % from half-time more often than a parabola through the
        angles from 0.1 s after the peak alone, and its bands hold more often); from roll angles
        alone, the angle now from the same fit as the roll rate. From quarter-roll video near
        the end of the roll, the draws that would have passed the next step, which has not
        come, are dropped (`_missing_step`). At rest, all of it as of the moment rest was
        declared. From roll angles alone with the trip state given (`OnlineConfig.full_model`),
        once the angles run `FULL_MODEL_AFTER_PEAK_S` past the peak, the draws are the full
        model's posterior instead (`_full_posterior`), widened to the closed form's spread
        (`_from_full_model`).

        Returns the draws of df, θf, tf (relative to trip), f_s and h2 and their weights
        ("w", summing to 1); the current speed and distance."""
        assert self.peak_s is not None
        # at rest, everything as of the moment rest was declared (later data add nothing)
        t_end = t_s if self._rest_s is None else min(t_s, self._rest_s)
        rel = t_end - trip
        # the closed form always: its spread is the floor of the full model's; the full
        # model's draws, where they are used, then set the share at rest (`_p_stopped`)
        nxt = self._missing_step(t_end)  # quarter-roll video: the step not yet come, or None
        closed = self._closed_form(t_s, t_end, trip, v0, v0_assumed, t1_rel, theta, nxt)
        full = self._full_posterior(t_s, t_end, trip, v0, v0_assumed, t1_rel, nxt)
        return closed if full is None else self._from_full_model(full, rel, closed[0])

    def _from_full_model(self, full: FullPosterior, rel: float, closed: dict[str, FloatArray]
                         ) -> tuple[dict[str, FloatArray], float, float]:
        """The draws of `_after_peak` from the full model's posterior, ``rel`` s after trip:
        the model's rest plus a reading's error (the record's final angle and position are
        read as the others were); df, θf and tf each widened about its mean to at least the
        spread of the closed form's draws ``closed`` from the same data (`_at_least_as_wide`:
        the posterior alone is overconfident, its bands held less often than the closed
        form's on fresh synthetic tests)."""
        sol, fw = full.solution, full.weights
        now = history(sol, np.array([rel]))
        self._p_stopped = float(np.sum(fw * (sol.tf_s <= rel)))
        assert self._full_cache is not None
        _, _, z_th, z_d = self._full_cache
        draws = {"df": sol.df_m + (full.position_sd_m or POSITION_SD_M) * z_d,
                 "thf": sol.thetaf_rad + full.angle_sd_rad * z_th, "tf": sol.tf_s,
                 "f_s": np.asarray(sol.params.f_s), "h2": np.asarray(sol.params.h2_m),
                 "w": fw}
        for key in ("df", "thf", "tf"):
            draws[key] = _at_least_as_wide(draws[key], fw, closed[key], closed["w"])
        return (draws, float(np.sum(fw * now.v_m_s[:, 0])), float(np.sum(fw * now.d_m[:, 0])))

    def _closed_form(self, t_s: float, t_end: float, trip: float, v0: float, v0_assumed: bool,
                     t1_rel: float, theta: float, nxt: float | None
                     ) -> tuple[dict[str, FloatArray], float, float]:
        """`_after_peak` in closed form (its docstring says how), up to ``t_end`` (s);
        ``nxt``: `_missing_step` at ``t_end``."""
        cfg = self.cfg
        r, k, g = cfg.r_m, cfg.k_m, cfg.g_m_s2
        assert self.peak_s is not None
        n = self._draw_fs.size
        rng = self._rng
        rel = t_end - trip
        t2_rel = self.peak_s - trip
        prior_mean = -g * self.priors.h2_over_r.mean * r / (r**2 + k**2)
        prior_sd = g * self.priors.h2_over_r.sd * r / (r**2 + k**2)
        mean, sd = prior_mean, prior_sd
        w_now, w_sd = self._w_smooth, max(0.02 * self._w_smooth, deg_to_rad(5.0))
        # a peak found in roll angles: refitted with the angles since (its time and angle; with
        # no roll rate since, also α2 and the roll rate now: the angles' regression slope lags)
        knot = (self._knot_from_angles(t_end, prior_mean, prior_sd) if self._peak_from_angles
                else None)
        if knot is not None:
            t2_rel = knot.t2_s - trip
        measured = self._rolling_line(t_s, t_end)
        theta_sd = self._theta_sd
        from_rate = measured is not None and measured[4] is None
        # a refit whose roll rate scatters more than `KNOT_RATE_REL` is not used: a spread of
        # ω draws that wide would inflate the mean of ω²/(2|α2|)
        if (knot is not None and not from_rate
                and knot.rate_se <= KNOT_RATE_REL * abs(knot.rate_rad_s)
                and (knot.alpha2_rad_s2 is not None or measured is None)):
            # a peak found from roll angles, no roll rate since: the roll deceleration, rate
            # and angle now from the refit, which holds the rolling parabola to the sliding
            # one at the peak (C¹) rather than fitting it alone from 0.1 s after the peak
            if knot.alpha2_rad_s2 is not None and knot.alpha2_se is not None:
                mean, sd = _robust_posterior(prior_mean, prior_sd, knot.alpha2_rad_s2,
                                             knot.alpha2_se)
            w_now, w_sd = knot.rate_rad_s, knot.rate_se
            if not self._rate_flowing(t_s):
                theta, theta_sd = knot.theta_now_rad, float(np.hypot(theta_sd, knot.theta_now_se))
        elif measured is not None:
            slope, s_sd, w_fit, wf_sd, th_fit, th_se = measured
            mean, sd = _robust_posterior(prior_mean, prior_sd, slope, s_sd)
            w_now, w_sd = w_fit, wf_sd
            if th_fit is not None and th_se is not None and not self._rate_flowing(t_s):
                # from roll angles alone: the angle now from the same fit as the roll rate
                # (not carried on along the lagging regression slope past the newest angle)
                theta, theta_sd = th_fit, float(np.hypot(theta_sd, th_se))
        alpha2 = mean + sd * rng.standard_normal(n)
        alpha2 = np.minimum(alpha2, 0.3 * prior_mean)  # a deceleration, never near zero
        w_line = w_now + w_sd * rng.standard_normal(n)
        th = theta + theta_sd * rng.standard_normal(n)
        t2 = t2_rel + (0.02 if knot is None else max(0.02, knot.t2_sd_s)) * rng.standard_normal(n)
        v0s = v0 * (1 + 0.01 * rng.standard_normal(n))
        slowed = -alpha2 * np.maximum(rel - t2, 0.0)  # the roll rate lost since the peak
        if not v0_assumed:
            # the model's bound: sliding only slows the vehicle, so ω2 = v2/r ≤ v0/r, and the
            # roll rate now is at most that less the deceleration since (a wide ω from a few
            # angles after the peak otherwise inflates the mean of ω²/(2|α2|): A1's and A8's
            # θf went to 2.0 and 2.2 times the measured at 1.5–1.7 s, now 1.55 and 1.43)
            w_line = np.minimum(w_line, np.maximum(v0s / r - slowed, 0.0))
        w = np.maximum(w_line, 0.0)  # what is left to roll
        # ω2 back along the line (not clamped: a line just past zero still dates ω2 right)
        w2 = np.maximum(w_line + slowed, 0.0)
        v2 = w2 * r
        d2 = v0s * t1_rel + 0.5 * (v0s + v2) * np.maximum(t2 - t1_rel, 0.0)
        theta2, theta2_sd = ((self._theta2, 0.0) if knot is None
                             else (knot.theta2_rad, knot.theta2_se))
        th2 = theta2 + theta2_sd * rng.standard_normal(n)
        d_now = d2 + r * np.maximum(th - th2, 0.0)
        if self.cfg.trip_s is None:
            # a detected roll initiation is off by some ms: the distance from it by v0 times that
            d_now = d_now + v0s * TRIP_DETECTED_SD_S * rng.standard_normal(n)
        thf = th + w**2 / (2 * -alpha2)
        tf = rel + w / -alpha2
        df = d_now + r * (thf - th)
        f_s = (v0s - v2) / (g * np.maximum(t2 - t1_rel, 1e-3))
        h2 = -alpha2 * (r**2 + k**2) / g
        wts = np.full(n, 1.0 / n)
        if nxt is not None and np.mean(thf) < 2 * nxt - self._angle_rolled(-1):
            # quarter-roll video near the end of the roll (less than two steps left): no
            # angle at the next step yet, so the roll has not reached it; the draws whose own
            # parabola (back from their rest) was past it a frame's timing ago are dropped.
            # Only near the end: mid-roll, with the draws' angle and roll rate independent,
            # it keeps the faster ones (fresh video tests: half-time errors grew)
            then = thf - 0.5 * -alpha2 * np.maximum(tf - (rel - CENSOR_SLACK_S), 0.0) ** 2
            ok = then < nxt
            if ok.mean() >= CENSOR_MIN_KEPT:
                wts = ok / ok.sum()
            else:  # the fit overshoots: the roll ends short of the next step
                thf = np.minimum(thf, nxt)
                df = d_now + r * np.maximum(thf - th, 0.0)
        self._p_stopped = float(np.sum(wts * (w <= 0.0)))
        return ({"df": df, "thf": thf, "tf": tf, "f_s": f_s, "h2": h2, "w": wts},
                float(np.sum(wts * w)) * r, float(np.sum(wts * d_now)))

    def _full_posterior(self, t_s: float, t_end: float, trip: float, v0: float,
                        v0_assumed: bool, t1_rel: float, nxt: float | None
                        ) -> FullPosterior | None:
        """With `OnlineConfig.full_model`, from roll angles alone after the peak (no roll rate
        since it: none, clipped, or a sensor dead before it), roll initiation and first
        contact given, a known trip speed and an angle `FULL_MODEL_AFTER_PEAK_S` past the
        declared peak: the full model's posterior given every angle and position since roll
        initiation (`fit.online_full`; a roll rate before the peak is not used in it),
        recomputed when data come, censored by a missing quarter-roll step (``nxt``,
        `_missing_step` at ``t_end``); else None. The model runs from the trip state, so a
        detected one will not do: from roll angles first contact is found 0.06–0.2 s late
        and the speed from positions 10 % low, and O5 was then 41 % off from half-time
        against the closed form's 7 % (`bench/online_eval.py --detect-events`)."""
        assert self.peak_s is not None
        if (not self.cfg.full_model or v0_assumed or self.cfg.trip_s is None
                or self.cfg.first_contact_s is None
                or (self._t and self._t[-1] >= self.peak_s)  # a roll rate since the peak
                or self._w0 is None or self._theta0 is None):
            return None
        ta = np.asarray(self._angle_t)
        sel = (ta >= trip) & (ta <= t_end)
        if sel.sum() < 6:
            return None
        if float(ta[sel][-1]) < self.peak_s + FULL_MODEL_AFTER_PEAK_S:
            return None  # the closed form until the angles run past the peak
        pos = self._positions_since(trip, t_end)
        base_key = (v0, self._w0, self._theta0, t1_rel)
        key = (base_key, int(sel.sum()), pos.shape[0])
        if self._full_cache is None or self._full_cache[0] != key:
            if self._full_sampler is None or self._full_sampler[0] != base_key:
                cfg = self.cfg
                base = RolloverParams(r_m=cfg.r_m, k_m=cfg.k_m, v0_m_s=v0,
                                      omega0_rad_s=max(self._w0, 1e-3),
                                      theta0_rad=self._theta0, t1_s=max(t1_rel, 0.0),
                                      f_s=1.0, h1_m=0.3, h2_m=0.4, g_m_s2=cfg.g_m_s2)
                self._full_sampler = (base_key, FullModelSampler(base, self.priors, self._rng,
                                                                 cfg.prior_draws))
            t = ta[sel] - trip
            th = np.asarray(self._angle)[sel] * (self._direction or 1)
            fresh = self._full_sampler[1].update(t, th, pos[:, 0] - trip, pos[:, 1],
                                                 fixed_steps=_fixed_steps(th))
            m = 0 if fresh is None else fresh.weights.size
            self._full_cache = (key, fresh, self._rng.standard_normal(m),
                                self._rng.standard_normal(m))
        post = self._full_cache[1]
        if post is None or nxt is None:
            return post
        # quarter-roll video: the next step has not come, so the roll had not reached it a
        # frame's timing ago
        w = censored(post, t_end - trip - CENSOR_SLACK_S, nxt)
        return post if w is None else replace(post, weights=w)

    def _positions_since(self, trip: float, t_s: float) -> FloatArray:
        """The positions after roll initiation up to ``t_s``: rows of (t, distance), s and m."""
        return np.asarray([q for q in self._positions if trip < q[0] <= t_s]).reshape(-1, 2)

    def _angle_rolled(self, i: int) -> float:
        """The ``i``-th roll angle pushed, in the roll direction, rad."""
        return float(self._angle[i]) * (self._direction or 1)

    def _overdue(self, t_s: float) -> bool:
        """Whether the next roll angle is later than the newest came after the one before
        (the roll slowing, the steps come further apart until it stops)."""
        return (len(self._angle_t) >= 2
                and t_s - self._angle_t[-1] > self._angle_t[-1] - self._angle_t[-2])

    def _missing_step(self, t_s: float) -> float | None:
        """From roll angles at fixed steps only (quarter-roll video), no roll rate: the next
        step's angle (rad, in the roll direction) once more than `CENSOR_SLACK_S` has passed
        since the newest angle without it; else None."""
        if (self._rate_flowing(t_s) or not self._angle_t
                or t_s - self._angle_t[-1] <= CENSOR_SLACK_S):
            return None
        return self._next_step()

    def _knot_from_angles(self, t_end: float, alpha2_prior: float, alpha2_sd: float
                          ) -> _Knot | None:
        """The rolling phase after a peak found from roll angles, refitted with the angles
        since: C¹ piecewise-quadratic fits over the angles from 2 × `KNOT_BEFORE_S` before the
        declared peak to ``t_end``, with knots from `KNOT_BEFORE_S` before the declared peak
        to where 2 angles come after them (rising before, falling after), averaged with the
        weights of their likelihoods (the residual SD at least `_angle_floor`): the knot, the
        roll angle there, the roll rate and angle now and the roll acceleration after the
        knot (α2), each with its SE (the spread over the knots included; those of the roll
        rate and α2 doubled and floored, as in `_rolling_line`). While no knot
        of that shape has 2 angles after it: one parabola, at the declared peak, the roll rate
        now the parabola's there plus the prior roll acceleration (``alpha2_prior`` ±
        ``alpha2_sd``) times the time since, and no α2. None with fewer than 6 angles."""
        assert self.peak_s is not None
        ta = np.asarray(self._angle_t)
        sel = (ta >= self.peak_s - 2 * KNOT_BEFORE_S) & (ta <= t_end)
        if sel.sum() < 6:
            return None
        t, th = ta[sel], np.asarray(self._angle)[sel] * (self._direction or 1)
        floor = _angle_floor(t, th)
        taus = np.arange(self.peak_s - KNOT_BEFORE_S, t_end, 0.01)
        taus = taus[np.searchsorted(t, taus, side="right") <= t.size - 2]  # 2 angles after
        fits = _hinge_fits(t, th, taus)
        shaped = np.zeros(taus.size, dtype=bool) if fits is None else (
            (2 * fits[0][:, 2] > PEAK_MIN_RISE_RAD_S2)
            & (2 * (fits[0][:, 2] + fits[0][:, 3]) < -PEAK_MIN_RISE_RAD_S2))
        if fits is None or not shaped.any():
            # just declared: one parabola through the angles, at the declared peak, and the
            # prior roll deceleration since
            sv = t - self.peak_s
            design = np.stack([np.ones_like(sv), sv, sv**2], axis=1)
            coef, *_ = np.linalg.lstsq(design, th, rcond=None)
            resid_sd = float(np.sqrt(np.sum((th - design @ coef) ** 2) / max(t.size - 3, 1)))
            cov = np.linalg.inv(design.T @ design) * max(resid_sd, floor) ** 2
            dt = max(t_end - self.peak_s, 0.0)
            rate_se = float(np.hypot(2 * np.sqrt(cov[1, 1]), alpha2_sd * dt))
            g_now = np.array([1.0, dt, dt**2])
            return _Knot(self.peak_s, 0.0, float(coef[0]), float(np.sqrt(cov[0, 0])),
                         float(coef[1]) + alpha2_prior * dt, rate_se + deg_to_rad(3.0),
                         float(g_now @ coef), float(np.sqrt(g_now @ cov @ g_now)))
        taus, coef, sse = taus[shaped], fits[0][shaped], fits[1][shaped]
        var = max(float(sse.min()) / max(t.size - 5, 1), floor**2)
        wts = np.exp(-0.5 * (sse - sse.min()) / var)
        wts /= wts.sum()
        sv = t[None, :] - taus[:, None]
        design = np.stack([np.ones_like(sv), sv, sv**2, np.maximum(sv, 0.0) ** 2], axis=-1)
        cov = np.linalg.inv(np.einsum("kni,knj->kij", design, design)) * var
        dts = np.maximum(t_end - taus, 0.0)
        zero, one = np.zeros_like(dts), np.ones_like(dts)
        # per knot: θ2 = a, ω(t_end) = b + 2(c + d)·dt, θ(t_end) = a + b·dt + (c + d)·dt²
        grads = {"theta2": np.stack([one, zero, zero, zero], axis=1),
                 "rate": np.stack([zero, one, 2 * dts, 2 * dts], axis=1),
                 "theta": np.stack([one, dts, dts**2, dts**2], axis=1),
                 "alpha2": np.stack([zero, zero, 2 * one, 2 * one], axis=1)}

        def mixed(g: FloatArray) -> tuple[float, float]:
            values = np.sum(g * coef, axis=1)
            variances = np.einsum("ki,kij,kj->k", g, cov, g)
            mean = float(np.sum(wts * values))
            return mean, float(np.sqrt(np.sum(wts * (variances + (values - mean) ** 2))))

        t2 = float(np.sum(wts * taus))
        t2_sd = float(np.sqrt(np.sum(wts * (taus - t2) ** 2)))
        theta2, rate, now = mixed(grads["theta2"]), mixed(grads["rate"]), mixed(grads["theta"])
        alpha2 = mixed(grads["alpha2"])
        return _Knot(t2, t2_sd, theta2[0], theta2[1], rate[0], 2 * rate[1] + deg_to_rad(3.0),
                     now[0], now[1], alpha2[0], 2 * alpha2[1] + deg_to_rad(4.0))

    def _rolling_line(self, t_s: float, t_end: float
                      ) -> tuple[float, float, float, float, float | None, float | None] | None:
        """(α2, its SE, ω at t_end, its SE, and from roll angles θ at t_end and its SE) from the
        data from 0.1 s after the peak up to t_end (the time now, or when rest was declared): a
        line through the roll rate, else a parabola through the roll angles; None while there
        are fewer than `ROLLING_FIT_S` of roll rate (`ROLLING_FIT_ANGLES_S` of angles). The SEs
        allow for impact bursts: the residuals count as one independent value per 50 ms."""
        assert self.peak_s is not None
        start = self.peak_s + 0.1
        if (self._t and min(self._t[-1], t_end) - start >= ROLLING_FIT_S
                and t_s - self._t[-1] < 0.05):
            # the samples in [start, t_end], not all of them (100 Hz, 10 kHz streams)
            i, j = bisect.bisect_left(self._t, start), bisect.bisect_right(self._t, t_end)
            if j - i > 20:
                ts, ws = np.asarray(self._t[i:j]), np.asarray(self._w[i:j])
                slope, s_sd = _slope(ts, ws)
                inflate = _burst_inflation(ts)
                resid_sd = float(np.std(ws - (ws.mean() + slope * (ts - ts.mean()))))
                w_fit = float(ws.mean() + slope * (t_end - ts.mean()))
                w_se = resid_sd * inflate / np.sqrt(ts.size) + abs(s_sd * inflate) * (
                    t_end - ts.mean())
                return slope, float(np.hypot(s_sd * inflate, deg_to_rad(3.0))), w_fit, float(
                    max(w_se, deg_to_rad(3.0))), None, None
        if len(self._angle_t) >= 4 and self._angle_t[-1] - start >= ROLLING_FIT_ANGLES_S:
            ta, th = np.asarray(self._angle_t), np.asarray(self._angle) * (self._direction or 1)
            sel = (ta >= start) & (ta <= t_end)
            if sel.sum() >= 4:
                # the residual SD at least `_angle_floor`, as in the knot fits: four
                # quarter-roll angles at equal intervals lie on a line, and the parabola's own
                # SEs claimed α2 = 0 ± 4 deg/s² (a fresh video test's θf went to 3.1 times the
                # measured with a 3 % band for 0.2 s)
                x, y = ta[sel] - t_end, th[sel]
                design = np.stack([x**2, x, np.ones_like(x)], axis=1)
                coef = np.linalg.lstsq(design, y, rcond=None)[0]
                resid_sd = float(np.sqrt(np.sum((y - design @ coef) ** 2) / max(x.size - 3, 1)))
                cov = (np.linalg.inv(design.T @ design)
                       * max(resid_sd, _angle_floor(ta[sel], y)) ** 2)
                slope = 2 * float(coef[0])
                # video angles: the fit's own SEs assume independent errors; timing errors
                # and impacts make them about twice too small (bench/online_eval.py)
                return (slope, 2 * 2 * float(np.sqrt(cov[0, 0])) + deg_to_rad(4.0),
                        float(coef[1]), 2 * float(np.sqrt(cov[1, 1])) + deg_to_rad(3.0),
                        float(coef[2]), float(np.sqrt(cov[2, 2])))
        return None


THETA_SD_RAD = deg_to_rad(2.0)
"""Uncertainty of the roll angle now (integrated roll rate, or the newest roll angle), rad;
more where the integrated angle was bridged over a gap with video angles."""

POSITION_SD_M = 0.3
POSITION_REL = 0.02
"""Error allowed a position (video, digitised) against a prior draw's distance: 0.3 m (a foot)
and 2 % of the distance (the trip speed's and the model's own error), m and relative."""

POSITION_SPEED_SPAN_S = 1.0
"""Where no trip speed is given and no GPS speed came before trip, the positions of this long
after roll initiation give it, s."""

POSITION_MAX_Z = 3.0
"""Positions that even the best prior draw misses by more than this many errors (RMS) are not
used: the events or the trip speed are off, not the draws."""

ASSUMED_V0_M_S = 18.0
"""Trip speed the predictions use when none is given and no GPS speed came before trip, m/s
(40 mph; Table 3's trip speeds have median 18.6 m/s)."""


LEVEL_WINDOW_S = 0.08
LEVEL_RAD_S2 = deg_to_rad(60.0)
"""Roll initiation, when not given, from a roll-rate sensor: once past the trip angle, the
roll rate over the last `LEVEL_WINDOW_S` with a slope under `LEVEL_RAD_S2` (the tripping
ramps of Table 3's tests rise at 190–1400 deg/s², the airborne roll rate is steady)."""

TRIP_DETECTED_SD_S = 0.02
"""Uncertainty of a detected roll initiation, s (from a roll-rate sensor 3–10 ms early on the
seven such tests in bags/; kept at twice that): the distance from it is uncertain by the trip
speed times this."""

LEVEL_TOL_RAD_S = deg_to_rad(3.0)
"""How far below its level the roll rate still counts as on the tripping ramp, rad/s."""

CONTACT_WINDOW_S = 0.03
"""First contact, when not given: the mean roll rate over this trailing span is compared with
the airborne one (the mean over `LEVEL_WINDOW_S` at roll initiation), s."""

CONTACT_SEARCH_S = 0.6
"""How far back the first-contact knot is searched for (Table 3's airborne phases last
0.06–0.44 s; the search costs grow with the square of it), s."""

CONTACT_F = 25.0
CONTACT_SD_RAD = deg_to_rad(0.02)
CONTACT_MIN_AFTER_S = 0.02
"""First contact from the knot in the integrated roll angle (`OnlineEstimator._contact_knot`):
how much better than a line, the floor of the residual SD (rad), the data needed after it
(s)."""

TRIP_ANGLE_MAX_RAD = deg_to_rad(120.0)
"""Past this roll angle roll initiation is declared whether or not the roll rate has levelled
(Table 3's θ0 are at most 90°)."""

REST_NEAR = 2.0
"""Rest is also declared once the predicted rest time has passed and the roll rate is below
this many times `OnlineConfig.rest_rate_rad_s`."""

ROLLING_FIT_S = 0.3
ROLLING_FIT_ANGLES_S = 0.3
"""Roll-rate data and roll angles needed after the peak (from 0.1 s after it: the roll rate
may plateau around it) before the measured deceleration is used, s. With 0.2 s of roll rate
(about four 50-ms stretches) one impact burst could turn the slope positive: on S2 the
posterior α2 went to −26 deg/s² (prior −140) and θf to 2.0 times the measured, 0.25 s after
the peak (`rollover estimate --plot` shows it)."""


PEAK_WINDOW_S = 1.5
"""Trailing window of roll angles the piecewise-quadratic fit finds the peak in, s."""

PEAK_MIN_AFTER_RATE_S = 0.08
"""From a roll-rate sensor: data needed after a knot (longer than an impact burst), s."""

PEAK_MAX_AFTER_RATE_S = 0.4
"""From a roll-rate sensor: knots are looked for in this trailing stretch only (a peak older
than that would have shown; an impact burst earlier in the window must not take the knot), s."""

PEAK_F = 6.0
"""How much better than one parabola the knot must fit: the drop in the residual sum of squares
in units of the residual variance."""

PEAK_CORR_RATE = 5.0
"""Resampled angles (10 ms) per independent residual: impact bursts span about 50 ms."""

PEAK_PRIOR_QUANTILE = 0.02
"""A knot earlier than this quantile of the end of sliding predicted by the prior draws
(weighted by the measured roll acceleration) is not taken for the peak."""

PEAK_POSTERIOR = 0.6
"""From sparse roll angles: the posterior probability of the peak being past at which rolling
is declared."""

FULL_MODEL_AFTER_PEAK_S = 0.3
"""With `OnlineConfig.full_model`, the full model's posterior is used once an angle comes this
long after the declared peak, the closed form before, s. Without the wait the full model's
predictions at the declaration were within 25 % on 57 % / 62 % of the fresh digitised tests
(seeds 3 / 5) and 60 % of the quarter-roll ones (seed 3), against the closed form's 65 % /
75 % and 68 %; with it 65 % / 72 % and 68 %."""

VIDEO_TIME_SD_S = 0.02
"""Timing error of a roll angle given at a fixed step (a video frame's time: 30 fps frames and
the frame nearest the event), s."""

ANGLE_ALPHA_AFTER_S = 0.1
"""Roll angles needed this long after contact before the roll acceleration is fitted to
them, s."""

GIVEN_ANGLE_SD_RAD = deg_to_rad(5.0)
GIVEN_RATE_REL = 0.05
"""Uncertainty given to a given roll angle (rad) and roll rate (relative, at least 10 deg/s) at
roll initiation where the roll acceleration is fitted to roll angles."""

KNOT_RATE_REL = 0.2
"""The refitted roll rate after a peak found from roll angles is used only with an SE under
this fraction of it."""

KNOT_BEFORE_S = 0.5
"""A peak found from roll angles is refitted with the angles since, its knot searched again
from this long before the declared peak on (the angles from twice that before it), s."""

CENSOR_SLACK_S = 0.05
CENSOR_MIN_KEPT = 0.05
"""Quarter-roll video: the next step's angle is missing once this long has passed without it
(a frame and a half at 30 fps), s; where fewer than this share of the draws are consistent
with its absence, their total roll angles are held short of that step instead."""

EXTRAPOLATE_MAX_S = 0.5
"""Between sparse roll angles (`OnlineEstimator.tick`) the angle is carried on along the roll
rate for at most this long after the newest one, s."""

PEAK_MIN_ANGLES = 4
"""From roll angles: samples since contact (or in the window) the posterior needs; the last
resort (`PEAK_LATE_AFTER_S`) two more."""

PEAK_LATE_AFTER_S = 0.25
"""From sparse roll angles: a knot of the right shape this long before the newest sample is
taken for the peak whatever the posterior says, s."""

PEAK_LATE_PRIOR = 0.1
"""The last resort's knot is taken only where the prior draws put at least this much of their
end of sliding before it."""

PEAK_PRIOR_SMOOTH_S = 0.05
"""Kernel SD with which each prior draw's end of sliding is spread into a density, s."""

PEAK_MIN_RISE_RAD_S2 = deg_to_rad(20.0)
"""A peak's knot: the roll acceleration above this before it and below minus this after it,
rad/s²."""

PEAK_SD_RATE_RAD = deg_to_rad(0.35)
PEAK_SD_ANGLE_RAD = deg_to_rad(1.0)
"""Floors of the residual SD of the roll angle in the peak test: integrated roll rate, and
measured roll angles (video, digitised), rad."""


@dataclass(frozen=True)
class _Knot:
    """A peak found from roll angles, refitted (SI): its time and SD, the roll angle there and
    its SE, the roll rate now and its SE, the roll angle now and its SE, and the roll
    acceleration after the peak and its SE (None while the refit is one parabola)."""

    t2_s: float
    t2_sd_s: float
    theta2_rad: float
    theta2_se: float
    rate_rad_s: float
    rate_se: float
    theta_now_rad: float
    theta_now_se: float
    alpha2_rad_s2: float | None = None
    alpha2_se: float | None = None


@dataclass(frozen=True)
class _Hinge:
    """The best C¹ piecewise-quadratic fit of a roll angle (SI): the knot τ, the roll rate and
    angle there, the roll acceleration before and after, its residual sum of squares and that
    of one parabola over the same data."""

    tau_s: float
    rate_rad_s: float
    angle_rad: float
    pre_slope: float
    post_slope: float
    sse: float
    sse_one: float


def _at_least_as_wide(x: FloatArray, w: FloatArray, other: FloatArray, w_other: FloatArray
                      ) -> FloatArray:
    """Draws ``x`` (weights ``w``) scaled about their weighted mean so that their weighted SD
    is at least that of ``other`` (weights ``w_other``); the mean is kept."""
    mean, sd = _weighted_mean_sd(x, w)
    floor = _weighted_mean_sd(other, w_other)[1]
    return x if sd >= floor or sd == 0.0 else mean + (x - mean) * (floor / sd)


def _weighted_mean_sd(x: FloatArray, w: FloatArray) -> tuple[float, float]:
    """The mean and SD of ``x`` under weights ``w`` (summing to 1)."""
    mean = float(np.sum(w * x))
    return mean, float(np.sqrt(np.sum(w * (x - mean) ** 2)))


def _hinge_fits(t: FloatArray, theta: FloatArray, taus: FloatArray, curved_before: bool = True
                ) -> tuple[FloatArray, FloatArray] | None:
    """Least-squares fits θ ≈ a + b·s + c·s² + d·max(s, 0)², s = t − τ, for each knot τ in
    ``taus`` (without the c·s² term if not ``curved_before``: a steady roll rate before the
    knot): the coefficients (a, b, c, d or a, b, d) per knot and the residual sums of squares;
    None without knots or where the fits are singular."""
    if taus.size == 0:
        return None
    s = t[None, :] - taus[:, None]
    columns = [np.ones_like(s), s, s**2] if curved_before else [np.ones_like(s), s]
    design = np.stack([*columns, np.maximum(s, 0.0) ** 2], axis=-1)
    gram = np.einsum("kni,knj->kij", design, design)
    rhs = np.einsum("kni,n->ki", design, theta)
    try:
        coef = np.linalg.solve(gram, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return None
    sse = np.sum((theta[None, :] - np.einsum("kni,ki->kn", design, coef)) ** 2, axis=1)
    return coef, sse


def _hinge_angle(t: FloatArray, theta: FloatArray, min_after: float,
                 max_before: float = np.inf, min_turn: float | None = None) -> _Hinge | None:
    """Best C¹ piecewise-quadratic fit θ ≈ a + b·s + c·s² + d·max(s, 0)², s = t − τ, over knots
    τ on a 10 ms grid from 0.1 s after the first sample (and at most ``max_before`` before the
    last) to ``min_after`` before the last: the roll rate b at τ, its slope 2c before and
    2(c + d) after. With ``min_turn``: the best among the knots where the roll rate rises by
    more than it before and falls by more than it after (rad/s²), None if there is none (an
    impact burst elsewhere in the data cannot take the knot then)."""
    taus = np.arange(max(t[0] + 0.1, t[-1] - max_before), t[-1] - min_after, 0.01)
    fits = _hinge_fits(t, theta, taus)
    if fits is None:
        return None
    coef, sse = fits
    if min_turn is not None:
        pre, post = 2 * coef[:, 2], 2 * (coef[:, 2] + coef[:, 3])
        sse = np.where((pre > min_turn) & (post < -min_turn), sse, np.inf)
        if not np.isfinite(sse).any():
            return None
    j = int(np.argmin(sse))
    a, b, c, d = coef[j]
    return _Hinge(float(taus[j]), float(b), float(a), float(2 * c), float(2 * (c + d)),
                  float(sse[j]), _poly_sse(t, theta, 2))


def _fixed_steps(theta: FloatArray) -> bool:
    """Whether roll angles come at fixed steps (video frames at quarter rolls, say): their
    error is in time then, a frame's timing error times the roll rate."""
    return theta.size >= 2 and bool(np.ptp(np.diff(theta)) < deg_to_rad(0.5))


def _angle_floor(t: FloatArray, theta: FloatArray) -> float:
    """The smallest error to allow roll angles θ(t) (rad, s): `PEAK_SD_ANGLE_RAD`, or for
    angles at fixed steps their median roll rate times `VIDEO_TIME_SD_S` if larger."""
    if not _fixed_steps(theta):
        return PEAK_SD_ANGLE_RAD
    return max(PEAK_SD_ANGLE_RAD, float(np.median(np.diff(theta) / np.diff(t))) * VIDEO_TIME_SD_S)


def _poly_sse(t: FloatArray, y: FloatArray, degree: int) -> float:
    """Residual sum of squares of the least-squares polynomial of ``degree`` through y(t)."""
    tc = t - t.mean()
    return float(np.sum((y - np.polyval(np.polyfit(tc, y, degree), tc)) ** 2))


def _robust_posterior(prior_mean: float, prior_sd: float, measured: float, measured_sd: float
                      ) -> tuple[float, float]:
    """Mean and SD of a quantity with a Student-t prior (`PRIOR_DOF` degrees of freedom; the
    population of 12 tests has its outliers, such as S4's h2/r) and a normal measurement, on a
    grid: a measurement far from the prior moves the estimate sooner than a normal prior lets
    it, one near it is combined as usual."""
    lo = min(prior_mean - 10 * prior_sd, measured - 6 * measured_sd)
    hi = max(prior_mean + 10 * prior_sd, measured + 6 * measured_sd)
    x = np.linspace(lo, hi, 2001)
    log_post = (-0.5 * (PRIOR_DOF + 1) * np.log1p(((x - prior_mean) / prior_sd) ** 2 / PRIOR_DOF)
                - 0.5 * ((x - measured) / measured_sd) ** 2)
    w = np.exp(log_post - log_post.max())
    w /= w.sum()
    return _weighted_mean_sd(x, w)


PRIOR_DOF = 4.0
"""Degrees of freedom of the Student-t prior of the roll deceleration (from h2/r)."""


def _burst_inflation(t: FloatArray) -> float:
    """How much to inflate the SE of a fit to roll-rate samples at times ``t`` (s) for impact
    bursts: the residuals count as one independent value per 50 ms, not one per sample."""
    return float(np.sqrt(t.size / max((t[-1] - t[0]) / 0.05, 1.0)))


def _slope(t: FloatArray, y: FloatArray) -> tuple[float, float]:
    """Least-squares slope of y(t) and its standard error."""
    tc = t - t.mean()
    denom = float(np.sum(tc**2))
    if denom <= 0:
        return 0.0, float("inf")
    slope = float(np.sum(tc * (y - y.mean())) / denom)
    resid = y - (y.mean() + slope * tc)
    dof = max(t.size - 2, 1)
    return slope, float(np.sqrt(np.sum(resid**2) / dof / denom))


def estimate_record(record: object, *, use_given_events: bool = True, update_s: float = 0.01,
                    prior_leave_out: tuple[str, ...] = (),
                    full_model: bool = True) -> list[Estimate]:
    """The estimates of `run_record` (same arguments; raises the same)."""
    return run_record(record, use_given_events=use_given_events, update_s=update_s,
                      prior_leave_out=prior_leave_out, full_model=full_model).estimates


def run_record(record: object, *, use_given_events: bool = True, update_s: float = 0.01,
               prior_leave_out: tuple[str, ...] = (),
               full_model: bool = True) -> OnlineEstimator:
    """Run the estimator over a test record's usable samples in time order (the offline run
    behind ``rollover estimate``) and return it: its ``estimates``, ``counters`` and
    ``trip_speed_assumed``. ``use_given_events``: tell it the record's roll initiation (its
    time, and the trip speed, roll rate and roll angle there) and first contact where the
    record has them (else it detects them). Positions (the distance channel) go in too; where
    samples are more than ``update_s`` apart the estimator is ticked every ``update_s``.
    ``prior_leave_out``, ``full_model``: as in `OnlineConfig`.

    Raises:
        FitError: the record has no vehicle or no rotation data.
    """
    from ingest.record import TestRecord

    assert isinstance(record, TestRecord)
    if record.vehicle is None:
        raise FitError(f"{record.test_id}: the record has no vehicle (r, k)")
    if record.roll_rate is None and record.roll_angle is None:
        raise FitError(f"{record.test_id}: no roll rate or roll angle to estimate from")
    ri = record.roll_initiation
    surface = first_surface(record.surface or "pavement")
    cfg = OnlineConfig(
        r_m=record.vehicle.r_m, k_m=record.vehicle.k_m,
        surface=surface if surface in ("pavement", "dirt") else "pavement",
        trip_s=ri.t_s if (ri and use_given_events) else None,
        first_contact_s=record.first_contact_s if use_given_events else None,
        v0_m_s=ri.speed_m_s if (ri and use_given_events) else None,
        # the trip state in the roll direction, as the estimator counts it
        omega0_rad_s=(abs(ri.roll_rate_rad_s) if (ri and use_given_events
                                                  and ri.roll_rate_rad_s is not None) else None),
        theta0_rad=(abs(ri.roll_angle_rad) if (ri and use_given_events
                                              and ri.roll_angle_rad is not None) else None),
        update_s=update_s, prior_leave_out=prior_leave_out, full_model=full_model)
    est = OnlineEstimator(cfg)
    events: list[tuple[float, int, float]] = []
    for kind, ch in ((0, record.gps_speed), (1, record.roll_angle), (2, record.roll_rate),
                     (3, record.distance)):
        if ch is not None:
            good = ch.usable
            events += [(float(t), kind, float(v)) for t, v in zip(ch.t_s[good], ch.values[good],
                                                                 strict=True)]
    events.sort()
    direction = record.roll_direction
    last = events[0][0] if events else 0.0
    for t, kind, value in events:
        # between sparse samples (video angles), the estimator moves on with the clock
        for tick in np.arange(last + update_s, t, update_s) if t - last > update_s else ():
            est.tick(float(tick))
        last = t
        if kind == 0:
            est.push_gps_speed(t, value)
        elif kind == 1:
            est.push_roll_angle(t, value)
        elif kind == 3:
            est.push_position(t, value)
        else:
            est.push_roll_rate(t, value * direction)  # the record holds the roll direction
    return est
