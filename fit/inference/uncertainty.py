"""How sure the fit is: a bootstrap of residuals and inputs, and the trip-speed sensitivity.

Why a bootstrap (and not a profile likelihood): the residuals of a rollover fit are not
independent noise. Impacts make the roll rate deviate for tens of milliseconds at a time, so
a likelihood with independent errors would be far too confident. The bootstrap here

- resamples the residuals of the point fit, leverage-adjusted (with a handful of video
  positions the fit pulls close to each): in blocks (`BLOCK_S`, longer than an impact burst)
  for densely sampled channels, one by one for sparse ones (video positions, roll angles at
  quarter rolls), and adds them to the fitted curve;
- draws the inputs from their uncertainty (`InputUncertainty`: trip speed, roll rate and angle
  at trip, first-contact time, rest distance, total roll angle), because the fit holds them
  fixed and they move the parameters more than the data noise does;
- refits every replicate (one sliding segment: all replicates at once, on a grid of f_s with
  a parabolic refinement; more segments: a local Nelder-Mead from the point fit).

The 90 % intervals are the 5th and 95th percentiles of the refitted parameters and derived
quantities. `trip_speed_effect` refits with v0 changed by ±8 % (the paper gives 6.8-10 %
uncertainty for its trip speeds).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize
from scipy.stats import norm
from scipy.stats import t as t_dist

from fit.errors import FitError
from fit.inference.fitter import (
    F_S_BOUNDS,
    FitInputs,
    Observations,
    PointFit,
    constrained,
    fit,
    predict,
    r_squared,
)
from fit.model import RolloverParams, Solution, flatten, solve, take
from fit.model.units import deg_to_rad

FloatArray = npt.NDArray[np.float64]

BLOCK_S = 0.15
"""Block length of the residual bootstrap for dense channels, s."""
DENSE_HZ = 20.0
"""A channel sampled faster than this is resampled in blocks."""
BOOT_SAMPLES = 400
"""Dense channels are thinned to about this many samples for the bootstrap."""


@dataclass(frozen=True)
class InputUncertainty:
    """Standard deviations of the fixed inputs (SI), drawn independently per replicate.

    Defaults: trip speed 1 % (GPS before trip; give more for a reconstructed speed), roll rate
    at trip 3 %, roll angle at trip 3°, first contact half a video frame at 30 fps (1/60 s),
    rest distance 1 ft, total roll angle 10°. The first-contact time matters most where the
    sliding phase is short (the A tests: 0.5 s).
    """

    v0_rel: float = 0.01
    omega0_rel: float = 0.03
    theta0_rad: float = deg_to_rad(3.0)
    t1_s: float = 1.0 / 60.0
    df_m: float = 0.3048
    thetaf_rad: float = deg_to_rad(10.0)


def _draw_inputs(x: FitInputs, u: InputUncertainty, rng: np.random.Generator, n: int
                 ) -> FitInputs:
    def normal(mean: float, sd: float) -> FloatArray:
        return np.asarray(mean + sd * rng.standard_normal(n), dtype=np.float64)

    v0, w0 = float(x.v0_m_s), float(x.omega0_rad_s)
    return replace(
        x, v0_m_s=normal(v0, u.v0_rel * v0), omega0_rad_s=np.abs(normal(w0, u.omega0_rel * w0)),
        theta0_rad=normal(float(x.theta0_rad), u.theta0_rad),
        t1_s=np.abs(normal(float(x.t1_s), u.t1_s)), df_m=normal(float(x.df_m), u.df_m),
        thetaf_rad=normal(float(x.thetaf_rad), u.thetaf_rad))


def _free_vector(point: PointFit) -> FloatArray:
    """The free parameters of a fit: f_s, then (N segments) h1[0..N−2] and the splits."""
    p = point.params
    if point.segments == 1:
        return np.array([float(np.asarray(p.f_s))])
    h1 = np.ravel(np.asarray(p.h1_m))
    return np.concatenate([[float(np.asarray(p.f_s))], h1[:-1], np.ravel(np.asarray(p.split_s))])


def _predict_free(inputs: FitInputs, x: FloatArray, segments: int, obs: Observations
                  ) -> FloatArray | None:
    m = segments - 1
    params, ok = constrained(inputs, np.array([x[0]]), x[None, 1:1 + m] if m else None,
                             x[None, 1 + m:] if m else None)
    if not ok.all():
        return None
    sol = solve(params, invalid="mask")
    return np.asarray(predict(sol, obs), dtype=np.float64)[0] if sol.valid.all() else None


def leverages(inputs: FitInputs, obs: Observations, point: PointFit) -> FloatArray:
    """Leverage h_ii of each sample: the diagonal of J (JᵀJ)⁻¹ Jᵀ, J the sensitivity of the
    constrained model's prediction to the free parameters (central differences)."""
    x = _free_vector(point)
    cols = []
    for j in range(x.size):
        step = 1e-4 * max(abs(x[j]), 1e-2)
        up, down = x.copy(), x.copy()
        up[j] += step
        down[j] -= step
        a = _predict_free(inputs, up, point.segments, obs)
        b = _predict_free(inputs, down, point.segments, obs)
        cols.append(np.zeros(obs.t_s.size) if a is None or b is None else (a - b) / (2 * step))
    jac = np.stack(cols, axis=1)
    gram = jac.T @ jac
    if not np.all(np.isfinite(gram)) or np.linalg.matrix_rank(gram) < gram.shape[0]:
        return np.zeros(obs.t_s.size)
    out: FloatArray = np.einsum("ij,jk,ik->i", jac, np.linalg.inv(gram), jac)
    return np.clip(out, 0.0, 0.99)


