"""The streaming estimator: samples in, phase and rest predictions out.

Feed samples as they arrive (`OnlineEstimator.push_roll_rate`, ``push_roll_angle``,
``push_position``, ``push_gps_speed``; ``tick`` moves the clock on between sparse samples);
every `OnlineConfig.update_s` it returns an `Estimate` and, unless told not to keep them
(a live source that runs for hours), appends it to ``estimates``.

Before roll initiation it keeps what the trip needs: the GPS speed, the roll rate and the roll
angle (the roll rate integrated from a level start). At roll initiation (given, or when the
roll angle reaches `Tuning.trip_angle_rad`) it draws the particles (`fit.online.particles`)
and from then on every screened sample (`fit.online.screen`) reweights them through the
discrepancy filter (`fit.online.filtering`, `fit.online.discrepancy`); the roll-rate samples
of each update interval are weighed together, as its average roll rate. The predictions and
phase probabilities come from the particles (`fit.online.predict`), the label from
`fit.online.phase`; quarter-roll steps and stillness from the roll angles from
`fit.online.angles`, and whether a roll rate's trend keeps the vehicle still from
`fit.online.rate_still`. One mechanism for every input kind: a stream that is missing or
dead adds no likelihood, a clipped roll rate the bound it sets (`Filter.clip_bound`).
"""

from __future__ import annotations

import math

import numpy as np

from fit.errors import OnlineError, SpeedError
from fit.model import Phase
from fit.model.paper import published_tests
from fit.model.priors import Priors
from fit.online.angles import RollAngles
from fit.online.config import MAX_SPEED_M_S, OnlineConfig, time_slack_s
from fit.online.discrepancy import DIM, Discrepancy
from fit.online.estimate import Estimate
from fit.online.filtering import Filter
from fit.online.particles import V0, Particles
from fit.online.phase import PhaseLabel, RestTime, with_trend
from fit.online.predict import predict
from fit.online.rate_still import RateStillness
from fit.online.screen import Counters, Screen
from fit.online.trajectory import State
from fit.online.trip import BeforeTrip


