"""Predictions anchored on the measurements, and the phase probabilities, from the particles.

For each particle, at time t:

- the motion now is its model state plus its filtered discrepancy (`fit.online.discrepancy`):
  roll angle θ̂ = θ_model + ANGLE + OFFSET (so it follows the measured angle, or the integrated
  measured roll rate), roll rate ω̂ = ω_model + FAST + SLOW, distance d̂ = d_model + DIST
  + r·(ANGLE since the model began to roll) (`fit.online.particles.Particles.distance`);
- the remaining motion is the model's closed form started from that state: the slow part of
  the roll-rate discrepancy persists (the roll goes on at ω_model + SLOW), the fast part
  decays with its correlation time; airborne until t1, sliding until v = ω·r (where the roll
  stops first, on at the sliding deceleration until the vehicle stops), rolling at the
  particle's shape q (`fit.online.trajectory`) from the roll rate and its model's deceleration
  D now until the roll rate reaches 0: q·ω/D later, after a roll of q/(q + 1)·ω²/D. A
  particle whose model is at rest rolls on only by its roll-rate discrepancy's relaxation,
  τ·(FAST + SLOW) (`fit.online.discrepancy`);
- so θf = θ̂ + remaining roll ≥ θ̂: never below the angle measured so far; df = d̂ +
  remaining distance (the rolling part of it r + RADIUS per radian); tf = t + remaining
  time;
- θf, df and tf are the particles' weighted medians, their SDs the particles' weighted
  spread plus the discrepancy's own variance over the remaining time: the remaining roll
  goes as 1/deceleration, so the particles' predictions are skewed high, and their mean
  sits above most of them;
- with quarter-roll steps (and no live roll rate), which cannot tell the angles within a
  quarter roll apart, θf is a mixture: with probability `Tuning.rest_on_face` the face a
  vehicle comes to rest on, else the end of roll. A particle still rolling rests on the
  face of its end of roll (its farthest angle), never below the last step: the expected
  face given that end's own spread (`expected_face`), the nearest where it is known to
  well within a quarter roll, the end itself where it is not; one at its model's rest, on
  the last step (had it fallen onto the next face, it would have crossed that step).

A particle is at rest once its remaining time is 0 and, while a roll rate is being measured,
its filtered roll rate is below `Tuning.sensor_rest_rate_rad_s`, and otherwise with the
probability that the roll angles are still (`fit.online.angles.RollAngles`); a particle
past its model rest whose data still roll is rolling again (rest is not absorbing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import ndtr

from fit.model import Phase
from fit.online.angles import QUARTER_RAD
from fit.online.config import Tuning
from fit.online.discrepancy import (
    ANGLE,
    DIST,
    FAST,
    OFFSET,
    RADIUS,
    SLOPE,
    SLOW,
    BoolArray,
    Discrepancy,
)
from fit.online.particles import FS, H1, H2, Particles
from fit.online.trajectory import AIRBORNE, REST, ROLLING, State, Trajectories

FloatArray = npt.NDArray[np.float64]
Part = FloatArray | float
"""A per-particle quantity, or a scalar where it is the same for all."""


@dataclass(frozen=True)
class Prediction:
    """Weighted summaries of the particles at one time (SI; times from roll initiation)."""

    thetaf_rad: float
    thetaf_sd_rad: float
    df_m: float
    df_sd_m: float
    tf_s: float
    tf_sd_s: float
    theta_rad: float
    omega_rad_s: float
    omega_sd_rad_s: float
    d_m: float
    v_m_s: float
    f_s: float
    h1_m: float
    h2_m: float
    t1_s: float
    phase_probability: tuple[float, float, float, float, float]
    """P(pre-trip) (always 0 after trip), P(airborne), P(sliding), P(rolling), P(rest)."""

    def bands(self, tuning: Tuning, at_rest: bool) -> tuple[float, float]:
        """The published SDs of df (m) and θf (rad): until rest is declared, the particles'
        with the settling the model does not predict (`Tuning.settle_sd_m`,
        `settle_sd_rad`), scaled by `Tuning.band_scale` (the predictions' calibration); at
        rest, the particles' own (what has been measured)."""
        if at_rest:
            return self.df_sd_m, self.thetaf_sd_rad
        return (tuning.band_scale * math.hypot(self.df_sd_m, tuning.settle_sd_m),
                tuning.band_scale * math.hypot(self.thetaf_sd_rad, tuning.settle_sd_rad))


def _to_rolling(tr: Trajectories, st: State, d: FloatArray, omega_slow: FloatArray,
                t_rel: float, r_m: float, sliding: BoolArray
                ) -> tuple[FloatArray, Part, Part, Part, Part, Part, Part]:
    """The particles not rolling yet (``sliding``: airborne or sliding; every other rolls
    on from its roll rate now): airborne to first contact at the model's rates, then
    sliding until v = ω·r (closing at α1·r + f_s·g > 0 for a valid set), at α1 plus the
    filtered offset while sliding now; where that stops the roll first, the vehicle slides
    on at a1 until it stops too. Returns the roll rate at the start of the rolling still to
    come (rad/s; the slow roll rate now where rolling), and the time (s), roll (rad) and
    distance (m) to first contact, then sliding (0 where none is left: scalars where no
    particle has any)."""
    if not sliding.any():
        return omega_slow, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    pre = np.flatnonzero(sliding)
    air = st.phase[pre] == AIRBORNE
    dt_air, th_air, d_air = (np.zeros_like(omega_slow) for _ in range(3))
    t_sl, th_sl, d_sl = (np.zeros_like(omega_slow) for _ in range(3))
    w2 = omega_slow.copy()
    w_pre, v_pre, a1 = omega_slow[pre], st.v_m_s[pre], tr.a1[pre]
    dt = np.where(air, tr.t1[pre] - t_rel, 0.0)
    alpha1 = np.where(air, tr.alpha1[pre], tr.alpha1[pre] + d[pre, SLOPE])
    closing = np.maximum(alpha1 * r_m - a1, 1e-6)
    t = np.maximum(v_pre - w_pre * r_m, 0.0) / closing
    t_stop = np.where(alpha1 < 0, w_pre / np.maximum(-alpha1, 1e-9), np.inf)
    stops = t_stop < t  # the roll stops while sliding ...
    t = np.minimum(t, t_stop)
    dt_air[pre], th_air[pre], d_air[pre] = dt, w_pre * dt, v_pre * dt
    th_sl[pre] = w_pre * t + 0.5 * alpha1 * t**2
    d_sl[pre] = v_pre * t + 0.5 * a1 * t**2
    w2[pre] = w_pre + alpha1 * t
    # ... and the vehicle slides on at a1 until it stops too
    v_end = np.where(stops, np.maximum(v_pre + a1 * t, 0.0), 0.0)
    decel = np.maximum(-a1, 1e-6)
    t_sl[pre] = t + v_end / decel
    d_sl[pre] = d_sl[pre] + 0.5 * v_end**2 / decel
    return np.maximum(w2, 0.0), dt_air, th_air, d_air, t_sl, th_sl, d_sl


FACES_SDS = 6.0
"""`expected_face` sums the faces within this many SDs of the end: those further off hold
under 1e−8 of the probability."""


def expected_face(end_rad: FloatArray, sd_rad: FloatArray) -> FloatArray:
    """The expected face (the whole quarter roll nearest) of ends of roll N(``end_rad``,
    ``sd_rad``²), rad: the faces weighted by their probabilities; the nearest where the SD
    is 0, the end itself where the SD is half a quarter roll or more (the rounding then
    averages out: its periodic part, (quarter/π)·exp(−2π²·SD²/quarter²) at most, is under
    0.003 of a quarter roll, 0.2°)."""
    u = end_rad / QUARTER_RAD
    s = sd_rad / QUARTER_RAD
    out = u.copy()
    near = s < 0.5
    if near.any():
        un, sn = u[near], np.maximum(s[near], 1e-12)
        centre = np.round(un)
        about = math.ceil(FACES_SDS * float(sn.max()) + 0.5)
        # the face rises by one past each half-quarter between them
        edges = centre + (np.arange(-about, about) + 0.5)[:, None]
        out[near] = centre - about + ndtr((un - edges) / sn).sum(axis=0)
    return np.asarray(QUARTER_RAD * out)


def _weighted_medians(rows: FloatArray, weights: FloatArray) -> list[float]:
    """Of each row of values, the smallest value at which the weights of the values at or
    below it reach half of all."""
    order = rows.argsort(axis=1)
    cum = weights[order].cumsum(axis=1)
    # in each row, the number of partial sums short of half (each row's sums are sorted)
    at = np.minimum((cum < 0.5 * cum[:, -1:]).sum(axis=1), rows.shape[1] - 1)
    which = np.arange(rows.shape[0])
    values: list[float] = rows[which, order[which, at]].tolist()
    return values


def predict(p: Particles, disc_filter: Discrepancy, st: State, t_rel: float, r_m: float,
            rest_rate_rad_s: float, decel_factor: float, rate_live: bool,
            angle_still: float = 1.0, face: tuple[float, float] | None = None
            ) -> Prediction:
    """The predictions at ``t_rel`` s from roll initiation, where the particles' model state
    is ``st`` (see the module docstring); ``rate_live``: a roll rate was measured within the
    last update or so; ``angle_still``: the probability that the recent roll angles are
    those of a vehicle at rest (`fit.online.angles.RollAngles`); ``face``: with quarter-roll
    steps, the last step (rad) and the probability that the vehicle rests on a face."""
    tr = p.traj
    d = p.disc
    w = p.weights
    theta_now = st.theta_rad + d[:, ANGLE] + d[:, OFFSET]
    omega_now = st.omega_rad_s + d[:, FAST] + d[:, SLOW]
    # a particle at its model's rest rolls on only by its discrepancy's relaxation (`future`)
    model_rest = st.phase == REST
    omega_slow = np.where(model_rest, 0.0, np.maximum(st.omega_rad_s + d[:, SLOW], 0.0))
    dist_now = p.distance(st, r_m)
    sliding = st.phase < ROLLING  # airborne or sliding
    w2, dt_air, th_air, d_air, t_sl, th_sl, d_sl = _to_rolling(tr, st, d, omega_slow, t_rel,
                                                              r_m, sliding)
    # rolling until ω = 0: at the model's deceleration (now where rolling, else its shape's at
    # the start of rolling), less the filtered offset of the roll acceleration where rolling
    # now (bounded); what that offset's uncertainty does to the remaining roll, from the
    # remaining roll at the offset ± its SD (bounded the same way)
    own = np.maximum(np.where(st.phase == ROLLING, -st.alpha_rad_s2, -tr.decel_peak), 1e-6)
    bound = np.log(decel_factor)
    slope_sd = math.sqrt(max(float(disc_filter.P[SLOPE, SLOPE]), 0.0))  # 0 at rest

    # at the offset, the offset − its SD, the offset + its SD (rows)
    offsets = d[:, SLOPE] + np.array([[0.0], [-slope_sd], [slope_sd]])
    decels = own * np.exp(np.minimum(np.maximum(-offsets / own, -bound), bound))
    if sliding.any():
        decels = np.where(sliding, own, decels)
    decel = decels[0]
    # at shape q from a roll rate w2 and a deceleration D: the rest comes after q·w2/D, the
    # roll to it is q/(q + 1)·w2²/D (fit.online.trajectory)
    t_roll = tr.q * w2 / decel
    per_decel = tr.roll_share * w2 * w2
    th_roll = per_decel / decel
    var_slope = (0.5 * per_decel * (1 / decels[1] - 1 / decels[2])) ** 2
    remaining_s = dt_air + t_sl + t_roll
    extra, var_theta, _, cov_dist, cov_radius = disc_filter.future(d, remaining_s,
                                                                   model_rest)
    var_theta = var_theta + var_slope
    extra = np.maximum(extra, -(th_air + th_sl + th_roll))
    roll_left = th_air + th_sl + th_roll + extra
    thetaf = theta_now + roll_left
    rolling_left = th_roll + extra
    df = dist_now + d_air + d_sl + (r_m + d[:, RADIUS]) * rolling_left
    # df = model + DIST + r·(ANGLE + the roll still to come) + RADIUS·(the roll still to come
    # while rolling) + the rest of the model's way
    cov = disc_filter.P
    var_df = (cov[DIST, DIST] + 2 * r_m * cov_dist + r_m**2 * var_theta
              + disc_filter.dist_q * remaining_s + rolling_left**2 * cov[RADIUS, RADIUS]
              + 2 * rolling_left * (cov[RADIUS, DIST] + r_m * cov_radius))
    still = (remaining_s <= 0.0) | model_rest
    var_thetaf = var_theta
    if face is not None:
        last_rad, on_face = face
        expected = expected_face(thetaf, np.sqrt(np.maximum(var_theta, 0.0)))
        faces = np.where(still, last_rad, np.maximum(expected, last_rad))
        # the mixture's mean, and its variance about that within each particle
        var_thetaf = var_theta + on_face * (1.0 - on_face) * (thetaf - faces) ** 2
        thetaf = thetaf - on_face * (thetaf - faces)

    nat = p.natural
    # the weighted means in one product: θf, df, the remaining time (whose spreads count),
    # the discrepancy's variances of θf and df, then the state now and the parameters
    rows = np.concatenate((thetaf, df, remaining_s, var_thetaf, var_df, theta_now, omega_now,
                           dist_now, st.v_m_s, nat[:, FS], nat[:, H1], nat[:, H2], tr.t1)
                          ).reshape(13, -1)
    mean = rows @ w
    spread = ((rows[:3] - mean[:3, None]) ** 2) @ w
    omega_var = (float(((omega_now - mean[6]) ** 2) @ w) + cov[FAST, FAST]
                 + 2 * cov[FAST, SLOW] + cov[SLOW, SLOW])
    at_rest = still & ((np.abs(omega_now) < rest_rate_rad_s) if rate_live else True)
    # not at rest: the model's phase now, a particle past its model's rest rolling
    phase = np.where(at_rest, REST, np.minimum(st.phase, ROLLING))
    probs = np.bincount(phase, weights=w, minlength=5)[:5]
    moving = probs[Phase.REST] * (1.0 - angle_still)  # at its model's rest, the angles roll
    probs[Phase.REST] -= moving
    probs[Phase.ROLLING] += moving
    m: list[float] = mean.tolist()
    # the published θf, df and rest time are the particles' weighted medians (their SDs are
    # the distribution's, about its mean): the remaining roll goes as 1/deceleration, so the
    # particles' spread is skewed high, and the mean sits above most of them
    m[:3] = _weighted_medians(rows[:3], w)
    return Prediction(
        thetaf_rad=m[0], thetaf_sd_rad=math.sqrt(float(spread[0]) + m[3]),
        df_m=m[1], df_sd_m=math.sqrt(float(spread[1]) + m[4]),
        tf_s=t_rel + m[2], tf_sd_s=math.sqrt(float(spread[2])),
        theta_rad=m[5], omega_rad_s=m[6], omega_sd_rad_s=math.sqrt(omega_var), d_m=m[7],
        v_m_s=m[8],
        f_s=m[9], h1_m=m[10] * r_m, h2_m=m[11] * r_m, t1_s=m[12],
        phase_probability=(0.0, float(probs[1]), float(probs[2]), float(probs[3]),
                           float(probs[4])))
