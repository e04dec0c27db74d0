"""The particles and their discrepancy filter through time (`Filter`): moved on to each
sample's time and weighted by it.

The roll-rate samples of an update interval are weighed together, as the interval's average
roll rate (`fit.online.discrepancy.gain_h`; a sensor too slow to fill the interval, as a point
value at the samples' mean time). A roll angle or a position is weighed on its own, after the
caller's screen has judged it against the predictive distribution this module computes; with
quarter-roll video, that the roll angle is still short of the next step is weighed at each
update (`Filter.censor`). After each weighting the particles are resampled if their
weights have degenerated (`Tuning.resample_ess`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from fit.online.config import OnlineConfig
from fit.online.discrepancy import ANGLE_H, RATE_H, Discrepancy, gain_h, position_h
from fit.online.particles import FloatArray, Particles
from fit.online.trajectory import REST, ROLLING, State, Trajectories

COVERED = 0.85
"""Roll-rate samples whose span (each taken to stand for its share of it: n samples, n spacings)
is at least this fraction of the update interval are the interval's average roll rate: a 1 kHz
sensor with one of an interval's samples dropped still is, a sensor with one sample in it is not."""


class Filter:
    """The particles ``p`` and the discrepancy filter ``disc`` from roll initiation at
    ``trip_s`` (s, input clock) on.

    Attributes:
        rate_gate: the centre and allowance (rad/s) a roll-rate sample is screened against:
            the predictive distribution after the last update.
        measured_sd_rad_s: how well the last update's roll-rate samples measured the roll
            rate: the particles' posterior SD of the rate they see (the interval's average,
            or the rate at their mean time), rad/s; None where the update had none.
    """

    def __init__(self, p: Particles, disc: Discrepancy, config: OnlineConfig, trip_s: float,
                 rng: np.random.Generator) -> None:
        self.p, self.disc, self.cfg, self.tuning = p, disc, config, config.tuning
        self.trip_s = trip_s
        self._rng = rng
        self._t_state = self._then_s = trip_s  # the state's time; the last update (GAIN's 0)
        self._moving = 1.0
        self._rolling_rad_s = 0.0
        self._position_h = position_h(config.r_m)
        self.rate_gate = (0.0, math.inf)
        self.measured_sd_rad_s: float | None = None
        self._state: tuple[float, Trajectories, State] | None = None
        """The last model state evaluated: its time, the particles' trajectories then, the
        state (the trajectories change only when the particles are resampled)."""
        self.at(trip_s)

    def advance(self, t_s: float) -> None:
        """Move the discrepancy on to ``t_s``: the vehicle moves with the probability that
        the model is not at rest, and rolls at the filtered roll rate of the particles
        rolling, and the particles whose model is at rest move as such, all at the latest
        state evaluated (at most one update old)."""
        if t_s > self._t_state:
            dt = t_s - self._t_state
            p, last = self.p, self._state
            # resampled since the last state: the particles are others
            st = last[2] if last is not None and last[1] is p.traj else self.at(self._t_state)
            self.disc.predict(p.disc, dt, self._moving, self._rolling_rad_s * dt,
                              free=p.disc_free, still=st.phase == REST, weights=p.weights)
            self._t_state = t_s

    def at(self, t_s: float) -> State:
        """The particles' model state at ``t_s``; keeps the probability that it moves and
        its roll rate while rolling for `advance`."""
        last = self._state
        if last is not None and last[0] == t_s and last[1] is self.p.traj:
            st = last[2]
        else:
            st = self.p.traj.at(t_s - self.trip_s)
            self._state = (t_s, self.p.traj, st)
        w = self.p.weights
        filtered = st.omega_rad_s + self.p.disc @ RATE_H
        # past its model's rest a particle whose filtered roll rate still rolls moves on
        still = (st.phase == REST) & (np.abs(filtered) < self.tuning.rest_rate_rad_s)
        self._moving = float(np.dot(w, ~still))
        omega = np.maximum(filtered, 0.0)
        self._rolling_rad_s = float(np.dot(w, np.where(st.phase == ROLLING, omega, 0.0)))
        return st

    def rate_interval(self, t_s: float, samples: list[tuple[float, float]],
                      clipped: Sequence[float] = ()) -> State | None:
        """Weigh the roll-rate ``samples`` (stamp s, rad/s) since the last update and move on
        to the update time ``t_s``; returns the model's state then (None if there were no
        samples, or the particles were resampled). Samples that cover the interval
        (`COVERED`) are its average roll rate (`gain_h`); fewer (a slower sensor, a gap), a
        point value at their mean time. ``clipped``: the range limits (rad/s, signed) of
        the samples clipped in the interval, whose true roll rate was at least that far out:
        weighed as that bound on the roll rate at ``t_s`` (`clip_bound`)."""
        p, tu = self.p, self.tuning
        st = self.at(t_s)
        self.measured_sd_rad_s = None
        if not samples:
            self.advance(t_s)
            self._restart_gain(t_s, st)
            if clipped:  # the gate follows the roll rate the bounds move
                self.clip_bound(st, clipped)
                self._gate(st)
                self.maybe_resample()
            return None
        n = len(samples)
        t = sum(s[0] for s in samples) / n
        y = sum(s[1] for s in samples) / n
        noise = tu.rate_noise_rad_s**2 / n
        interval = t_s - self._then_s
        if n > 1 and (samples[-1][0] - samples[0][0]) * n / (n - 1) >= COVERED * interval > 0:
            self.advance(t_s)
            model = (st.theta_rad - p.theta_then) / interval
            h = gain_h(interval)
            self._weigh(self.disc.update(p.disc, model, y, h, noise, p.disc_free))
            self._measured(model, h)
        else:
            model = st.omega_rad_s - st.alpha_rad_s2 * (t_s - t)  # the model at the mean time
            self.advance(t)
            self._weigh(self.disc.update(p.disc, model, y, RATE_H, noise, p.disc_free))
            self._measured(model, RATE_H)
            self.advance(t_s)
        self.clip_bound(st, clipped)
        self._restart_gain(t_s, st)
        self._gate(st)
        return None if self.maybe_resample() else st

    def _predictive(self, model: FloatArray, h: FloatArray, noise_var: float,
                    means: FloatArray | None = None, free: bool = False
                    ) -> tuple[float, float]:
        """The mean and SD over the particles of what a sample seen through ``h`` (model
        part ``model`` per particle, noise ``noise_var``) reads: the particles' weighted
        spread and the discrepancy's innovation variance (of the discrepancy means
        ``means``, the particles' by default; ``free``: the filter's without the
        censoring)."""
        values = model + (self.p.disc if means is None else means) @ h
        w = self.p.weights
        centre = float(np.dot(w, values))
        return centre, math.sqrt(float(np.dot(w, (values - centre) ** 2))
                                 + self.disc.innovation_var(h, noise_var, free=free))

    def _measured(self, model: FloatArray, h: FloatArray) -> None:
        """`measured_sd_rad_s` of the roll rate the samples just weighed see through ``h``
        (model part ``model`` per particle)."""
        self.measured_sd_rad_s = self._predictive(model, h, 0.0)[1]

    def _gate(self, st: State) -> None:
        """`rate_gate` from the filtered roll rate at an update (the model's ``st``)."""
        tu = self.tuning
        centre, sd = self._predictive(st.omega_rad_s, RATE_H, tu.rate_noise_rad_s**2)
        self.rate_gate = (centre, tu.gate_sd * sd + tu.rate_jump_rad_s)

    def clip_bound(self, st: State, clipped: Sequence[float]) -> None:
        """Roll rates clipped at the sensor's range limit (``clipped``: each the limit,
        signed, rad/s; the model's state ``st`` now): the true roll rate now is at least as
        far out as the limit, most of them say which way, within the sensor's noise over
        their number (a censored observation, `Discrepancy.bound`). The caller resamples
        (after the interval's other samples)."""
        if not clipped:
            return
        p = self.p
        limit = float(np.mean(np.abs(clipped)))
        out = 2 * sum(c > 0 for c in clipped) >= len(clipped)
        lower, upper = (limit, math.inf) if out else (-math.inf, -limit)
        noise = self.tuning.rate_noise_rad_s**2 / len(clipped)
        self._weigh(self.disc.bound(p.disc, st.omega_rad_s, lower, upper, RATE_H, noise,
                                    p.disc_free))

    def _restart_gain(self, t_s: float, st: State) -> None:
        """At the update ``t_s`` (the model's ``st``): GAIN counts from here."""
        self.disc.restart_gain(self.p.disc, self.p.disc_free)
        self.p.theta_then = st.theta_rad.copy()
        self._then_s = t_s

    def observe(self, stream: str, t_s: float, value: float,
                admit: Callable[[float, float], bool]) -> bool:
        """Weigh a roll angle (rad) or a position (m) at ``t_s`` if ``admit(centre,
        allowance)`` (the screen, given the predictive distribution's centre and the gate
        about it) lets it in; returns whether it did."""
        tu, p = self.tuning, self.p
        st = self.at(t_s)
        self.advance(t_s)
        w = p.weights
        if stream == "roll_angle":
            h, model, jump = ANGLE_H, st.theta_rad, tu.angle_jump_rad
            noise = self._angle_noise(float(np.dot(w, st.omega_rad_s)))
        else:
            p.follow(st)
            h, jump = self._position_h, tu.distance_jump_m
            model = st.d_m - self.cfg.r_m * p.angle0
            noise = self.cfg.position_error_m**2
        # a quarter-roll step is judged by the filter without the censoring: that no step
        # came is weaker evidence than a step that comes (steps missed in the video, three
        # quarter rolls on, would otherwise be judged against a roll held short of the
        # next step, and every later step with them)
        judged = p.disc_free if stream == "roll_angle" and p.disc_free is not None else p.disc
        centre, sd = self._predictive(model, h, noise, judged, free=judged is not p.disc)
        if not admit(centre, tu.gate_sd * sd + jump):
            return False
        if stream == "roll_angle":
            p.censored = np.zeros_like(p.censored)  # the next interval
        self._weigh(self.disc.update(p.disc, model, value, h, noise, p.disc_free))
        self.maybe_resample()
        return True

    def _angle_noise(self, omega_rad_s: float) -> float:
        """A roll angle's error variance, rad²: its reading error, and the roll rate
        ``omega_rad_s`` times its timing error (`Tuning.angle_time_sd_s`)."""
        return self.cfg.angle_error_rad**2 + (omega_rad_s * self.tuning.angle_time_sd_s) ** 2

    def censor(self, st: State, span: tuple[float, float]) -> bool:
        """Quarter-roll angles: that the next step has not been seen by now (the model's
        ``st``) is itself an observation: the roll angle lies in ``span`` (rad: short of the
        next step; `fit.online.angles.RollAngles.interval`), within the angles' errors.
        Returns whether the particles were resampled."""
        p = self.p
        noise = self._angle_noise(float(np.dot(p.weights, st.omega_rad_s + p.disc @ RATE_H)))
        if p.disc_free is None:
            p.disc_free = p.disc.copy()
        logp = self.disc.truncate(p.disc, p.disc_free, st.theta_rad, *span, ANGLE_H, noise)
        self._weigh(logp - p.censored)
        p.censored = logp
        return self.maybe_resample()

    def _weigh(self, loglik: FloatArray) -> None:
        """Weigh the particles by a sample's likelihood (logs), tempered as the tuning says
        (`Tuning.likelihood_power`, `Tuning.update_ess_floor`)."""
        self.p.reweight(loglik, self.tuning.likelihood_power, self.tuning.update_ess_floor)

    def maybe_resample(self) -> bool:
        """Resample if the weights have degenerated; whether it did."""
        if self.p.ess() >= self.tuning.resample_ess * self.p.x.shape[0]:
            return False
        self.p.resample(self._rng, self.tuning.jitter_shrink, self._t_state - self.trip_s,
                        self._then_s - self.trip_s)
        return True