class OnlineEstimator:
    """Feed samples in time order (others are skipped and counted); read `estimates`, or
    what each ``push_*`` returns.

    ``keep_estimates``: keep every estimate in `estimates` (a replay reads them afterwards).
    False for a live source that runs for hours (the node): each ``push_*`` returns the
    estimates it completed and nothing here holds them (kept, 0.4 kB each, 50 a second at the
    default interval).

    Raises:
        OnlineError: at roll initiation, if no parameter set drawn from the priors is valid
            for the model with the trip state it was told.
    """

    def __init__(self, config: OnlineConfig, keep_estimates: bool = True) -> None:
        self.cfg = config
        self._keep = keep_estimates
        tu = self.tuning = config.tuning
        try:
            self.priors = Priors.from_tests(
                [t for t in published_tests() if t.test_id not in config.prior_leave_out],
                config.surface)
        except SpeedError as exc:
            raise OnlineError(f"online estimator: {exc}") from None
        self.estimates: list[Estimate] = []
        self.screen = Screen(tu.max_gap_s, tu.resync_samples, tu.fast_tau_s, tu.stuck_s,
                             config.clip_rad_s)
        self._max_rate = MAX_SPEED_M_S / config.k_m
        """The fastest roll rate a vehicle can have (its whole kinetic energy in roll), rad/s."""
        self._fresh()

    def _fresh(self) -> None:
        """The state before the first sample (at construction, and when the source starts
        over: `Screen.started_over`)."""
        config, tu = self.cfg, self.tuning
        self._rng = np.random.default_rng(config.seed)
        self.trip_s = config.trip_s
        self.label = PhaseLabel(tu.phase_margin, tu.rest_hold_s)
        self._angles = RollAngles(tu.rest_hold_s, tu.rest_rate_rad_s, config.angle_error_rad)
        self._rate_still = RateStillness(tu.rest_hold_s, tu.rest_hold_s,
                                         tu.sensor_rest_rate_rad_s)
        self._f: Filter | None = None  # from roll initiation
        self._pre = BeforeTrip(config, self.priors)
        self._bin: list[tuple[float, float]] = []
        self._clipped: list[float] = []  # the interval's clipped roll rates (roll direction)
        self._last_emit = -math.inf
        self._update = 0
        self._samples = 0
        self._positions = 0
        self._last_rate_s = -math.inf
        self._rest = RestTime(tu.rest_rate_rad_s, config.update_s, tu.rest_band_rad_s)

    # ----- what the node and the commands read ---------------------------------------
    @property
    def counters(self) -> Counters:
        """The skipped samples, by reason."""
        return self.screen.counters

    @property
    def phase(self) -> Phase:
        """The published phase."""
        return self.label.phase

    @property
    def samples(self) -> int:
        """How many samples were used."""
        return self._samples

    @property
    def trip_speed_assumed(self) -> bool:
        """True while the trip speed comes from the prior alone (`ASSUMED_V0_M_S`): none
        given, no GPS speed before trip (or none yet), no position since."""
        if self._f is None:
            return self.cfg.v0_m_s is None and not self._pre.gps
        return self._pre.v0_from == "prior" and self._positions == 0

    @property
    def trip_speed_from_positions(self) -> float | None:
        """The trip speed's posterior mean where it comes from positions after roll
        initiation (none given, no GPS before trip), m/s; else None."""
        if self._pre.v0_from != "prior" or self._positions == 0 or self._f is None:
            return None
        return float(np.dot(self._f.p.weights, self._f.p.natural[:, V0]))

    @property
    def log_evidence(self) -> float:
        """The log marginal likelihood of the data since roll initiation, nats (0 before;
        `fit.online.particles.Particles.log_evidence`)."""
        return 0.0 if self._f is None else self._f.p.log_evidence

    # ----- input ---------------------------------------------------------------------
    def _in_time(self, stream: str, t_s: float, value: float = 0.0) -> bool:
        """The screen's `Screen.check_time`; where its stamps show that the source started
        over, the estimator does too (the counters and the estimates kept stay), and the
        sample is the new run's first."""
        if not self.screen.check_time(stream, t_s, value):
            return False
        if self.screen.started_over:
            self.screen.forget()
            self._fresh()
            return self.screen.check_time(stream, t_s, value)
        return True

    def push_roll_rate(self, t_s: float, rate_rad_s: float, clipped: bool = False
                       ) -> list[Estimate]:
        """A roll-rate sample (rad/s; either sign convention: the roll direction is found
        from the data); ``clipped``: flagged at the sensor's range limit by its source (as
        is one at `OnlineConfig.clip_rad_s`): a bound, the true rate at least that far out.
        Returns the estimates it completed."""
        scr = self.screen
        if not (self._in_time("roll_rate", t_s, rate_rad_s)
                and scr.possible(rate_rad_s, self._max_rate)):
            return []
        bound = scr.roll_rate_clipped(rate_rad_s, clipped)
        if bound or scr.roll_rate_stuck(t_s, rate_rad_s):
            scr.commit("roll_rate", t_s)  # a good stamp: the clock moves on
            due = self._until(t_s)  # roll initiation, if passed, and the updates due
            if self._f is None:
                return due + self._pre_trip(t_s)
            if bound:  # the true roll rate was at least that far out (roll direction +)
                self._clipped.append(rate_rad_s * (self._pre.direction or 1))
            return due
        if self._pre.direction == 0:  # judged as every roll rate before trip is, so that
            # one wild sample does not decide the direction, and held until it shows
            admitted = scr.admit_value("roll_rate", rate_rad_s,
                                       *self._pre.rate_gate(rate_rad_s), t_s)
            if admitted is None:
                return []
            items = [*admitted.run, (t_s, rate_rad_s)]
            if admitted.run:  # what was held went against the stream
                self._pre.restart_hold()
            scr.commit("roll_rate", t_s)  # held, not skipped: in order from here on
            out: list[Estimate] = []
            for t, rate in self._pre.release(items, self.trip_s):  # judged once: used as is
                out += self._use_rate(t, rate)
            return out if self._pre.direction else self._pre_trip(t_s)
        return self._rate(t_s, rate_rad_s * self._pre.direction)

    def push_roll_angle(self, t_s: float, angle_rad: float) -> list[Estimate]:
        """A total roll angle (rad, in the roll direction: video, digitised graphs)."""
        if not (self._in_time("roll_angle", t_s, angle_rad) and self.screen.possible(
                angle_rad, 2 * math.pi + self._max_rate * self._since_trip(t_s))):
            return []
        out = self._until(t_s)
        if self._f is None:
            self._accept("roll_angle", t_s)
            self._angles.note(angle_rad)
            self._pre.angles.append((t_s, angle_rad))
            if self.trip_s is None and angle_rad >= self.tuning.trip_angle_rad:
                self._start(t_s, theta0=angle_rad)
            return out + self._pre_trip(t_s)
        self._observe("roll_angle", t_s, angle_rad)
        return out

    def push_position(self, t_s: float, distance_m: float) -> list[Estimate]:
        """A CG distance from the trip point (m: video analysis)."""
        if not (self._in_time("position", t_s, distance_m) and self.screen.possible(
                distance_m, self.cfg.r_m + MAX_SPEED_M_S * self._since_trip(t_s))):
            return []
        out = self._until(t_s)
        if self._f is not None:  # before roll initiation: not a distance from the trip point
            self._observe("position", t_s, distance_m)
        return out

    def push_gps_speed(self, t_s: float, speed_m_s: float, fix: bool = True) -> None:
        """A GPS speed over ground (m/s); used before roll initiation only (after it, the
        antenna rotates with the body)."""
        if not (self._in_time("gps_speed", t_s, speed_m_s)
                and self.screen.possible(speed_m_s, MAX_SPEED_M_S, low=0.0)):
            return
        if not fix:
            self.counters.gps_no_fix += 1
            return
        if self._f is not None:
            return
        admitted = self.screen.admit_value("gps_speed", speed_m_s,
                                           *self._pre.gps_gate(speed_m_s), t_s)
        if admitted is not None:
            self._accept("gps_speed", t_s)
            self._pre.add_gps(t_s, speed_m_s, list(admitted.run) if admitted.run else None)

    def tick(self, t_s: float) -> list[Estimate]:
        """Move the clock on to ``t_s`` with no sample (between sparse samples)."""
        if not self._in_time("tick", t_s):
            return []
        self.screen.commit("tick", t_s)
        return self._until(t_s, through=True) + ([] if self._f else self._pre_trip(t_s))

    # ----- internals -----------------------------------------------------------------
    def _since_trip(self, t_s: float) -> float:
        """The time from roll initiation to ``t_s`` (s); 0 before it or while unknown."""
        return max(0.0, t_s - self.trip_s) if self.trip_s is not None else 0.0

    def _accept(self, stream: str, t_s: float) -> None:
        self.screen.commit(stream, t_s)
        self._samples += 1

    def _rate(self, t_s: float, rate: float) -> list[Estimate]:
        """Screen a roll rate (rad/s, in the roll direction) and use it. Where it takes a run
        of refused rates (`fit.online.screen.Admission.run`), those after the last update are
        used first: the roll they measured is not lost."""
        centre, allowance = self._f.rate_gate if self._f is not None else self._pre.rate_gate(rate)
        admitted = self.screen.admit_value("roll_rate", rate, centre, allowance, t_s)
        if admitted is None:
            return []
        out: list[Estimate] = []
        if admitted.run:
            last_update_s = (-math.inf if self._f is None or self.trip_s is None
                             else self.trip_s + self._update * self.cfg.update_s)
            for t, r in (x for x in admitted.run if x[0] > last_update_s):
                out += self._use_rate(t, r)
        return out + self._use_rate(t_s, rate)

    def _use_rate(self, t_s: float, rate: float) -> list[Estimate]:
        """A screened roll rate: into the trip's record before roll initiation, else into
        the update interval's bin."""
        self._accept("roll_rate", t_s)
        self._last_rate_s = t_s
        if self._f is None:
            self._pre.add_rate(t_s, rate)
            if self.trip_s is not None and t_s >= self.trip_s:
                self._start(self.trip_s)
            elif self.trip_s is None and self._pre.angle_rad >= self.tuning.trip_angle_rad:
                self._start(t_s, theta0=self._pre.angle_rad)
            else:
                return self._pre_trip(t_s)
        out = self._until(t_s)
        self._bin.append((t_s, rate))
        return out

    def _until(self, t_s: float, through: bool = False) -> list[Estimate]:
        """What is due by a sample at ``t_s`` (or, ``through``, a tick): roll initiation, if
        given and passed; then each update time before ``t_s`` (a tick: up to and including
        it; roll initiation plus whole multiples of `OnlineConfig.update_s`, whichever
        samples were skipped): the roll-rate samples up to it, then its estimate. An estimate
        thus uses every sample stamped at or before its time. After a gap longer than
        `Tuning.max_gap_s` only the last update time is estimated."""
        if self._f is None and self.trip_s is not None and t_s >= self.trip_s:
            self._start(self.trip_s)
        if self._f is None or self.trip_s is None:
            return []
        step = self.cfg.update_s
        if t_s - self.trip_s < (self._update + 0.5) * step:  # half an update short of the
            return []  # next: none due (what follows finds none, for any rounding slack)
        slack = 1e-9 + time_slack_s(t_s) / step  # in updates
        late = (int((t_s - self.trip_s) / step + slack) if through
                else math.ceil((t_s - self.trip_s) / step - slack) - 1)
        if (late - self._update) * step > self.tuning.max_gap_s:
            self._flush(self.trip_s + self._update * step)
            self._update = late - 1
        out: list[Estimate] = []
        while self._update < late:
            self._update += 1
            t_update = self.trip_s + self._update * step
            out.append(self._estimate(t_update, self._flush(t_update)))
        return out

    def _start(self, trip_s: float, theta0: float | None = None) -> None:
        """Roll initiation at ``trip_s``: draw the particles."""
        self.trip_s = trip_s
        tu, cfg = self.tuning, self.cfg
        prior = self._pre.prior(trip_s, theta0)
        try:
            p = Particles.draw(tu.particles, prior, self.priors, tu.prior_widen, DIM, cfg.r_m,
                               cfg.k_m, cfg.g_m_s2, self._rng,
                               (tu.shape_median, tu.shape_sd_log))
        except ValueError as exc:
            raise OnlineError(f"online estimator at roll initiation (t = {trip_s:.3f} s): "
                              f"{exc}") from None
        disc = Discrepancy(tu)
        disc.start(prior.theta0_sd, tu.radius_sd_rel * cfg.r_m)
        self._f = Filter(p, disc, cfg, trip_s, self._rng)
        self._update = 0
        self._bin = [(t, r) for t, r in self._bin if t > trip_s]
        self.label.start(trip_s)

    def _flush(self, t_s: float) -> State | None:
        """The roll-rate samples since the last update, weighed at the update time ``t_s``
        (`Filter.rate_interval`)."""
        samples, self._bin = self._bin, []
        clipped, self._clipped = self._clipped, []
        if self._f is None:
            return None
        self._rate_still.add(t_s, samples)
        return self._f.rate_interval(t_s, samples, clipped)

    def _observe(self, stream: str, t_s: float, value: float) -> None:
        """Screen and use a roll angle or a position after roll initiation."""
        assert self._f is not None

        def admit(centre: float, allowance: float) -> bool:
            # a position or angle run taken: its latest value supersedes the earlier ones
            return self.screen.admit_value(stream, value, centre, allowance, t_s) is not None

        if not self._f.observe(stream, t_s, value, admit):
            return
        self._accept(stream, t_s)
        if stream == "position":
            self._positions += 1
        else:
            self._angles.add(t_s, value)

    def _pre_trip(self, t_s: float) -> list[Estimate]:
        """Before roll initiation: an estimate (no prediction) every update interval."""
        if t_s - self._last_emit < self.cfg.update_s - 1e-9 - time_slack_s(t_s):
            return []
        self._last_emit = t_s
        est = self._pre.estimate(t_s, self.trip_s)
        if self._keep:
            self.estimates.append(est)
        return [est]

    def _estimate(self, t_s: float, state: State | None = None) -> Estimate:
        """The estimate at update time ``t_s`` (``state``: the model's then, if known)."""
        f = self._f
        assert f is not None and self.trip_s is not None
        f.advance(t_s)
        state = f.at(t_s) if state is None else state
        span = self._angles.interval()
        if span is not None and f.censor(state, span):
            state = f.at(t_s)
        rate_live = t_s - self._last_rate_s <= self.tuning.fast_tau_s
        f.p.follow(state)
        # a measured roll rate says whether the vehicle is still; angles, only without one
        still = 1.0 if rate_live else self._angles.still_probability(t_s)
        last = self._angles.last_rad
        face = ((last, self.tuning.rest_on_face)
                if self._angles.stepped and last is not None and not rate_live else None)
        pr = predict(f.p, f.disc, state, t_s - self.trip_s, self.cfg.r_m,
                     self.tuning.sensor_rest_rate_rad_s, self.tuning.decel_factor, rate_live,
                     still, face)
        # with a roll rate, rest is declared once the particles have been at rest for the
        # hold and the roll rate's trend keeps the vehicle still (fit.online.rate_still)
        probs = pr.phase_probability
        if rate_live and probs[Phase.REST] > 0:
            probs = with_trend(probs, self._rate_still.still_probability(t_s))
        phase = self.label.update(t_s, probs, held=pr.phase_probability)
        sd = f.measured_sd_rad_s
        self._rest.update(t_s, pr.omega_rad_s, pr.omega_sd_rad_s if sd is None else sd)
        tf_s, tf_sd_s = (self._rest.rest() if phase == Phase.REST
                         else (self.trip_s + pr.tf_s, pr.tf_sd_s))
        df_sd, thetaf_sd = pr.bands(self.tuning, phase == Phase.REST)
        contact = self.cfg.first_contact_s
        if contact is None and Phase.SLIDING in self.label.first_s:
            contact = self.trip_s + pr.t1_s
        est = Estimate(
            t_s=t_s, phase=phase, df_m=pr.df_m, df_sd_m=df_sd, thetaf_rad=pr.thetaf_rad,
            thetaf_sd_rad=thetaf_sd, tf_s=tf_s, tf_sd_s=tf_sd_s,
            speed_m_s=pr.v_m_s, distance_m=pr.d_m, roll_rate_rad_s=pr.omega_rad_s,
            roll_angle_rad=pr.theta_rad, f_s=pr.f_s, h1_m=pr.h1_m, h2_m=pr.h2_m,
            trip_s=self.trip_s, first_contact_s=contact,
            peak_s=self.label.first_s.get(Phase.ROLLING), phase_probability=probs)
        if self._keep:
            self.estimates.append(est)
        return est