def _resampled(obs: Observations, fitted: FloatArray, lev: FloatArray, free: int,
               rng: np.random.Generator, n: int) -> FloatArray:
    """n replicate data sets, shape (n, T): the fitted curve plus resampled residuals.

    The residuals are leverage-adjusted, r/√(1 − h), and centred (Davison & Hinkley's modified
    residuals), so that a fit's pull towards its few points does not shrink the replicates;
    and, for a handful of points, widened by t(0.95, k − p)/z(0.95) for k points and p free
    parameters, as a t interval would be (1.3 for 5 video positions, 1.03 for 30).
    Samples the model cannot move (zero sensitivity: a position at rest, fixed by the measured
    df) keep their own residual and give none to the others. Dense channels are resampled in
    blocks of `BLOCK_S`, sparse ones one by one.
    """
    resid = obs.values - fitted
    size = resid.size
    movable = lev > 1e-9
    if movable.sum() < 2:
        return np.broadcast_to(obs.values, (n, size)).copy()
    pool = resid[movable] / np.sqrt(1.0 - lev[movable])
    pool = pool - pool.mean()
    k = pool.size
    pool = pool * float(t_dist.ppf(0.95, max(k - free, 1)) / norm.ppf(0.95))
    rate = (size - 1) / max(float(obs.t_s[-1] - obs.t_s[0]), 1e-9)
    out = np.broadcast_to(obs.values, (n, size)).copy()
    if rate <= DENSE_HZ:
        draw = pool[rng.integers(0, k, (n, k))]
    else:
        block = max(2, round(BLOCK_S * rate))
        starts = rng.integers(0, max(k - block, 1), (n, int(np.ceil(k / block))))
        idx = (starts[:, :, None] + np.arange(block)).reshape(n, -1)[:, :k]
        draw = pool[np.minimum(idx, k - 1)]
    out[:, movable] = fitted[movable] + draw
    return out


@dataclass(frozen=True)
class Intervals:
    """The refitted replicates, as one vectorised `Solution` (shape (n,)), and how many
    replicates could not be refitted."""

    solution: Solution
    replicates: int
    failed: int

    def interval(self, quantity: Callable[[Solution], FloatArray], level: float = 0.90
                 ) -> tuple[float, float]:
        """(low, high) percentile interval at ``level`` of any quantity of a solution (a
        function of it, e.g. ``lambda s: s.df_m``, or a `fit.table3.recompute.Quantity`'s
        ``get``)."""
        x = np.asarray(quantity(self.solution), dtype=np.float64)
        lo, hi = np.percentile(x, [50 * (1 - level), 50 * (1 + level)])
        return float(lo), float(hi)


