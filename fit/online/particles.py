"""The estimator's state: weighted parameter sets of the model (particles), drawn from the
priors, resampled and rejuvenated.

Each particle is one parameter set of the pseudo-cylindrical model — the trip state (v0, ω0,
θ0), the first-contact time t1, f_s, h1/r, h2/r (from Table 3's posterior predictive,
`fit.model.priors.predictive_deviates`), and the shape q of the rolling phase's roll rate —
and so one whole motion, in closed form (`fit.online.trajectory`). Sequential importance
sampling: the weights are multiplied by the likelihood of each new sample
(`fit.online.discrepancy`), raised to `Tuning.likelihood_power` (a tempered update), or to
less where that would take the effective sample size below `Tuning.update_ess_floor` of
what it was (`Particles.reweight`); when
the effective sample size falls below `Tuning.resample_ess`, the particles are resampled
(systematic) and rejuvenated by a Liu–West kernel (shrink toward the mean by a, jitter by
√(1 − a²) of the weighted covariance; a jittered set outside the model keeps its old
values). Parameters that must be positive are jittered in log space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import logsumexp

from fit.model import RolloverParams, Solution, solve
from fit.model.priors import Priors, predictive_deviates
from fit.online.discrepancy import ANGLE, DIST, GAIN, SLOW
from fit.online.trajectory import ROLLING, State, Trajectories

FloatArray = npt.NDArray[np.float64]

NAMES = ("v0", "omega0", "theta0", "t1", "f_s", "h1_r", "h2_r", "q")
"""The columns of `Particles.x`: v0 (log m/s), ω0 (log rad/s), θ0 (rad), t1 (s from trip),
f_s (log), h1/r, h2/r (log), the rolling phase's shape q (log; `fit.online.trajectory`)."""
_LOG = np.array([True, True, False, False, True, False, True, True])
V0, OMEGA0, THETA0, T1, FS, H1, H2, SHAPE = range(8)


@dataclass(frozen=True)
class TripPrior:
    """The priors of the trip state and first contact (SI): means and SDs; ``t1_range`` a
    uniform prior where first contact is not given (then ``t1_s`` is None)."""

    v0_m_s: float
    v0_sd: float
    omega0_rad_s: float
    omega0_sd: float
    theta0_rad: float
    theta0_sd: float
    t1_s: float | None
    t1_sd: float
    t1_range: tuple[float, float]


def natural(x: FloatArray) -> FloatArray:
    """The parameters in their own units (undo the log columns)."""
    out = x.copy()
    out[:, _LOG] = np.exp(x[:, _LOG])
    return out


def model_params(x: FloatArray, r_m: float, k_m: float, g_m_s2: float) -> RolloverParams:
    """The model's parameter sets of particles ``x`` (N × 8; the shape q is not the closed
    form's: `trajectories`)."""
    n = natural(x)
    return RolloverParams(r_m=r_m, k_m=k_m, v0_m_s=n[:, V0], omega0_rad_s=n[:, OMEGA0],
                          theta0_rad=n[:, THETA0], t1_s=n[:, T1], f_s=n[:, FS],
                          h1_m=n[:, H1] * r_m, h2_m=n[:, H2] * r_m, g_m_s2=g_m_s2)


