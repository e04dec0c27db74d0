"""The likelihood: the data are the model plus a correlated discrepancy plus sensor noise.

A rigid vehicle does not decelerate smoothly: its roll rate is a staircase (flat in flight,
stepping at each impact) about the model's straight lines, and its deceleration changes over
the roll. Residuals are therefore not white. Each particle's data are modelled as its model
motion plus a discrepancy process, linear and Gaussian (state `DIM` = 8):

- ``FAST``: an AR(1) (Ornstein–Uhlenbeck) roll-rate discrepancy, stationary SD
  `Tuning.fast_sd_rad_s`, correlation time `Tuning.fast_tau_s`: the staircase;
- ``SLOW``: a roll-rate offset that persists, a random walk (`Tuning.slow_walk_rad_s` after
  1 s) driven also by ...
- ``SLOPE``: an offset of the roll acceleration, itself a random walk
  (`Tuning.slope_walk_rad_s2` after 1 s): a deceleration that is not the model's constant;
- ``ANGLE``: the roll-angle discrepancy, the integral of FAST and SLOW;
- ``DIST``: a distance discrepancy, a random walk while the vehicle moves
  (`Tuning.distance_walk_m` after 1 s): it does not grow at rest;
- ``GAIN``: what ANGLE gained since the last update (set to 0 at each, `restart_gain`);
- ``OFFSET``: the roll angle at roll initiation less its prior mean, a constant
  (`Discrepancy.start`). The model's motion does not depend on it (only its angles, by adding
  it), so it is filtered here exactly rather than carried by the particles, where the
  resampling would lose its spread: a roll rate never sees it, roll angles do;
- ``RADIUS``: how much further (m per radian) than the model's r the vehicle's CG goes per
  radian it rolls, a constant (prior SD `Tuning.radius_sd_rel` · r): a body that is not a
  cylinder does not roll on like one. DIST gains RADIUS times the roll while rolling.

A particle whose model is at rest has no motion for SLOW and SLOPE to be offsets of: there
FAST and SLOW relax to 0 as FAST does (ANGLE gaining their integral) and SLOPE is 0, while
FAST keeps its noise (a vehicle rolling on past every model's rest is still followed). The
covariance, common to the particles, steps as the two transitions' mixture (`predict`).

The roll-rate samples between two updates are taken together: their mean is the average roll
rate over the interval, model + GAIN / interval + noise (`gain_h`), which is what a 1 kHz
sensor's samples say (their integral is the roll angle, exactly as the data integrate it).
Taken as a point value of FAST + SLOW at their mean time, they would leave unseen how FAST
moved within the interval, and the filtered roll angle would stray from the integrated roll
rate by about 0.03 rad in 6 s; only a sensor too slow to fill the interval is taken so
(`fit.online.filtering`). A roll angle sees model + ANGLE + OFFSET + reading error,
a position model + r·ANGLE + DIST + error (`position_h`; ANGLE counted from where the
particle's model began to roll, `fit.online.particles.Particles.distance`): a roll the data
are ahead of or behind the model by carries the vehicle r per radian further or less, as the
model's rolling does (d = r·θ), and DIST is what the distance strays from that (slip,
bounces, what the sliding phase left). Given a particle's parameters the discrepancy is a Kalman
filter; its covariance is the same for every particle (the same dynamics and the same
samples), so only its mean is kept per particle (Rao–Blackwellisation) and the particle's
weight is multiplied by the filter's predictive density of each sample (raised to
`Tuning.likelihood_power`: a tempered update).

The scales are calibrated once, on the physics development split (`bench/calibrate_online.py`),
for the predictions' bands: how far the roll's remaining deceleration strays from the
model's. They are not estimated per record from the short-term scatter of the roll rate, which
says little about that (a staircase is flat most of the time).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.special import log_ndtr

from fit.online.config import Tuning

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)
DIM = 8
FAST, SLOW, SLOPE, ANGLE, DIST, GAIN, OFFSET, RADIUS = range(DIM)
RATE_H: FloatArray = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
ANGLE_H: FloatArray = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0])
DIST_H: FloatArray = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
_EYE = np.eye(DIM)


def gain_h(interval_s: float) -> FloatArray:
    """How the mean roll rate of the samples over the last ``interval_s`` (s) sees the
    discrepancy: GAIN per second of the interval."""
    h = np.zeros(DIM)
    h[GAIN] = 1.0 / interval_s
    return h


def position_h(r_m: float) -> FloatArray:
    """How a position sees the discrepancy: DIST plus r (m) per radian of ANGLE (the
    particle's angle discrepancy when its model began to roll goes into the model value)."""
    return np.asarray(DIST_H + r_m * _EYE[ANGLE])


def _conditioned(P: FloatArray, K: FloatArray, H: FloatArray, noise_var: float) -> FloatArray:
    """The covariance ``P`` after a sample seen through ``H`` with gain ``K`` (Joseph form)."""
    IKH = _EYE - K[:, None] * H
    return np.asarray(IKH @ P @ IKH.T + (K[:, None] * K) * noise_var)


def _truncated(bounds: FloatArray, mu: FloatArray, s: float
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Of normals N(``mu``, ``s``²) truncated to the interval ``bounds`` ([[lower],
    [upper]]): the log probability inside it, the mean's shift in SDs, and the variance's
    factor (0–1). Computed from the tail the interval lies in (`log_ndtr`), so that a
    mean tens of SDs outside the interval has them too (the shift then tends to the
    nearer end's distance, the factor to 0). An end may be infinite (a one-sided bound).
    Short of an upper end only (the next quarter-roll step, at every update with quarter-roll
    angles) or beyond a lower end only (a clipped roll rate), the infinite end's terms,
    which are 0, are left out: the same numbers as `_truncated_in`, to the bit."""
    if math.isinf(lower := float(bounds[0, 0])) and lower < 0:
        b = (bounds[1] - mu) / s
        log_inside = log_ndtr(b)
        rb = np.exp(-0.5 * b * b - LOG_SQRT_2PI - log_inside)
        shift = 0.0 - rb
        b_rb = np.where(np.isfinite(b), b, 0.0) * rb
        return log_inside, shift, np.clip(1.0 - b_rb - shift * shift, 0.0, 1.0)
    if math.isinf(upper := float(bounds[1, 0])) and upper > 0:
        # the mass above the end: its upper tail where the end is above the mean, else 1
        # less the lower tail below it (as `_truncated_in` takes them)
        a = (lower - mu) / s
        upper_tail = a > 0
        tail = log_ndtr(np.where(upper_tail, -a, a))
        log_inside = np.where(upper_tail, tail, np.log1p(-np.exp(tail)))
        ra = np.exp(-0.5 * a * a - LOG_SQRT_2PI - log_inside)
        return log_inside, ra, np.clip(1.0 + a * ra - ra * ra, 0.0, 1.0)
    return _truncated_in(bounds, mu, s)


def _truncated_in(bounds: FloatArray, mu: FloatArray, s: float
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """`_truncated` for any interval."""
    a, b = (bounds - mu) / s
    upper_tail = a > 0  # by symmetry, as the lower tail's [−b, −a]
    lo = log_ndtr(np.where(upper_tail, -b, a))
    hi = log_ndtr(np.where(upper_tail, -a, b))
    log_inside = hi + np.log1p(-np.exp(lo - hi))
    ra = np.exp(-0.5 * a * a - LOG_SQRT_2PI - log_inside)  # density at a over the mass
    rb = np.exp(-0.5 * b * b - LOG_SQRT_2PI - log_inside)
    shift = ra - rb
    # at an infinite end the density is 0 and so is its product with the end
    a_ra = np.where(np.isfinite(a), a, 0.0) * ra
    b_rb = np.where(np.isfinite(b), b, 0.0) * rb
    factor = np.clip(1.0 + a_ra - b_rb - shift * shift, 0.0, 1.0)
    return log_inside, shift, factor


def _truncated_step(P: FloatArray, means: FloatArray, model_value: FloatArray,
                    bounds: FloatArray, H: FloatArray, noise_var: float
                    ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """An assumed-density step on a sample seen through ``H`` (with ``noise_var``) lying in
    ``bounds`` ([[lower], [upper]]), from the means ``means`` (N × `DIM`) and the covariance
    ``P``: each mean moved to its truncated normal's along the gain, the covariance shrunk by
    the particles' mean variance factor, and each particle's log probability of the
    interval (`_truncated`)."""
    S = float(H @ P @ H) + noise_var
    s = math.sqrt(S)
    log_inside, shift, factor = _truncated(bounds, model_value + means @ H, s)
    K = P @ H / S
    return (means + (s * shift)[:, None] * K,
            P - (K[:, None] * K) * S * (1.0 - float(factor.mean())), np.asarray(log_inside))


class Discrepancy:
    """The discrepancy filter's covariance (common to the particles) and its steps, which
    move the particles' means (N × `DIM`)."""

    def __init__(self, tuning: Tuning) -> None:
        self.tau = tuning.fast_tau_s
        self.fast_var = tuning.fast_sd_rad_s**2
        self.slow_q = tuning.slow_walk_rad_s**2
        self.slope_q = tuning.slope_walk_rad_s2**2
        self.dist_q = tuning.distance_walk_m**2
        self.P = np.zeros((DIM, DIM))
        self.P[FAST, FAST] = self.fast_var
        self.P_free: FloatArray | None = None
        """The covariance without the censored observations (`truncate`), which each
        censoring starts from: that the next quarter-roll step has not come by now implies it
        had not come at the earlier updates (the roll goes forward), so each censoring
        replaces the last instead of compounding it. None until the first: it is `P`."""
        self._steps: dict[float, tuple[FloatArray, FloatArray, FloatArray, FloatArray]] = {}

    def predict(self, disc: FloatArray, dt: float, moving: float, rolled_rad: float = 0.0, *,
                free: FloatArray | None = None, still: BoolArray | None = None,
                weights: FloatArray | None = None) -> None:
        """Move the particles' means ``disc`` (in place; and ``free``, their means without the
        censoring, where kept) and the covariances ``dt`` s on, for ``moving`` of which (0–1)
        the vehicle moves and over which it rolls ``rolled_rad`` (rad, while rolling: DIST
        gains RADIUS times it). The particles ``still`` (their model at rest) move as one at
        rest does (`_step`); the covariance, common to all, becomes the mixture of the two
        transitions' by the particles' ``weights`` (an assumed-density step).

        Raises:
            ValueError: ``still`` without ``weights``.
        """
        if still is not None and weights is None:
            raise ValueError("Discrepancy.predict: the particles still need their weights")
        if dt <= 0:
            return
        key = round(dt, 7)
        if key not in self._steps:
            if len(self._steps) > 1000:
                self._steps.clear()
            self._steps[key] = self._step(dt)
        F, Q, R, Q_rest = self._steps[key]
        if rolled_rad:
            F = F.copy()
            F[DIST, RADIUS] = rolled_rad
        rest = still if still is not None and still.any() else None
        at_rest = 0.0 if rest is None or weights is None else float(np.dot(weights, rest))
        walk = self.dist_q * dt * moving

        def moved(P: FloatArray) -> FloatArray:
            out = F @ P @ F.T + Q
            if at_rest > 0.0:
                out = (1.0 - at_rest) * out + at_rest * (R @ P @ R.T + Q_rest)
            out[DIST, DIST] += walk
            return np.asarray(out)

        self.P = moved(self.P)
        if self.P_free is not None:
            self.P_free = moved(self.P_free)
        for means in (disc, free):
            if means is None:
                continue
            if rest is None:
                means[:] = means @ F.T
            else:
                resting = means[rest] @ R.T
                means[:] = means @ F.T
                means[rest] = resting

    def _step(self, dt: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Over ``dt``: the transition and process noise of a particle whose model moves
        (DIST's noise is the caller's), and those of one whose model is at rest (without
        SLOW's and SLOPE's random walks)."""
        tau = self.tau
        phi = math.exp(-dt / tau)
        decay = -math.expm1(-dt / tau)  # 1 − φ
        F = np.eye(DIM)
        F[FAST, FAST] = phi
        F[SLOW, SLOPE] = dt
        F[ANGLE, FAST], F[ANGLE, SLOW], F[ANGLE, SLOPE] = tau * decay, dt, dt * dt / 2
        F[GAIN] = F[ANGLE] - _EYE[ANGLE] + _EYE[GAIN]  # GAIN gains what ANGLE gains
        Q = np.zeros((DIM, DIM))
        # the AR(1)'s white noise (intensity 2σ²/τ) over dt, in FAST and in its integral ANGLE
        # (exact): a roll-rate sample, which sees FAST, thereby also sees what ANGLE gained
        q = 2 * self.fast_var / tau
        Q[FAST, FAST] = self.fast_var * (1 - phi * phi)
        Q[FAST, ANGLE] = Q[ANGLE, FAST] = q * tau * tau * decay * decay / 2
        Q[ANGLE, ANGLE] = q * tau * tau * (dt - 2 * tau * decay + tau * (1 - phi * phi) / 2)
        # white noise on SLOPE (and on SLOW) through the chain SLOPE → SLOW → ANGLE
        qa, qs = self.slope_q, self.slow_q
        chain = (ANGLE, SLOW, SLOPE)
        block = qa * np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6], [dt**4 / 8, dt**3 / 3,
                               dt**2 / 2], [dt**3 / 6, dt**2 / 2, dt]])
        block[:2, :2] += qs * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        Q_rest = Q.copy()  # the AR(1)'s alone
        Q[np.ix_(chain, chain)] += block
        for M in (Q, Q_rest):
            M[GAIN] = M[ANGLE]
            M[:, GAIN] = M[:, ANGLE]
        # at its model's rest: the roll-rate discrepancy (FAST and SLOW) relaxes as FAST does,
        # the angle gaining its integral; SLOPE, a deceleration of a motion that has ended, is 0
        R = np.eye(DIM)
        R[FAST, FAST] = R[SLOW, SLOW] = phi
        R[SLOPE, SLOPE] = 0.0
        R[ANGLE, FAST] = R[ANGLE, SLOW] = R[GAIN, FAST] = R[GAIN, SLOW] = tau * decay
        return F, Q, R, Q_rest

    def start(self, offset_sd_rad: float, radius_sd_m: float) -> None:
        """At roll initiation: the prior SDs of the roll angle then (rad, OFFSET's) and of
        the distance per radian rolled (m, RADIUS's)."""
        for i, sd in ((OFFSET, offset_sd_rad), (RADIUS, radius_sd_m)):
            self.P[i, :] = 0.0
            self.P[:, i] = 0.0
            self.P[i, i] = sd**2

    def restart_gain(self, disc: FloatArray, free: FloatArray | None = None) -> None:
        """At an update: GAIN counts from 0 again (means, in place, and covariances)."""
        disc[:, GAIN] = 0.0
        if free is not None:
            free[:, GAIN] = 0.0
        for P in (self.P, self.P_free):
            if P is not None:
                P[GAIN, :] = 0.0
                P[:, GAIN] = 0.0

    def innovation_var(self, H: FloatArray, noise_var: float, free: bool = False) -> float:
        """The predictive variance of a sample seen through ``H`` with ``noise_var`` (of the
        filter without the censoring, `P_free`, with ``free``; it must be kept)."""
        P = self.P_free if free else self.P
        assert P is not None
        return float(H @ P @ H) + noise_var

    def update(self, disc: FloatArray, model_value: FloatArray, y: float, H: FloatArray,
               noise_var: float, free: FloatArray | None = None) -> FloatArray:
        """Condition on a sample ``y`` (model part ``model_value`` per particle): updates the
        means in place (and the means without the censoring, ``free``, where kept) and the
        covariances; returns each particle's log predictive density."""
        S = self.innovation_var(H, noise_var)
        K = self.P @ H / S
        innov = y - (model_value + disc @ H)
        disc += innov[:, None] * K
        self.P = _conditioned(self.P, K, H, noise_var)
        if self.P_free is not None:
            K_free = self.P_free @ H / self.innovation_var(H, noise_var, free=True)
            self.P_free = _conditioned(self.P_free, K_free, H, noise_var)
            if free is not None:
                free += (y - (model_value + free @ H))[:, None] * K_free
        return np.asarray(-0.5 * innov * innov / S - 0.5 * math.log(2 * math.pi * S))

    def bound(self, disc: FloatArray, model_value: FloatArray, lower: float, upper: float,
              H: FloatArray, noise_var: float, free: FloatArray | None = None) -> FloatArray:
        """Condition on a sample seen through ``H`` lying in [``lower``, ``upper``] (one end
        infinite: a roll rate clipped at the sensor's range limit is at least that far out)
        as a new observation, as `update` conditions on a value: each particle's mean
        (``disc``, and ``free`` where kept, in place) is its truncated normal's along the
        gain, the covariance shrunk by the particles' mean variance factor (an
        assumed-density step). Returns each particle's log probability of the interval."""
        bounds = np.array([[lower], [upper]])
        if self.P_free is not None:  # without means kept for it, only P_free is conditioned
            kept = free if free is not None else disc.copy()
            kept[:], self.P_free, _ = _truncated_step(self.P_free, kept, model_value, bounds,
                                                      H, noise_var)
        disc[:], self.P, log_inside = _truncated_step(self.P, disc, model_value, bounds, H,
                                                      noise_var)
        return log_inside

    def truncate(self, disc: FloatArray, free: FloatArray, model_value: FloatArray,
                 lower: float, upper: float, H: FloatArray, noise_var: float) -> FloatArray:
        """Condition on a sample seen through ``H`` lying in [``lower``, ``upper``] (a censored
        observation, ``lower`` may be −inf: the next quarter-roll step not yet reached). That the
        next step has not come by now implies it had not come at the earlier updates (the
        roll goes forward), so each censoring replaces the last rather than adding to it: it
        starts from the filter without censoring, the means ``free`` and `P_free` (which the
        other samples condition as they do the censored ones). Each particle's mean
        (``disc``, in place) is its truncated normal's along the gain; the covariance is
        `P_free` shrunk by the particles' mean variance factor of the interval (an
        assumed-density step). Returns each particle's log probability of the interval:
        the censoring's whole likelihood, of which the caller weighs what is new since the
        last censoring of the same interval."""
        if self.P_free is None:
            self.P_free = self.P.copy()
        disc[:], self.P, log_inside = _truncated_step(
            self.P_free, free, model_value, np.array([[lower], [upper]]), H, noise_var)
        return log_inside

    def future(self, disc: FloatArray, horizon_s: FloatArray, still: BoolArray | None = None
               ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """What the discrepancy adds to the roll over each particle's remaining time
        ``horizon_s``: the expected extra roll from the fast part (its decay), and the
        variances of the total roll and of the roll still to come (rad²): today's uncertainty
        of FAST, SLOW (which the remaining roll follows for the horizon) and ANGLE carried
        through, and the integral of the noise still to come (the AR(1), and the random walks
        of SLOW and SLOPE); and the covariances of DIST (m·rad) and of RADIUS (m) with the
        total roll. The particles ``still`` (their model at rest) roll on by FAST and SLOW's
        relaxation, τ times the two (`predict`), with no noise to come. SLOPE's own
        uncertainty acts through the deceleration and is the caller's (`fit.online.predict`)."""
        T = np.maximum(horizon_s, 0.0)
        e = np.exp(-T / self.tau)
        tau2 = self.tau**2
        # g·P·g, g = (g_fast, g_slow, 0, [1, 0, 0, 1]) (FAST, SLOW, SLOPE, [ANGLE, ...]);
        # the noise to come: the AR(1)'s, fast_var·τ²·(2T/τ − 3 + 4e − e²), and the random
        # walks' of SLOW, slow_q·T³/3, and of SLOPE, slope_q·T⁵/20
        g_fast, g_slow = self.tau * (1 - e), T
        noise = (T * T * T * (self.slow_q / 3 + T * T * (self.slope_q / 20))
                 + self.fast_var * tau2 * (2 * T / self.tau - 3 + e * (4 - e)))
        extra = g_fast * disc[:, FAST]
        if still is not None and still.any():
            g_fast = np.where(still, self.tau, g_fast)
            g_slow = np.where(still, self.tau, g_slow)
            noise = np.where(still, 0.0, noise)
            extra = np.where(still, self.tau * (disc[:, FAST] + disc[:, SLOW]), extra)
        P = self.P
        now = P[ANGLE] + P[OFFSET]  # the total angle now with each component
        var_inc = (g_fast * (g_fast * P[FAST, FAST] + 2 * g_slow * P[FAST, SLOW])
                   + g_slow * g_slow * P[SLOW, SLOW] + noise)
        var_total = var_inc + (now[ANGLE] + now[OFFSET]) + 2 * (g_fast * now[FAST]
                                                                 + g_slow * now[SLOW])
        cov_dist = now[DIST] + g_fast * P[DIST, FAST] + g_slow * P[DIST, SLOW]
        cov_radius = now[RADIUS] + g_fast * P[RADIUS, FAST] + g_slow * P[RADIUS, SLOW]
        return (np.asarray(extra), np.asarray(var_total), np.asarray(var_inc),
                np.asarray(cov_dist), np.asarray(cov_radius))
