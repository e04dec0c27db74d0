"""What the streaming estimator is told (`OnlineConfig`) and every number it was tuned with
(`Tuning`), each with its meaning and unit. SI throughout."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from fit.errors import OnlineError
from fit.model.units import G_STANDARD_M_S2, deg_to_rad


def time_slack_s(t_s: float) -> float:
    """How much a time near ``t_s`` (s) may be off by its rounding alone: four units in the
    last place of ``t_s`` (a few fs at 10 s, 1 µs at 1.3·10⁹ s), added to the estimator's
    time comparisons so that stamps on an epoch clock fall on the update times and windows
    as the same record's times from 0 do."""
    return 4 * math.ulp(t_s)


UPDATE_S = 0.02
"""The time between two estimates by default, s (50 Hz). Each update weighs the roll-rate
samples since the last as their average (`fit.online.discrepancy.gain_h`), so that a longer
interval (`OnlineConfig.update_s`) loses little of what they measure; it costs the
estimates' time resolution and saves most of the estimator's work, which is per update
(docs/online.md, Speed)."""
ASSUMED_V0_M_S = 18.0
"""The centre of the trip-speed prior when no speed is given, no GPS speed came before trip
and no position has been seen, m/s (40 mph; Table 3's trip speeds have median 18.6 m/s)."""
MAX_SPEED_M_S = 150.0
"""No vehicle in a rollover test moves faster, m/s (335 mph; Table 3's fastest trip is 26 m/s).
The screen (`fit.online.screen`) takes what it rules out as impossible values, never data: a
GPS speed below 0 or over it; a roll rate over it ÷ k (the whole kinetic energy in roll about
the CG); a distance from the trip point over a roll radius plus it times the time since
roll initiation; a roll angle over a whole roll plus that roll rate times the time since
(before roll initiation: over a whole roll)."""