def f_s(sol: Solution) -> FloatArray:
    """The fitted sliding drag coefficient of a solution."""
    return np.broadcast_to(np.asarray(sol.params.f_s, dtype=np.float64), sol.shape)


def h1_m(i: int) -> Callable[[Solution], FloatArray]:
    """The fitted h1 of sliding segment i, m."""
    def get(sol: Solution) -> FloatArray:
        h1 = np.asarray(sol.params.h1_segments_m(), dtype=np.float64)
        return np.broadcast_to(h1, (*sol.shape, h1.shape[-1]))[..., i]
    return get


def h2_m(sol: Solution) -> FloatArray:
    """The fitted h2, m."""
    return np.broadcast_to(np.asarray(sol.params.h2_m, dtype=np.float64), sol.shape)


def _r2_rows(pred: FloatArray, data: FloatArray) -> FloatArray:
    """R² of predictions (B, G, T) against per-replicate data (B, T): (B, G)."""
    ss_tot = np.sum((data - data.mean(axis=-1, keepdims=True)) ** 2, axis=-1)
    out: FloatArray = 1.0 - np.sum((pred - data[:, None, :]) ** 2, axis=-1) / ss_tot[:, None]
    return out


def bootstrap(inputs: FitInputs, trans: Observations | None, rot: Observations | None,
              point: PointFit, replicates: int = 200, seed: int = 0,
              uncertainty: InputUncertainty = InputUncertainty(), grid: int = 41,
              width: float = 0.3) -> Intervals:
    """Bootstrap intervals around a point fit (see the module notes).

    Raises:
        FitError: no replicate could be refitted.
    """
    rng = np.random.default_rng(seed)
    obs = [o.thinned(BOOT_SAMPLES) for o in (trans, rot) if o is not None]
    fitted = [np.asarray(predict(point.solution, o), dtype=np.float64) for o in obs]
    free = _free_vector(point).size
    data = [_resampled(o, f, leverages(inputs, o, point), free, rng, replicates)
            for o, f in zip(obs, fitted, strict=True)]
    drawn = _draw_inputs(inputs, uncertainty, rng, replicates)
    if point.segments == 1:
        f_hat = float(np.asarray(point.params.f_s))
        width = max(width, 0.5 * f_hat)
        while True:  # widen the grid until (almost) no replicate's optimum sits on its edge
            best, ok = _refit_grid(drawn, obs, data, f_hat, replicates, grid, width)
            lo, hi = max(F_S_BOUNDS[0], f_hat - width), min(F_S_BOUNDS[1], f_hat + width)
            edge = (best <= lo + 1e-9) & (lo > F_S_BOUNDS[0]) | (best >= hi - 1e-9) & (
                hi < F_S_BOUNDS[1])
            if edge.mean() <= 0.01 or width >= F_S_BOUNDS[1]:
                break
            width *= 2.0
        params, valid = constrained(drawn, best)
    else:
        params, valid = _refit_local(drawn, obs, data, point, replicates)
        ok = valid
    valid = valid & ok
    if not valid.any():
        raise FitError("the bootstrap could refit no replicate")
    flat = take(flatten(params, valid.shape), np.flatnonzero(valid))
    keep = solve(flat, invalid="mask").valid
    sol = solve(take(flat, np.flatnonzero(keep)))
    return Intervals(sol, replicates, replicates - int(keep.sum()))


