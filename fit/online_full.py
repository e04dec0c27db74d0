"""The full model's posterior given roll angles and positions: the streaming estimator's
rolling-phase predictions where there is no roll rate (video or digitised angles).

The unknowns are the model's f_s, h1 and h2. The trip state (v0, ω0, θ0, first contact) is what
the estimator has. The priors are those of `fit.speed.Priors` (Table 3). Each draw runs through
`fit.model` from trip to rest. Its weight is the likelihood of every roll angle and position
since roll initiation, times prior over proposal (adaptive importance sampling). The proposal
starts as the prior and becomes a Gaussian fitted to the weighted draws, widened, with a share
of prior draws; it is carried from one update to the next. The errors of the angles and of the
positions are estimated from the best draws' residuals, with floors: `ANGLE_SD_FLOOR_RAD` or
the quarter-roll floor the caller gives, and `POSITION_SD_FLOOR_M`.

Why: after the peak, the closed form (`OnlineEstimator._after_peak`) takes ω2, θ2 and α2 from
fits of the angles alone. The full model ties them to the trip speed and to sliding
(v2 = ω2·r at the end of a sliding phase that began at v0). With it (`OnlineConfig.full_model`,
the default) O6 is 5 % off from half-time instead of 20 %, and fresh synthetic tests from roll
angles are within 10 % from half-time more often. Its posterior alone is overconfident (its
bands held less often than the closed form's), so the estimator widens each prediction's draws
to at least the closed form's spread (`OnlineEstimator._from_full_model`; docs/online.md has
the numbers and the failures seen).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from fit.fitter import take_solution
from fit.model import RolloverParams, Solution, history, solve
from fit.speed import Priors
from fit.units import deg_to_rad

FloatArray = npt.NDArray[np.float64]

ANGLE_SD_FLOOR_RAD = deg_to_rad(1.0)
"""Smallest error allowed a roll angle, rad (that of the knot fits)."""
POSITION_SD_FLOOR_M = 0.1
"""Smallest error allowed a position, m."""
VIDEO_TIME_SD_FLOOR_S = 0.01
"""Smallest timing error allowed an angle at a fixed step (a third of a 30 fps frame), s."""
PRIOR_SHARE = 0.1
"""Share of each round's draws taken from the prior (so the proposal covers the prior's tails)."""
WIDEN = 1.5
"""The proposal's SDs are the weighted draws' SDs times this."""
MIN_ESS = 200.0
"""Another round while the effective sample size is below this (at most `ROUNDS`)."""
ROUNDS = 4
H2_MIN_REL = 0.3
"""h2/r is at least this share of its prior mean: a roll deceleration, never near zero (as
the closed form bounds α2; a draw near h2 = 0 would roll on for ever and dominate the SD)."""


@dataclass(frozen=True)
class FullPosterior:
    """Weighted draws of the full model (valid sets only) and how effective they are."""

    solution: Solution
    weights: FloatArray
    ess: float
    angle_sd_rad: float
    position_sd_m: float | None


class FullModelSampler:
    """Adaptive importance sampling of (log f_s, h1/r, h2/r) for one test's trip state."""

    def __init__(self, base: RolloverParams, priors: Priors, rng: np.random.Generator,
                 n: int = 4000) -> None:
        """``base``: the trip state and vehicle (scalars; f_s, h1, h2 are replaced)."""
        self.base, self.priors, self.rng, self.n = base, priors, rng, n
        self.r = float(np.asarray(base.r_m))
        self._mean: FloatArray | None = None
        self._cov: FloatArray | None = None

    # ----- densities in x = (log f_s, h1/r, h2/r) ---------------------------------------
    def _prior_logpdf(self, x: FloatArray) -> FloatArray:
        p = self.priors
        out = (-0.5 * ((x[:, 0] - p.f_s.mu) / p.f_s.sigma) ** 2
               - 0.5 * ((x[:, 1] - p.h1_over_r.mean) / p.h1_over_r.sd) ** 2
               - 0.5 * ((x[:, 2] - p.h2_over_r.mean) / p.h2_over_r.sd) ** 2)
        return np.where((x[:, 1] > 0) & (x[:, 2] >= H2_MIN_REL * p.h2_over_r.mean), out,
                        -np.inf)

    def _prior_draws(self, n: int) -> FloatArray:
        p = self.priors
        return np.column_stack([p.f_s.mu + p.f_s.sigma * self.rng.standard_normal(n),
                                p.h1_over_r.draw(self.rng, n), p.h2_over_r.draw(self.rng, n)])

    def _proposal_logpdf(self, x: FloatArray) -> FloatArray:
        """log of the mixture PRIOR_SHARE·prior + (1 − PRIOR_SHARE)·N(mean, cov), up to the
        prior's normalising constant (the same one `_prior_logpdf` leaves out)."""
        prior = self._prior_logpdf(x) + self._prior_log_norm()
        if self._mean is None or self._cov is None:
            return prior
        d = x - self._mean
        inv = np.linalg.inv(self._cov)
        _, logdet = np.linalg.slogdet(self._cov)
        gauss: FloatArray = (-0.5 * np.einsum("ij,jk,ik->i", d, inv, d) - 0.5 * logdet
                             - 1.5 * np.log(2 * np.pi))
        mix: FloatArray = np.logaddexp(np.log(PRIOR_SHARE) + prior,
                                       np.log(1 - PRIOR_SHARE) + gauss)
        return mix

    def _prior_log_norm(self) -> float:
        p = self.priors
        return float(-1.5 * np.log(2 * np.pi)
                     - np.log(p.f_s.sigma * p.h1_over_r.sd * p.h2_over_r.sd))

    def _draw(self) -> FloatArray:
        if self._mean is None or self._cov is None:
            return self._prior_draws(self.n)
        k = round(PRIOR_SHARE * self.n)
        gauss = self.rng.multivariate_normal(self._mean, self._cov, self.n - k)
        return np.concatenate([self._prior_draws(k), gauss])

    # ----- the posterior -----------------------------------------------------------------
    def update(self, angle_t_s: FloatArray, angle_rad: FloatArray, pos_t_s: FloatArray,
               pos_m: FloatArray, *, fixed_steps: bool) -> FullPosterior | None:
        """The posterior given the roll angles and positions (times from roll initiation).
        ``fixed_steps``: the angles come at fixed steps (quarter-roll video), so their error is
        in time (each angle's error the model's roll rate there times a timing error).
        None when no draw is valid."""
        best: FullPosterior | None = None
        for _ in range(ROUNDS):
            x = self._draw()
            params = replace(self.base, f_s=np.exp(x[:, 0]), h1_m=x[:, 1] * self.r,
                             h2_m=x[:, 2] * self.r)
            sol = solve(params, invalid="mask")
            ok = np.flatnonzero(sol.valid & np.isfinite(self._prior_logpdf(x)))
            if ok.size < 10:
                continue
            sol, x = take_solution(sol, ok), x[ok]
            log_w = self._prior_logpdf(x) + self._prior_log_norm() - self._proposal_logpdf(x)
            ll, sd_a, sd_p = _log_likelihood(sol, angle_t_s, angle_rad, pos_t_s, pos_m,
                                             fixed_steps)
            log_w = log_w + ll
            w = np.exp(log_w - np.max(log_w))
            w /= w.sum()
            ess = float(1.0 / np.sum(w**2))
            mean = np.sum(w[:, None] * x, axis=0)
            d = x - mean
            cov = (d * w[:, None]).T @ d * WIDEN**2 + np.diag([1e-4, 1e-4, 1e-4])
            self._mean, self._cov = mean, cov
            post = FullPosterior(sol, w, ess, sd_a, sd_p)
            if best is None or ess > best.ess:
                best = post
            if ess >= MIN_ESS:
                break
        return best