@dataclass(frozen=True)
class Tuning:
    """The estimator's tuned numbers. The likelihood power and the discrepancy scales were
    calibrated once on the physics development split (`ingest.synth.physics_tests.DEV_SEEDS`,
    each test's mean over three particle seeds: `bench/calibrate_online.py
    --estimator-seeds 3`); the sensor numbers are the instruments' stated errors. The four
    scales of the roll-rate and distance discrepancy (`fast_sd_rad_s`, `slow_walk_rad_s`,
    `slope_walk_rad_s2`, `distance_walk_m`) move together (`discrepancy_scale=...`). The
    rule: of the powers 1, 0.5 and 0.25 and the factors 0.625, 0.75, 0.875 and 1 on the
    scales (1.2 rad/s, 0.24 rad/s, 0.32 rad/s², 0.4 m at 1), those at which every input
    kind's median 1-σ coverage of df and of θf is at least the nominal 68 % and its lowest
    (one test's) at least 30 %, with the settling (`settle_sd_rad`, `settle_sd_m`) in the
    bands, on the development split and then on the check split (`CHECK_SEEDS`); of those,
    the one most often within 10 % from half-time on the development split (a setting is
    kept unless another is more accurate). Power 1 with factor 0.75 meets the bands'
    criteria on both splits, less accurately (development 58/48/62 % of the tests within
    10 %, against 61/48/64 % at power 0.5; check 69/61/68 % against 76/67/76 %); power 0.5
    with factor 0.625 meets them on the development split, no more accurately (58/52/63 %).
    So power 0.5 and factor 0.75. Then the bands' scale (`band_scale`), which the filter
    does not see: the root mean square of the standardised errors before rest at scale 1,
    0.77 on the development split (0.73 on the check split), so 0.8.

    Attributes:
        particles: number of weighted parameter sets. A test's band coverage moves with
            the seed the particles are drawn with, and a kind's lowest band (one test's)
            most: on the physics check split, the quarter-roll video kind's lowest bands over
            particle seeds 0, 1, 2 are 31/32, 23/8 and 17/30 % (df/θf) with 600 particles and
            33/33, 37/34 and 38/34 % with 1200 (`bench/online_eval.py --physics check
            --estimator-seed S --set particles=N`); with 2400 the development split's
            lowest bands are no higher than with 1200. The speed criterion is met with 1200
            (docs/online.md, Speed).
        resample_ess: resample when the effective sample size falls below this fraction.
        update_ess_floor: no single update may take the effective sample size below this
            fraction of what it was: where a sample's likelihood would, its power is
            lowered to the largest that does not (adaptive tempering). A rigid body's roll
            rate steps by up to 5 rad/s at an impact within one update, ten or more SDs of
            the discrepancy's one-step prediction, and at full weight one such step would
            hand the whole set to the few parameter sets whose model happens to rise or
            fall fastest there (at first contact, the prior's highest f_s). Half, as for
            resampling; not calibrated.
        jitter_shrink: Liu–West shrinkage a of the rejuvenation kernel (0 < a < 1): the
            particles are pulled toward their mean by a and jittered by √(1 − a²) of their
            spread, which keeps the spread the posterior had.
        likelihood_power: the power η (0 < η ≤ 1) each sample's likelihood is raised to in
            the particles' weights (a tempered, or generalised Bayesian, update; the
            discrepancy filter's own means take the full sample): the model and its
            discrepancy are an approximation of a rigid body's roll, and at η = 1 the
            weights follow the roll's short-term structure (its staircase) further than
            where the roll ends warrants: at 1 the estimates are less accurate and the
            lowest bands lower, on the development and check splits alike (the rule above;
            docs/online.md).
        prior_widen: f_s, h1/r and h2/r are drawn from the Table 3 sample's posterior
            predictive (`fit.model.priors.predictive_deviates`: a Student t with n − 1
            degrees of freedom, n = 6 tests per surface for f_s, 11 for h1/r, 12 for h2/r),
            its scale times this.
        fast_sd_rad_s: stationary SD of the fast roll-rate discrepancy (an AR(1) process: the
            impact staircase about the model's line), rad/s.
        fast_tau_s: its correlation time, s; at a particle's model's rest the whole
            roll-rate discrepancy relaxes to 0 with it (`fit.online.discrepancy`). The true
            roll rate less the shape fitted to it in hindsight decorrelates sooner (to 1/e
            after a median 0.16 s on the development split, `bench/rolling_shape.py`), but
            the discrepancy is the data's about each particle's model, and the data's
            evidence prefers 0.3 s to 0.16 s on 36, 23 and 38 of the 40 development tests
            (rate, video, digitised; check 37, 16, 37), which are within 10 % from half-time
            on 61/48/64 % against 62/51/63 % at 0.16 s (`bench/calibrate_online.py --n 40
            --estimator-seeds 3 fast_tau_s=0.16,0.3`).
        slow_walk_rad_s: the persisting roll-rate offset's random walk: its SD after 1 s,
            rad/s.
        slope_walk_rad_s2: the roll-acceleration offset's random walk: its SD after 1 s,
            rad/s² (a deceleration that is not constant).
        decel_factor: the deceleration the remaining roll is predicted with, the model's
            deceleration now less the filtered offset of the roll acceleration, is within
            this factor of the model's.
        shape_median, shape_sd_log: the prior of the rolling phase's shape q
            (`fit.online.trajectory`: the roll rate falls as (1 − τ/T)^q; the paper's
            constant deceleration is q = 1), log-normal: its median and the SD of log q.
            From the physics development split (`bench/rolling_shape.py`): the q of a power
            law fitted in hindsight to each test's true roll rate from the peak to rest,
            0.30–1.06 (one test of 40 at 1 or more).
        distance_walk_m: the distance discrepancy, a random walk while the vehicle moves (at
            rest it does not walk): its SD after 1 s of motion, m.
        radius_sd_rel: the SD of how much further than r the CG goes per radian rolled,
            over r: on the physics development split, from the peak to rest, the median
            |d/(r·θ) − 1| is 0.09 (a normal SD of 0.14; the median ratio is 0.92). Its mean
            is 0: the model's own d = r·θ.
        settle_sd_rad, settle_sd_m: the settling after the roll: a vehicle whose roll rate
            has fallen to the rest rate mostly rocks back onto the face it came from, or
            creeps, before it is still; on the physics development split the roll angle
            and CG distance change from the first time after the peak the roll rate is
            under `rest_rate_rad_s` to rest by 0.046 roll and 0.39 m (root mean square;
            `bench/rolling_shape.py`), which the model, at rest when its roll rate is 0,
            does not predict. Until rest is declared, θf's and df's variances have these
            squared added (a zero-mean term: θf stays at or above the angle measured), rad
            and m.
        band_scale: the factor on θf's and df's published SDs until rest is declared (the
            predictions; at rest the SDs are the particles' own, what has been measured):
            the root mean square of the standardised errors, (estimate − final) / SD, of the
            estimates from roll initiation to the true rest at band scale 1, over every input
            kind's development tests, θf and df alike (`bench/calibrate_online.py`, the
            column "RMS z"). It makes the bands as wide as the errors are on average (the
            Gaussian predictive likelihood of the errors is then the highest); the filter
            does not see it. The particles' spread and the discrepancy's carried variance
            are each about half of θf's variance; both are wider than the errors on most
            tests (the tempered likelihood and the scales were chosen for the worst ones).
        rest_on_face: the share of vehicles that come to rest on a face (a whole number of
            quarter rolls from upright: wheels, side, roof), the one nearest the farthest
            angle they reached: 33 of 40 on the physics development split, the others
            leaning 11–42° off one (`bench/rolling_shape.py`). Quarter-roll video angles
            cannot tell the angles within a quarter roll apart, so with them (and no live
            roll rate) θf is a mixture (`fit.online.predict`): with this probability each
            particle's face, else its end of roll.
        rate_noise_rad_s: the roll-rate sensor's white noise, rad/s per sample.
        angle_sd_rad: the reading error of a roll angle (video, digitised), rad, where the
            data do not state it (`OnlineConfig.angle_sd_rad`).
        angle_time_sd_s: the timing error of a roll angle (video frames), s; it adds the
            roll rate times this to the angle's error.
        position_sd_m: the error of a CG position, m, where the data do not state it.
        gps_sd_m_s: the error of a GPS speed, m/s.
        gps_window_s: the GPS speeds averaged for the trip speed: those of this long before
            trip, s.
        given_v0_rel, given_omega0_rel: the relative SDs of a given trip speed and roll rate.
        given_theta0_rad: the SD of a given roll angle at trip, rad.
        given_t1_s: the SD of a given first-contact time, s.
        t1_range_s: the prior of the first-contact time after trip when it is not given
            (uniform), s.
        v0_prior_sd_m_s: the SD of the trip-speed prior about `ASSUMED_V0_M_S`, m/s.
        rest_rate_rad_s: the roll rate under which the vehicle is still, rad/s (as
            `ingest.events` and the physics truth mark rest): without a live roll rate, a
            particle past its model rest is at rest with the probability that the roll
            angles say it rolls slower (`fit.online.angles.RollAngles`: the digitised
            angles of the last `rest_hold_s`, or the time since the last quarter-roll step) ...
        sensor_rest_rate_rad_s: ... and with a roll-rate sensor, while its filtered roll
            rate is under this, rad/s: under `rest_rate_rad_s` by a margin the sensor
            resolves (0.3 deg/s per update), so that a vehicle creeping or balancing on an
            edge at 7–10 deg/s before it rocks back is not at rest (calibrated on the
            development split); and the line through the roll rates of the last
            `rest_hold_s`, carried `rest_hold_s` on, must be under it too
            (`fit.online.rate_still`).
        phase_margin: the published phase changes when another phase's probability exceeds
            the current one's by this much ...
        rest_hold_s: ... and to rest only once it has done so for this long, s (as
            `ingest.events` marks rest: the roll rate below 10 deg/s for 0.5 s, and its
            trend then, `fit.online.rate_still`).
        rest_band_rad_s: once at rest, when the vehicle came to rest is timed where the roll
            rate fell through a band this wide (one SD, rad/s) about `rest_rate_rad_s`,
            added in quadrature to the SD of the roll rate measured
            (`fit.online.phase.RestTime`): the roll rate's fall under the rest rate is not
            the vehicle's rest to better than that (it slides on, it rocks), however well a
            sensor measures it. 7 deg/s: with it the rest time is within its SD in 82 % of
            the development split's roll-rate tests and 75 % of the check split's (85 % and 90 %
            at 10 ms updates; `bench/rest_time.py`); its errors are heavy-tailed
            (most under 20 ms, some to 0.5 s), so that no one SD suits both.
        gate_sd: a sample more than this many predictive SDs ...
        rate_jump_rad_s, angle_jump_rad, distance_jump_m, speed_jump_m_s: ... plus this much
            from the predicted value is an outlier (the largest change an impact makes).
        resync_samples: that many consecutive rejected samples of one stream that agree with
            each other (within the jump) are taken as data: the state was wrong, not them.
        max_gap_s: a stamp more than this far ahead of the clock is a time jump, s.
        stuck_s: a run of identical roll-rate values longer than this is a dead sensor, s.
        trip_angle_rad: with no roll initiation given, it is when the roll angle (the roll
            rate integrated from a level start) reaches this, rad.
    """

    particles: int = 1200
    resample_ess: float = 0.5
    update_ess_floor: float = 0.5
    jitter_shrink: float = 0.97
    likelihood_power: float = 0.5
    prior_widen: float = 1.0
    fast_sd_rad_s: float = 0.9
    fast_tau_s: float = 0.3
    slow_walk_rad_s: float = 0.18
    slope_walk_rad_s2: float = 0.24
    decel_factor: float = 2.0
    shape_median: float = 0.62
    shape_sd_log: float = 0.28
    distance_walk_m: float = 0.3
    radius_sd_rel: float = 0.1
    settle_sd_rad: float = 0.29
    settle_sd_m: float = 0.39
    band_scale: float = 0.8
    rest_on_face: float = 0.825
    rate_noise_rad_s: float = deg_to_rad(1.0)
    angle_sd_rad: float = deg_to_rad(2.0)
    angle_time_sd_s: float = 0.02
    position_sd_m: float = 0.3
    gps_sd_m_s: float = 0.3
    gps_window_s: float = 2.0
    given_v0_rel: float = 0.02
    given_omega0_rel: float = 0.05
    given_theta0_rad: float = deg_to_rad(2.0)
    given_t1_s: float = 0.02
    t1_range_s: tuple[float, float] = (0.03, 0.5)
    v0_prior_sd_m_s: float = 6.0
    rest_rate_rad_s: float = deg_to_rad(10.0)
    sensor_rest_rate_rad_s: float = deg_to_rad(7.0)
    phase_margin: float = 0.2
    rest_hold_s: float = 0.5
    rest_band_rad_s: float = deg_to_rad(7.0)
    gate_sd: float = 6.0
    rate_jump_rad_s: float = 10.0
    angle_jump_rad: float = np.pi
    distance_jump_m: float = 10.0
    speed_jump_m_s: float = 10.0
    resync_samples: int = 20
    max_gap_s: float = 2.0
    stuck_s: float = 0.05
    trip_angle_rad: float = deg_to_rad(45.0)