class Particles:
    """N weighted parameter sets and what the likelihood keeps per particle.

    Attributes:
        x: the parameters, N × 8 (`NAMES`).
        logw: log weights (normalised to a maximum of 0).
        disc: the discrepancy's filtered mean per particle, N × `fit.online.discrepancy.DIM`.
        angle0: each particle's roll-angle discrepancy when its model began to roll, rad (its
            current one while it is airborne or sliding): a position sees r per radian of
            the angle discrepancy since then (`distance`).
        theta_then: each particle's model roll angle at the last update, rad (GAIN counts the
            angle discrepancy gained since, `fit.online.discrepancy`).
        censored: each particle's log probability of the quarter-roll interval at its last
            censoring (`fit.online.discrepancy.Discrepancy.truncate`: that censoring's whole
            likelihood; 0 after a roll angle, a new interval).
        disc_free: the discrepancy's mean per particle without the quarter-roll censoring,
            which each censoring starts from (None until the first).
        traj: each particle's closed form.
        log_evidence: the log marginal likelihood of the data so far (nats): the sum over
            reweightings of the log of the likelihood's weighted mean. How well the model
            with its discrepancy explains the data, for comparing settings on one record.
    """

    def __init__(self, x: FloatArray, disc_dim: int, r_m: float, k_m: float,
                 g_m_s2: float) -> None:
        self._r, self._k, self._g = r_m, k_m, g_m_s2
        self._w: FloatArray | None = None
        self._log_total = 0.0
        self._ess: tuple[FloatArray, float] | None = None  # the weights, their ESS
        self.log_evidence = 0.0
        self._natural: FloatArray | None = None
        self.x = x
        self.logw = np.zeros(x.shape[0])
        self.disc = np.zeros((x.shape[0], disc_dim))
        self.angle0 = np.zeros(x.shape[0])
        self.censored = np.zeros(x.shape[0])
        self.disc_free: FloatArray | None = None
        self.traj = trajectories(self._solve(x)[0], x)
        self.theta_then = self.traj.at(0.0).theta_rad.copy()

    def follow(self, st: State) -> None:
        """Keep `angle0` for the model state ``st`` now: the angle discrepancy of the
        particles not yet rolling."""
        self.angle0 = np.where(st.phase < ROLLING, self.disc[:, ANGLE], self.angle0)

    def distance(self, st: State, r_m: float) -> FloatArray:
        """Each particle's filtered distance at the model state ``st``, m: the model's, plus
        r per radian the data rolled more than the model since it began to roll, plus DIST
        (`fit.online.discrepancy.position_h`)."""
        return np.asarray(st.d_m + self.disc[:, DIST] + r_m * (self.disc[:, ANGLE] - self.angle0))

    @classmethod
    def draw(cls, n: int, trip: TripPrior, priors: Priors, widen: float, disc_dim: int,
             r_m: float, k_m: float, g_m_s2: float, rng: np.random.Generator,
             shape: tuple[float, float] = (1.0, 0.0)) -> Particles:
        """``n`` sets from the priors, each valid for the model (invalid draws redrawn); the
        rolling shape q log-normal with median and SD of log q ``shape`` (the default: the
        paper's constant deceleration).

        Raises:
            ValueError: no valid set in 20 rounds of draws (the priors contradict the model).
        """
        kept: list[FloatArray] = []
        have = 0
        for _ in range(20):
            x = _prior_draws(2 * n, trip, priors, widen, shape, rng)
            sol = solve(model_params(x, r_m, k_m, g_m_s2), invalid="mask")
            good = x[np.asarray(sol.valid) & _ordered(sol)]
            kept.append(good)
            have += good.shape[0]
            if have >= n:
                break
        if have == 0:
            raise ValueError("no parameter set drawn from the priors is valid for the model")
        x = np.concatenate(kept)[:n]
        if x.shape[0] < n:  # repeat what there is
            x = x[np.arange(n) % x.shape[0]]
        return cls(x, disc_dim, r_m, k_m, g_m_s2)

    def _solve(self, x: FloatArray) -> tuple[Solution, npt.NDArray[np.bool_]]:
        sol = solve(model_params(x, self._r, self._k, self._g), invalid="mask")
        return sol, np.asarray(sol.valid) & _ordered(sol)

    @property
    def x(self) -> FloatArray:
        """The parameters, N × 8 (`NAMES`)."""
        return self._x

    @x.setter
    def x(self, value: FloatArray) -> None:
        self._x = value
        self._natural = None

    @property
    def natural(self) -> FloatArray:
        """`natural` of the parameters (read-only; computed once per change of them)."""
        if self._natural is None:
            n = natural(self._x)
            n.flags.writeable = False
            self._natural = n
        return self._natural

    @property
    def logw(self) -> FloatArray:
        """Log weights (a maximum of 0)."""
        return self._logw

    @logw.setter
    def logw(self, value: FloatArray) -> None:
        self._logw = value
        self._w = None

    @property
    def weights(self) -> FloatArray:
        """Normalised weights (read-only; computed once per change of the log weights)."""
        if self._w is None:
            top = float(self._logw.max())
            self._set_weights(np.exp(self._logw - top), top)
        assert self._w is not None
        return self._w

    def _set_weights(self, unnormalised: FloatArray, log_scale: float) -> None:
        """Cache the weights from exp(logw − ``log_scale``) and log Σ exp(logw)."""
        total = float(unnormalised.sum())
        unnormalised /= total
        unnormalised.flags.writeable = False
        self._w = unnormalised
        self._log_total = log_scale + math.log(total)

    def ess(self) -> float:
        """Effective sample size (computed once per change of the weights)."""
        w = self.weights
        if self._ess is None or self._ess[0] is not w:
            self._ess = (w, float(1.0 / (w * w).sum()))
        return self._ess[1]

    def reweight(self, loglik: FloatArray, power: float = 1.0, ess_floor: float = 0.0
                 ) -> None:
        """Multiply the weights by a likelihood (given as logs) raised to ``power`` (0 <
        power ≤ 1: a tempered update, `fit.online.config.Tuning.likelihood_power`), and add
        the log of the likelihood's weighted mean (untempered) to `log_evidence`. Where the
        likelihood at that power would take the effective sample size below ``ess_floor``
        times what it was, the power is lowered to the largest that keeps it there
        (adaptive tempering, `_capped_power`). A likelihood that is not finite for every
        particle, or that no particle explains, leaves the weights alone (the sample was
        screened; this is a last line of defence)."""
        new = self.logw + (loglik if power == 1.0 else power * loglik)
        top = float(new.max())
        if np.isfinite(top):
            kept = np.exp(new - top)
            if ess_floor > 0.0 and np.isfinite(loglik).all():
                target = ess_floor * self.ess()
                if _ess(kept) < target:
                    power = self._capped_power(loglik, power, target)
                    new = self.logw + power * loglik
                    top = float(new.max())
                    kept = np.exp(new - top)
            before = self._log_total if self._w is not None else float(logsumexp(self.logw))
            if power != 1.0:  # the log of the likelihood's weighted mean, untempered
                both = self.logw + loglik
                peak = float(both.max())  # its term is 1: the sum is never 0
                gained = peak + math.log(float(np.exp(both - peak).sum())) - before
            self.logw = new - top
            self._set_weights(kept, 0.0)
            self.log_evidence += top + self._log_total - before if power == 1.0 else gained

    def _capped_power(self, loglik: FloatArray, power: float, target: float) -> float:
        """The largest power under ``power`` at which the likelihood ``loglik`` (logs) leaves
        the effective sample size at least ``target``, where ``power`` itself does not (the
        ESS falls as the power rises: the power is divided by 16 until it does, then
        bisected between that and 16 times it, to 1/64 of it; 0 below 10⁻¹² of
        ``power``)."""
        logw = self.logw

        def ess_at(eta: float) -> float:
            lw = logw + eta * loglik
            return _ess(np.exp(lw - lw.max()))

        lo = power / 16.0  # ``power`` itself is known to fall short
        while ess_at(lo) < target:
            lo /= 16.0
            if lo < power * 1e-12:
                return 0.0
        hi = lo * 16.0
        for _ in range(10):
            mid = 0.5 * (lo + hi)
            if ess_at(mid) >= target:
                lo = mid
            else:
                hi = mid
        return lo

    def resample(self, rng: np.random.Generator, shrink: float, t_rel: float,
                 then_rel: float | None = None) -> None:
        """Systematic resampling, then the Liu–West jitter (``shrink`` = a). A jittered
        particle keeps its filtered state at ``t_rel`` (s from roll initiation): what its
        model moved is taken into its discrepancy, so the roll angle, roll rate and distance
        it had filtered from the data stay as they were, and so does the roll angle it gained
        since the last update at ``then_rel`` (None: at ``t_rel``)."""
        w = self.weights
        n = w.size
        positions = (rng.random() + np.arange(n)) / n
        idx = np.minimum(np.searchsorted(np.cumsum(w), positions), n - 1)
        now = self.traj.at(t_rel)  # the drawn particles' model state, before the jitter
        then = now.theta_rad if then_rel is None else self.traj.at(then_rel).theta_rad
        x, disc = self.x[idx], self.disc[idx]
        mean = x.mean(axis=0)
        cov = np.cov(x, rowvar=False) + np.eye(x.shape[1]) * 1e-12
        jitter = rng.multivariate_normal(np.zeros(x.shape[1]), cov * (1 - shrink**2), n,
                                         method="cholesky")
        moved = shrink * x + (1 - shrink) * mean + jitter
        moved[:, T1] = np.maximum(moved[:, T1], 0.0)
        sol, ok = self._solve(moved)
        x = np.where(ok[:, None], moved, x)
        if not ok.all():
            sol = solve(model_params(x, self._r, self._k, self._g), invalid="mask")
        self.traj = trajectories(sol, x)
        after = self.traj.at(t_rel)
        after_then = after.theta_rad if then_rel is None else self.traj.at(then_rel).theta_rad
        moved_by = np.zeros_like(disc)
        moved_by[:, SLOW] = now.omega_rad_s[idx] - after.omega_rad_s
        moved_by[:, ANGLE] = now.theta_rad[idx] - after.theta_rad
        moved_by[:, DIST] = now.d_m[idx] - after.d_m  # and ANGLE − angle0 as it was
        moved_by[:, GAIN] = (now.theta_rad[idx] - after.theta_rad) - (then[idx] - after_then)
        self.x, self.disc = x, disc + moved_by
        if self.disc_free is not None:
            self.disc_free = self.disc_free[idx] + moved_by
        self.angle0 = self.angle0[idx] + now.theta_rad[idx] - after.theta_rad
        self.theta_then = np.array(after_then, dtype=float)
        self.censored = self.censored[idx]
        self.logw = np.zeros(n)