def _log_likelihood(sol: Solution, angle_t: FloatArray, angle: FloatArray, pos_t: FloatArray,
                    pos: FloatArray, fixed_steps: bool
                    ) -> tuple[FloatArray, float, float | None]:
    """Each set's log-likelihood of the angles and positions, with their errors estimated from
    the best-fitting tenth of the sets' residuals (floored); returns the angle error (rad; for
    fixed steps the median over sets and angles) and the position error (m)."""
    total = np.zeros(sol.shape[0])
    sd_a = ANGLE_SD_FLOOR_RAD
    if angle_t.size:
        h = history(sol, angle_t)
        res = h.theta_rad - angle
        if fixed_steps:  # the error is in time: per angle, the roll rate times the timing error
            rate = np.maximum(np.abs(h.omega_rad_s), 0.1)
            sd_t = _noise(res / rate, VIDEO_TIME_SD_FLOOR_S)
            sd_i = np.hypot(ANGLE_SD_FLOOR_RAD, rate * sd_t)
            z = res / sd_i
            ll_a = -0.5 * np.sum(z**2, axis=1) - np.sum(np.log(sd_i), axis=1)
            sd_a = float(np.median(sd_i))
        else:
            sd_a = _noise(res, ANGLE_SD_FLOOR_RAD)
            z = res / sd_a
            ll_a = -0.5 * np.sum(z**2, axis=1)
        total += ll_a * _independent_share(z[int(np.argmax(ll_a))])
    sd_p: float | None = None
    if pos_t.size:
        res = history(sol, pos_t).d_m - pos
        sd_p = _noise(res, POSITION_SD_FLOOR_M)
        total += -0.5 * np.sum((res / sd_p) ** 2, axis=1)
    return total, sd_a, sd_p


def censored(post: FullPosterior, t_s: float, theta_rad: float) -> FloatArray | None:
    """``post``'s weights given that the roll angle had not reached ``theta_rad`` by ``t_s``
    (quarter-roll video: the next step has not come), renormalised; None if no draw is left."""
    below = history(post.solution, np.array([t_s])).theta_rad[:, 0] < theta_rad
    w = post.weights * below
    total = float(w.sum())
    return None if total <= 0 else w / total


def _independent_share(z: FloatArray) -> float:
    """The share of independent residuals in a sequence (AR(1): (1 − ρ)/(1 + ρ), ρ the lag-1
    autocorrelation, clipped to [0, 0.8]): the model's own error (a rounded peak, impacts)
    runs over neighbouring angles, which then say less than as many independent readings."""
    if z.size < 5:
        return 1.0
    d = z - z.mean()
    rho = float(np.clip(np.sum(d[1:] * d[:-1]) / max(float(np.sum(d * d)), 1e-12), 0.0, 0.8))
    return (1 - rho) / (1 + rho)


def _noise(res: FloatArray, floor: float) -> float:
    """The RMS residual of the best-fitting tenth of the sets, floored."""
    rss = np.sum(res**2, axis=1)
    k = max(1, rss.size // 10)
    best = np.partition(rss, k - 1)[:k]
    dof = max(res.shape[1] - 1, 1)
    return max(floor, float(np.sqrt(np.mean(best) / dof)))