ROLLING_SHAPES = ("physics", "paper")
"""The priors of the rolling phase's shape a user can choose (`rolling_shape`)."""


def rolling_shape(name: str, tuning: Tuning | None = None) -> Tuning:
    """``tuning`` (default `Tuning()`) with the rolling shape's prior ``name``: "physics",
    its own (`Tuning.shape_median`, `shape_sd_log`: the rigid-body rollovers'), or "paper",
    the paper's constant deceleration (q = 1 for every particle).

    Raises:
        OnlineError: another name.
    """
    base = Tuning() if tuning is None else tuning
    if name == "physics":
        return base
    if name == "paper":
        return replace(base, shape_median=1.0, shape_sd_log=0.0)
    raise OnlineError(f"online estimator: rolling shape {name!r} is not one of "
                      f"{', '.join(ROLLING_SHAPES)}")


@dataclass(frozen=True)
class OnlineConfig:
    """What the estimator is told (SI; times on the input clock).

    Attributes:
        r_m, k_m: the vehicle.
        surface: "pavement" or "dirt" (selects the f_s prior).
        trip_s, first_contact_s, v0_m_s: given where known (else detected, inferred, or from
            GPS before trip).
        omega0_rad_s, theta0_rad: the roll rate (in the roll direction) and the roll angle at
            roll initiation, given where known (else from the data at the detected trip).
        g_m_s2: gravity.
        clip_rad_s: the roll-rate sensor's range limit (samples at it are clipped), or None.
        position_sd_m, angle_sd_rad: the error (one SD) of a position, m, and of a roll angle's
            reading, rad, where the data state them (`ingest.record.Channel.error_sd`); None:
            `Tuning.position_sd_m`, `Tuning.angle_sd_rad`.
        update_s: time between two estimates, s (`UPDATE_S`).
        seed: the random seed of the particles (the estimator is deterministic per seed).
        prior_leave_out: Table 3 test ids left out of the prior population (to evaluate on a
            bag made from a test with priors that test is not part of).
        tuning: the tuned numbers.

    Raises:
        OnlineError: r_m, k_m, update_s, a stated error, the band scale or the longest
            gap not a positive number, a settling SD or the rest band negative, fewer than
            100 particles, or a likelihood power, rest-on-face probability or ESS floor out
            of range.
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
    position_sd_m: float | None = None
    angle_sd_rad: float | None = None
    update_s: float = UPDATE_S
    seed: int = 0
    prior_leave_out: tuple[str, ...] = ()
    tuning: Tuning = field(default_factory=Tuning)

    def __post_init__(self) -> None:
        for name in ("r_m", "k_m", "update_s", "position_sd_m", "angle_sd_rad"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise OnlineError(f"online estimator: {name} must be a positive number, got "
                                  f"{value}")
        if not 0.0 < self.tuning.likelihood_power <= 1.0:
            raise OnlineError(f"online estimator: likelihood_power must be in (0, 1], got "
                              f"{self.tuning.likelihood_power}")
        for name in ("band_scale", "max_gap_s"):
            value = getattr(self.tuning, name)
            if not (np.isfinite(value) and value > 0):
                raise OnlineError(f"online estimator: {name} must be a positive number, got "
                                  f"{value}")
        for name in ("settle_sd_rad", "settle_sd_m", "rest_band_rad_s"):
            value = getattr(self.tuning, name)
            if not (np.isfinite(value) and value >= 0):
                raise OnlineError(f"online estimator: {name} must be a number ≥ 0, got "
                                  f"{value}")
        if not 0.0 <= self.tuning.rest_on_face <= 1.0:
            raise OnlineError(f"online estimator: rest_on_face must be in [0, 1], got "
                              f"{self.tuning.rest_on_face}")
        if not 0.0 <= self.tuning.update_ess_floor < 1.0:
            raise OnlineError(f"online estimator: update_ess_floor must be in [0, 1), got "
                              f"{self.tuning.update_ess_floor}")
        if self.tuning.particles < 100:
            raise OnlineError(f"online estimator: at least 100 particles, got "
                              f"{self.tuning.particles}")

    @property
    def position_error_m(self) -> float:
        """The error of a position the estimator takes (one SD), m."""
        return self.tuning.position_sd_m if self.position_sd_m is None else self.position_sd_m

    @property
    def angle_error_rad(self) -> float:
        """The reading error of a roll angle the estimator takes (one SD), rad."""
        return self.tuning.angle_sd_rad if self.angle_sd_rad is None else self.angle_sd_rad