def _refit_grid(drawn: FitInputs, obs: list[Observations], data: list[FloatArray],
                f_hat: float, n: int, grid: int, width: float
                ) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Best f_s of every replicate on a grid (vectorised), refined by a parabola."""
    lo, hi = max(F_S_BOUNDS[0], f_hat - width), min(F_S_BOUNDS[1], f_hat + width)
    fs = np.linspace(lo, hi, grid)
    def column(x: object) -> FloatArray:
        return np.asarray(x, dtype=np.float64)[:, None]

    per_replicate = replace(drawn, v0_m_s=column(drawn.v0_m_s),
                            omega0_rad_s=column(drawn.omega0_rad_s),
                            theta0_rad=column(drawn.theta0_rad), t1_s=column(drawn.t1_s),
                            df_m=column(drawn.df_m), thetaf_rad=column(drawn.thetaf_rad))
    params, ok = constrained(per_replicate, fs[None, :])
    flat = flatten(params, ok.shape)
    sol = solve(flat, invalid="mask")
    good = (sol.valid & ok.ravel())
    objective = np.zeros((n, grid))
    if good.any():
        sub = solve(take(flat, np.flatnonzero(good)))
        for o, y in zip(obs, data, strict=True):
            pred = np.full((n * grid, o.t_s.size), np.nan)
            pred[good] = predict(sub, o)
            objective += _r2_rows(pred.reshape(n, grid, -1), y)
    objective = np.where(good.reshape(n, grid), objective / len(obs), -np.inf)
    i = np.argmax(objective, axis=1)
    rows = np.arange(n)
    best = fs[i].copy()
    inner = (i > 0) & (i < grid - 1)
    y0 = objective[rows, np.maximum(i - 1, 0)]
    y1 = objective[rows, i]
    y2 = objective[rows, np.minimum(i + 1, grid - 1)]
    with np.errstate(invalid="ignore", divide="ignore"):
        den = y0 - 2 * y1 + y2
        shift = np.where(inner & np.isfinite(den) & (den < 0), 0.5 * (y0 - y2) / den, 0.0)
    best += np.clip(shift, -1, 1) * (fs[1] - fs[0])
    return best, np.isfinite(y1)


def _refit_local(drawn: FitInputs, obs: list[Observations], data: list[FloatArray],
                 point: PointFit, n: int) -> tuple[RolloverParams, npt.NDArray[np.bool_]]:
    """Several sliding segments: a Nelder-Mead refit per replicate from the point fit."""
    p = point.params
    h1 = np.ravel(np.asarray(p.h1_m))
    split = np.ravel(np.asarray(p.split_s))
    x0 = np.concatenate([[float(np.asarray(p.f_s))], h1[:-1], split])
    m = h1.size - 1
    results = np.zeros((n, x0.size))
    ok = np.zeros(n, dtype=bool)
    for b in range(n):
        inputs_b = replace(drawn, **{k: float(np.asarray(getattr(drawn, k))[b]) for k in
                                     ("v0_m_s", "omega0_rad_s", "theta0_rad", "t1_s", "df_m",
                                      "thetaf_rad")})
        obs_b = [replace(o, values=y[b]) for o, y in zip(obs, data, strict=True)]

        def negative(x: FloatArray, inputs_b: FitInputs = inputs_b,
                     obs_b: list[Observations] = obs_b) -> float:
            params, good = constrained(inputs_b, np.array([x[0]]), x[None, 1:1 + m],
                                       x[None, 1 + m:])
            if not good.all():
                return 1e9
            sol = solve(params, invalid="mask")
            if not sol.valid.all():
                return 1e9
            return -float(np.mean([r_squared(predict(sol, o), o)[0] for o in obs_b]))

        res = minimize(negative, x0, method="Nelder-Mead",
                       options={"xatol": 1e-4, "fatol": 1e-7, "maxiter": 600})
        results[b] = res.x
        ok[b] = res.fun < 1e8
    params, valid = constrained(drawn, results[:, 0], results[:, 1:1 + m], results[:, 1 + m:])
    return params, valid & ok


@dataclass(frozen=True)
class TripSpeedEffect:
    """The fit with v0 changed by ±``fraction``: the solutions (low, high)."""

    fraction: float
    low: Solution
    high: Solution


def trip_speed_effect(inputs: FitInputs, trans: Observations | None, rot: Observations | None,
                      segments: int, fraction: float = 0.08) -> TripSpeedEffect:
    """Refit with the trip speed v0 × (1 ∓ fraction).

    Raises:
        FitError: a changed trip speed makes the totals unreachable.
    """
    out = []
    for sign in (-1.0, 1.0):
        changed = replace(inputs, v0_m_s=float(inputs.v0_m_s) * (1.0 + sign * fraction))
        out.append(fit(changed, trans, rot, segments).solution)
    return TripSpeedEffect(fraction, out[0], out[1])