def trajectories(sol: Solution, x: FloatArray) -> Trajectories:
    """The closed forms of particles ``x`` solved as ``sol``, with their rolling shapes."""
    return Trajectories.of(sol, np.exp(x[:, SHAPE]))


def _ordered(sol: Solution) -> npt.NDArray[np.bool_]:
    """Sets whose phases are in order with some sliding (t1 < t2 < tf)."""
    return np.asarray((sol.t2_s > sol.t1_s) & (sol.tf_s > sol.t2_s), dtype=bool)


def _ess(unnormalised: FloatArray) -> float:
    """The effective sample size of weights not yet normalised (positive)."""
    return float(unnormalised.sum() ** 2 / np.dot(unnormalised, unnormalised))


def _prior_draws(n: int, trip: TripPrior, priors: Priors, widen: float,
                 shape: tuple[float, float], rng: np.random.Generator) -> FloatArray:
    x = np.empty((n, len(NAMES)))
    z = np.zeros((n, len(NAMES)))
    z[:, :FS] = rng.standard_normal((n, FS))
    # a new vehicle's f_s, h1/r and h2/r: the Table 3 sample's posterior predictive
    for col, prior in ((FS, priors.f_s), (H1, priors.h1_over_r), (H2, priors.h2_over_r)):
        z[:, col] = predictive_deviates(prior.n, rng, n)
    if shape[1] > 0:
        z[:, SHAPE] = rng.standard_normal(n)
    x[:, V0] = np.log(np.maximum(trip.v0_m_s + trip.v0_sd * z[:, V0], 1.0))
    x[:, OMEGA0] = np.log(np.maximum(trip.omega0_rad_s + trip.omega0_sd * z[:, OMEGA0], 0.05))
    x[:, THETA0] = trip.theta0_rad  # its spread is the discrepancy's OFFSET
    if trip.t1_s is None:
        x[:, T1] = rng.uniform(*trip.t1_range, n)
    else:
        x[:, T1] = np.maximum(trip.t1_s + trip.t1_sd * z[:, T1], 0.0)
    x[:, FS] = priors.f_s.mu + widen * priors.f_s.sigma * z[:, FS]
    x[:, H1] = priors.h1_over_r.mean + widen * priors.h1_over_r.sd * z[:, H1]
    h2 = priors.h2_over_r.mean + widen * priors.h2_over_r.sd * z[:, H2]
    x[:, H2] = np.log(np.maximum(h2, 0.05))
    x[:, SHAPE] = math.log(shape[0]) + shape[1] * z[:, SHAPE]
    return x
