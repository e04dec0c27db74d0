"""Before roll initiation: what the trip needs (`BeforeTrip`).

The estimator keeps, until roll initiation, the roll direction (the sign of the roll rate
integrated from the first sample, once past `DIRECTION_ANGLE_RAD`; samples are held until
then), the roll angle integrated from a level start (for detecting the trip), the last roll
rates and roll angles (the roll rate at trip), and the GPS speeds (the trip speed); and makes
the trip state's prior from them and from what it was told.
"""

from __future__ import annotations

import math
import statistics
from collections import deque

import numpy as np

from fit.model import Phase
from fit.model.priors import Priors
from fit.online.config import ASSUMED_V0_M_S, OnlineConfig
from fit.online.estimate import Estimate
from fit.online.particles import TripPrior

DIRECTION_ANGLE_RAD = math.radians(10.0)
"""The roll direction is the sign of the integrated roll rate once it passes this."""
RECENT_RATES = 20
"""The last roll rates before trip kept: their mean is the trip roll rate where none is
given, their median the centre of the outlier gate."""


class BeforeTrip:
    """The pre-trip record of one estimator."""

    def __init__(self, config: OnlineConfig, priors: Priors) -> None:
        self.cfg, self.tuning, self.priors = config, config.tuning, priors
        self.direction = 0
        self.angle_rad = 0.0
        self.v0_from = ""
        """Where the trip speed came from: "given", "gps" or "prior" (set by `prior`)."""
        self._pending: list[tuple[float, float]] = []
        self._signed = 0.0
        self._last: tuple[float, float] | None = None
        self.recent: deque[float] = deque(maxlen=RECENT_RATES)
        self.angles: deque[tuple[float, float]] = deque(maxlen=2)
        self.gps: deque[tuple[float, float]] = deque(maxlen=200)

    def hold(self, t_s: float, rate: float, trip_s: float | None) -> list[tuple[float, float]]:
        """Hold a roll rate until the roll's direction shows; returns the held samples in the
        roll direction once it does (an empty list before). With roll initiation given, a
        roll rate above half the given trip roll rate shows it too, after the first (which
        nothing before it has judged)."""
        if self._pending:
            t_prev, r_prev = self._pending[-1]
            self._signed += 0.5 * (rate + r_prev) * (t_s - t_prev)
        self._pending.append((t_s, rate))
        given = self.cfg.omega0_rad_s if trip_s is not None else None
        if abs(self._signed) < DIRECTION_ANGLE_RAD and not (
                given is not None and abs(rate) > 0.5 * given and len(self._pending) > 1):
            if len(self._pending) > 100_000:
                self._pending = self._pending[-10_000:]
            return []
        self.direction = 1 if (self._signed or rate) > 0 else -1
        held, self._pending = self._pending, []
        return [(t, r * self.direction) for t, r in held]

    def release(self, rates: list[tuple[float, float]],
                trip_s: float | None) -> list[tuple[float, float]]:
        """Hold these judged roll rates (stamp s, rad/s; in order) until the direction shows
        (`hold`); returns those it releases, in the roll direction: the held ones once it
        shows, and those after as they come."""
        out: list[tuple[float, float]] = []
        for t, rate in rates:
            out += (self.hold(t, rate, trip_s) if self.direction == 0
                    else [(t, rate * self.direction)])
        return out

    def gps_gate(self, speed_m_s: float) -> tuple[float, float]:
        """The centre (the median of the GPS speeds taken, m/s) and allowance (m/s) of the
        outlier gate for a GPS speed."""
        tu = self.tuning
        centre = statistics.median(v for _, v in self.gps) if self.gps else speed_m_s
        return centre, tu.gate_sd * tu.gps_sd_m_s + tu.speed_jump_m_s

    def add_gps(self, t_s: float, speed_m_s: float,
                run: list[tuple[float, float]] | None = None) -> None:
        """A GPS speed taken (s, m/s). ``run``: where it took a run of rejected speeds (the
        gate's resync), those before it (stamp s, m/s): what was taken before went against
        the stream (a wild first speed), and is replaced by them."""
        if run is not None:
            self.gps.clear()
            self.gps.extend(run)
        self.gps.append((t_s, speed_m_s))

    def rate_gate(self, rate: float) -> tuple[float, float]:
        """The centre (the median of the last roll rates: taken, or held while the direction
        is not known) and allowance of the outlier gate for a roll rate before trip."""
        tu = self.tuning
        recent = (self.recent if self.direction
                  else [r for _, r in self._pending[-RECENT_RATES:]])
        centre = statistics.median(recent) if recent else rate
        return centre, tu.gate_sd * tu.rate_noise_rad_s + tu.rate_jump_rad_s

    def restart_hold(self) -> None:
        """Drop the roll rates held so far (the stream has been found elsewhere: a resync of
        the outlier gate), so that they do not decide the direction."""
        self._pending, self._signed = [], 0.0

    def add_rate(self, t_s: float, rate: float) -> None:
        """A roll rate taken (roll direction +): the integrated angle moves on."""
        if self._last is not None:
            t0, r0 = self._last
            self.angle_rad += 0.5 * (rate + r0) * (t_s - t0)
        self._last = (t_s, rate)
        self.recent.append(rate)

    def estimate(self, t_s: float, trip_s: float | None) -> Estimate:
        """The estimate at ``t_s`` before roll initiation (at ``trip_s``, if known): the
        last GPS speed, roll rate and (once the direction is known) the integrated roll
        angle; no prediction."""
        nan = math.nan
        return Estimate(t_s, Phase.PRE_TRIP, nan, nan, nan, nan, nan, nan,
                        self.gps[-1][1] if self.gps else nan, nan,
                        self.recent[-1] if self.recent else nan,
                        self.angle_rad if self.direction else nan, nan, nan, nan, trip_s,
                        self.cfg.first_contact_s, None)

    def prior(self, trip_s: float, theta0: float | None) -> TripPrior:
        """The trip state's prior at roll initiation ``trip_s``: what was told, else the data
        (the GPS speeds of `Tuning.gps_window_s` before trip; the last roll rates, or the last
        two roll angles' slope; the detected trip angle ``theta0``), else Table 3's priors."""
        cfg, tu, pr = self.cfg, self.tuning, self.priors
        if cfg.v0_m_s is not None:
            v0, v0_sd, self.v0_from = cfg.v0_m_s, tu.given_v0_rel * cfg.v0_m_s, "given"
        else:
            recent = [v for t, v in self.gps if trip_s - tu.gps_window_s <= t <= trip_s]
            if recent:
                v0, self.v0_from = float(np.mean(recent)), "gps"
                v0_sd = max(float(np.std(recent)), tu.gps_sd_m_s / math.sqrt(len(recent)))
            else:
                v0, v0_sd, self.v0_from = ASSUMED_V0_M_S, tu.v0_prior_sd_m_s, "prior"
        if cfg.omega0_rad_s is not None:
            w0, w0_sd = cfg.omega0_rad_s, tu.given_omega0_rel * cfg.omega0_rad_s
        elif self.recent:
            w0 = float(np.mean(self.recent))
            w0_sd = max(float(np.std(self.recent)), tu.given_omega0_rel * abs(w0))
        elif len(self.angles) == 2:
            (ta, a), (tb, b) = self.angles
            w0 = (b - a) / (tb - ta)
            w0_sd = 0.3 * abs(w0)
        else:
            w0 = math.exp(pr.omega0_rad_s.mu)
            w0_sd = w0 * pr.omega0_rad_s.sigma
        if cfg.theta0_rad is not None:
            th0, th0_sd = cfg.theta0_rad, tu.given_theta0_rad
        elif theta0 is not None:
            th0, th0_sd = theta0, 2 * tu.given_theta0_rad
        else:
            th0, th0_sd = math.exp(pr.theta0_rad.mu), 0.3
        t1 = (cfg.first_contact_s - trip_s) if cfg.first_contact_s is not None else None
        return TripPrior(v0, v0_sd, max(abs(w0), 0.1), w0_sd, th0, th0_sd,
                         None if t1 is None else max(t1, 0.0), tu.given_t1_s, tu.t1_range_s)
