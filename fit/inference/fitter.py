"""The constrained fit of the model to a test's data (pure numpy/scipy; SI units).

As the paper fitted: the inputs r, k, v0, ω0, θ0, t1 are taken from the data; the parameters
f_s, h1 (one per sliding segment) and h2 are fitted so that the model gives the measured rest
distance df and total roll angle θf *exactly*, maximising the mean of R²(translation) and
R²(rotation).

The constraints are solved, not penalised. In the rolling phase the vehicle rolls without
sliding, so the distance it covers is r times the angle it turns: ``df − d2 = r·(θf − θ2)``.
Before t2 the CG outruns the perimeter by the sliding velocity ``u = v − ω·r``, which falls
linearly in each sliding segment; so the slip distance

    S = (df − r·θf) − (d1 − r·θ1) = ∫ u dt  over the sliding phase

is fixed by the measured totals and the inputs. For one segment ``S = u0²/(2c)`` with
``c = f_s·g + α1·r``: c, hence α1, h1 and t2 follow from f_s; and h2 follows from
``df − d2 = v2²/(2|a2|)``. The fit is then a search over f_s alone (for N segments: over f_s,
the first N − 1 values of h1 and the N − 1 split times; the last h1 is solved).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt
from scipy.optimize import Bounds, differential_evolution, minimize_scalar

from fit.errors import FitError
from fit.model import RolloverParams, Solution, flatten, history, solve, take
from fit.model.units import G_STANDARD_M_S2

FloatArray = npt.NDArray[np.float64]

F_S_BOUNDS = (0.05, 3.0)
"""Search range of the sliding drag coefficient."""
MAX_FIT_SAMPLES = 1500
"""Dense channels are thinned to about this many samples for the fit (R² is unaffected)."""


FloatLike = float | FloatArray


@dataclass(frozen=True)
class FitInputs:
    """The paper's inputs and the measured totals (SI; times from roll initiation). Each may
    be an array (one value per bootstrap replicate, say) broadcasting against the others."""

    r_m: float
    k_m: float
    v0_m_s: FloatLike
    omega0_rad_s: FloatLike
    theta0_rad: FloatLike
    t1_s: FloatLike
    df_m: FloatLike
    thetaf_rad: FloatLike
    g_m_s2: float = G_STANDARD_M_S2

    @property
    def slip_m(self) -> FloatLike:
        """The slip distance the sliding phase must cover: (df − r·θf) − (d1 − r·θ1)."""
        d1 = self.v0_m_s * self.t1_s
        theta1 = self.theta0_rad + self.omega0_rad_s * self.t1_s
        return (self.df_m - self.r_m * self.thetaf_rad) - (d1 - self.r_m * theta1)


@dataclass(frozen=True)
class Observations:
    """Data of one kind to fit: times from roll initiation (s), values (SI).

    ``kind``: "distance", "speed", "roll_rate" or "roll_angle"; ``source`` says what they are.
    """

    kind: str
    t_s: FloatArray
    values: FloatArray
    source: str

    def thinned(self, n: int = MAX_FIT_SAMPLES) -> Observations:
        """Every k-th sample so that about n remain."""
        step = max(1, int(np.ceil(self.t_s.size / n)))
        return Observations(self.kind, self.t_s[::step], self.values[::step],
                            self.source + (f" (every {step}th sample)" if step > 1 else ""))


def predict(sol: Solution, obs: Observations) -> FloatArray:
    """The model's value of ``obs.kind`` at ``obs.t_s``; shape sol.shape + (T,) or (T,)."""
    h = history(sol, obs.t_s)
    return {"distance": h.d_m, "speed": h.v_m_s, "roll_rate": h.omega_rad_s,
            "roll_angle": h.theta_rad}[obs.kind]


def r_squared(pred: FloatArray, obs: Observations) -> FloatArray:
    """R² = 1 − SS_res/SS_tot of predictions (…, T) against the observations."""
    y = obs.values
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    if ss_tot <= 0:
        raise FitError(f"{obs.source}: all values equal; R² is undefined")
    out: FloatArray = 1.0 - np.sum((pred - y) ** 2, axis=-1) / ss_tot
    return out


def constrained(inputs: FitInputs, f_s: npt.ArrayLike, h1_free: npt.ArrayLike | None = None,
                splits_s: npt.ArrayLike | None = None
                ) -> tuple[RolloverParams, npt.NDArray[np.bool_]]:
    """Parameter sets that meet both measured totals exactly, vectorised over f_s (and, for N
    segments, the first N − 1 h1 values ``h1_free`` and the split times, trailing axis N − 1).

    Returns the parameters and a mask of the sets for which the constraints have a solution
    (positive slip left for the last segment, sliding ending in the last segment, v2 > 0,
    df > d2); the other sets hold placeholders.
    """
    x = inputs
    g, r, k = x.g_m_s2, x.r_m, x.k_m
    shape = np.broadcast_shapes(np.shape(f_s), *(np.shape(v) for v in (
        x.v0_m_s, x.omega0_rad_s, x.theta0_rad, x.t1_s, x.df_m, x.thetaf_rad)))
    fs = np.broadcast_to(np.asarray(f_s, dtype=np.float64), shape)
    u = np.broadcast_to(np.asarray(x.v0_m_s - x.omega0_rad_s * r, dtype=np.float64), shape)
    slip = np.broadcast_to(np.asarray(x.slip_m, dtype=np.float64), shape)
    ok = (u > 0) & (slip > 0)
    start = np.broadcast_to(np.asarray(x.t1_s, dtype=np.float64), shape)
    h1_list: list[FloatArray] = []
    if splits_s is not None and h1_free is not None:
        h1f = np.asarray(h1_free, dtype=np.float64)
        sp = np.asarray(splits_s, dtype=np.float64)
        for i in range(sp.shape[-1]):
            h1 = np.broadcast_to(h1f[..., i], fs.shape)
            alpha = g / k**2 * (fs * r - h1)
            c = fs * g + alpha * r
            dur = sp[..., i] - start
            u_end = u - c * dur
            ok &= (dur > 0) & (u_end > 0)
            slip = slip - 0.5 * (u + u_end) * dur
            u, start = u_end, np.broadcast_to(sp[..., i], fs.shape)
            h1_list.append(h1)
    ok &= slip > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        c_last = np.where(ok, u**2 / (2.0 * np.where(ok, slip, 1.0)), 1.0)
        alpha_last = (c_last - fs * g) / r
        h1_last = fs * r - alpha_last * k**2 / g
        t2 = start + np.where(ok, u / c_last, 0.0)
        tau = t2 - x.t1_s
        v2 = x.v0_m_s - fs * g * tau
        d2 = x.v0_m_s * x.t1_s + x.v0_m_s * tau - 0.5 * fs * g * tau**2
        roll_dist = x.df_m - d2
        ok &= (v2 > 0) & (roll_dist > 0) & (fs > 0)
        a2 = np.where(ok, v2**2 / (2.0 * np.where(ok, roll_dist, 1.0)), 1.0)
        h2 = a2 * (r**2 + k**2) / (r * g)
    h1_all = np.stack([*h1_list, h1_last], axis=-1) if h1_list else h1_last
    params = RolloverParams(
        r_m=r, k_m=k, v0_m_s=x.v0_m_s, omega0_rad_s=x.omega0_rad_s, theta0_rad=x.theta0_rad,
        t1_s=x.t1_s, f_s=np.where(ok, fs, 0.5), h1_m=np.where(ok[..., None] if h1_list else ok,
                                                             h1_all, 0.0),
        h2_m=np.where(ok, h2, 0.1),
        split_s=None if splits_s is None else np.broadcast_to(
            np.asarray(splits_s, dtype=np.float64), (*fs.shape, len(h1_list))),
        g_m_s2=g)
    return params, ok


@dataclass(frozen=True)
class Score:
    """R² of each kind of data and the objective (their mean), per parameter set."""

    r2_trans: FloatArray | None
    r2_rot: FloatArray | None
    objective: FloatArray


def score(params: RolloverParams, ok: npt.NDArray[np.bool_], trans: Observations | None,
          rot: Observations | None) -> Score:
    """R² of the parameter sets (flattened to 1-D); sets outside the model or for which the
    constraints have no solution score −inf."""
    flat = flatten(params, ok.shape)
    sol = solve(flat, invalid="mask")
    valid = sol.valid & ok.ravel()
    n = valid.size
    r2: dict[str, FloatArray | None] = {"trans": None, "rot": None}
    if valid.any():
        good = solve(take(flat, np.flatnonzero(valid)))
    for key, obs in (("trans", trans), ("rot", rot)):
        if obs is None:
            continue
        out = np.full(n, -np.inf)
        if valid.any():
            out[valid] = r_squared(predict(good, obs), obs)
        r2[key] = out
    parts = [v for v in r2.values() if v is not None]
    return Score(r2["trans"], r2["rot"], np.mean(parts, axis=0))


@dataclass(frozen=True)
class PointFit:
    """The best constrained parameter set for one data set.

    ``success`` and ``message`` are the optimizer's (scipy's bounded scalar search for one
    sliding segment, differential evolution for several), as scipy.optimize results carry
    them; a search that did not converge says so in ``notes`` too.
    """

    params: RolloverParams
    solution: Solution
    r2_trans: float | None
    r2_rot: float | None
    objective: float
    segments: int
    notes: tuple[str, ...] = field(default_factory=tuple)
    success: bool = True
    message: str = ""
    f_s_at_edge: bool = False
    """f_s is at an end of the search range (`F_S_BOUNDS`): the data would take it further,
    and the parameters are the range's edge, not an optimum (said in ``notes`` too)."""


def _one_segment(inputs: FitInputs, trans: Observations | None, rot: Observations | None,
                 grid: int = 121) -> PointFit:
    fs_grid = np.linspace(*F_S_BOUNDS, grid)
    params, ok = constrained(inputs, fs_grid)
    if not ok.any():
        raise FitError(_why_unsolvable(inputs))
    sc = score(params, ok, trans, rot)
    best = int(np.argmax(sc.objective))
    lo = fs_grid[max(best - 1, 0)]
    hi = fs_grid[min(best + 1, grid - 1)]

    def negative(f: float) -> float:
        p, good = constrained(inputs, np.array([f]))
        s = score(p, good, trans, rot)
        return -float(s.objective[0]) if np.isfinite(s.objective[0]) else 1e9

    res = minimize_scalar(negative, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-5})
    f_best = float(res.x) if -res.fun >= sc.objective[best] else float(fs_grid[best])
    return _with_result(_point(inputs, np.array(f_best), None, None, trans, rot, 1),
                        bool(res.success), str(res.message))


def _with_result(point: PointFit, success: bool, message: str) -> PointFit:
    """The point fit with its optimizer's outcome (and a note where it did not converge)."""
    notes = point.notes if success else (*point.notes, f"the search did not converge: "
                                         f"{message}")
    return replace(point, success=success, message=message, notes=notes)


def _point(inputs: FitInputs, f_s: FloatArray, h1_free: FloatArray | None,
           splits: FloatArray | None, trans: Observations | None, rot: Observations | None,
           segments: int) -> PointFit:
    params, ok = constrained(inputs, f_s, h1_free, splits)
    if not bool(np.all(ok)):
        raise FitError(_why_unsolvable(inputs))
    sc = score(params, ok, trans, rot)
    return PointFit(params=params, solution=solve(params),
                    r2_trans=None if sc.r2_trans is None else float(sc.r2_trans[0]),
                    r2_rot=None if sc.r2_rot is None else float(sc.r2_rot[0]),
                    objective=float(sc.objective[0]), segments=segments)


def _n_segments(inputs: FitInputs, trans: Observations | None, rot: Observations | None,
                n: int, seed: int = 0) -> PointFit:
    """N sliding segments: differential evolution over f_s, h1[0..N−2] and the splits (as
    fractions of the sliding phase of a first single-segment fit)."""
    first = _one_segment(inputs, trans, rot)
    t1 = inputs.t1_s
    t2_guess = float(first.solution.t2_s)
    span = max(2.0 * (t2_guess - t1), 0.2)
    r = inputs.r_m

    def unpack(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        fs = x[0]
        h1 = np.stack([x[1 + i] for i in range(n - 1)], axis=-1) * r
        fractions = np.cumsum(np.stack([x[n + i] for i in range(n - 1)], axis=-1), axis=-1)
        return fs, h1, t1 + fractions * span

    def negative(x: FloatArray) -> FloatArray:
        fs, h1, splits = unpack(np.asarray(x, dtype=np.float64))
        params, ok = constrained(inputs, fs, h1, splits)
        if not ok.any():
            return np.full(np.shape(fs), 1e9)
        sc = score(params, ok, trans, rot)
        return np.where(np.isfinite(sc.objective), -sc.objective, 1e9).reshape(np.shape(fs))

    lows = [F_S_BOUNDS[0]] + [-0.5] * (n - 1) + [0.02] * (n - 1)
    highs = [F_S_BOUNDS[1]] + [1.5] * (n - 1) + [0.9 / (n - 1)] * (n - 1)
    res = differential_evolution(negative, Bounds(lows, highs),  # type: ignore[arg-type]
                                 seed=seed, vectorized=True, popsize=25, maxiter=200,
                                 tol=1e-8, polish=False, updating="deferred")
    fs, h1, splits = unpack(np.asarray(res.x, dtype=np.float64)[:, None])
    return _with_result(_point(inputs, fs[0], h1[0], splits[0], trans, rot, n),
                        bool(res.success), str(res.message))


EDGE_F_S = 1e-3
"""A fitted f_s this close to an end of `F_S_BOUNDS` is that end: the search stopped there."""


def _at_edge(point: PointFit) -> PointFit:
    """The point fit, with a note where its f_s is at an end of the search range: the data
    would take it further, and the parameters are the range's edge, not an optimum."""
    f = float(np.asarray(point.params.f_s).reshape(-1)[0])
    lo, hi = F_S_BOUNDS
    if lo + EDGE_F_S < f < hi - EDGE_F_S:
        return point
    end = "upper" if f >= hi - EDGE_F_S else "lower"
    note = (f"f_s = {f:.3g} is the {end} end of the search range ({lo:g}–{hi:g}): the data "
            "would take it further, so these parameters are the range's edge, not the "
            "data's optimum (the model does not describe this test well)")
    return replace(point, notes=(*point.notes, note), f_s_at_edge=True)


def _why_unsolvable(inputs: FitInputs) -> str:
    x = inputs
    u = float(x.v0_m_s - x.omega0_rad_s * x.r_m)
    if u <= 0:
        return (f"no sliding at first contact: v0 = {x.v0_m_s:.3g} m/s ≤ ω0·r = "
                f"{x.omega0_rad_s * x.r_m:.3g} m/s")
    if float(x.slip_m) <= 0:
        return (f"the measured totals leave no slip for the sliding phase: (df − r·θf) − "
                f"(d1 − r·θ1) = {float(x.slip_m):.3g} m ≤ 0 (df = {x.df_m:.4g} m, θf = "
                f"{x.thetaf_rad:.4g} rad, r = {x.r_m:.4g} m): check the rest distance, the "
                "number of rolls and r")
    return ("no f_s in [{:.2f}, {:.2f}] gives v2 > 0 and a positive rolling distance with "
            "these inputs and totals").format(*F_S_BOUNDS)


def fit(inputs: FitInputs, trans: Observations | None, rot: Observations | None,
        segments: int = 1) -> PointFit:
    """The best parameter set (``segments`` sliding segments) meeting the measured totals.

    Raises:
        FitError: no data of either kind, or no parameter set meets the totals.
    """
    if trans is None and rot is None:
        raise FitError("nothing to fit: the record has neither translation data (positions "
                       "or speeds) nor rotation data (roll rates or roll angles)")
    trans = trans.thinned() if trans is not None else None
    rot = rot.thinned() if rot is not None else None
    if segments < 1:
        raise FitError(f"segments must be ≥ 1, got {segments}")
    if segments == 1:
        return _at_edge(_one_segment(inputs, trans, rot))
    return _at_edge(_n_segments(inputs, trans, rot, segments))


def split_suggested(point: PointFit, rot: Observations | None) -> str | None:
    """Why one sliding segment does not describe the data, or None.

    In the first half of the sliding phase: where the data's roll rate falls after first
    contact to more than 15 % of ω0 below the lowest the one-segment fit gets there, one
    segment cannot describe the data (the paper's S0) and a split sliding phase is suggested.
    """
    if rot is None or rot.kind != "roll_rate" or point.segments != 1:
        return None
    sol = point.solution
    t1, t2 = float(sol.t1_s), float(sol.t2_s)
    w0 = float(sol.omega0_rad_s)
    inside = (rot.t_s >= t1) & (rot.t_s <= t1 + 0.5 * (t2 - t1))
    if inside.sum() < 5:
        return None
    low = float(np.min(rot.values[inside]))
    model_low = float(np.min(history(sol, rot.t_s[inside]).omega_rad_s))
    if model_low - low > 0.15 * w0:
        return (f"the roll rate falls after first contact (from {np.degrees(w0):.0f} to "
                f"{np.degrees(low):.0f} deg/s), which one sliding segment cannot follow "
                f"(it stays above {np.degrees(model_low):.0f} deg/s): fit the sliding phase "
                "in two parts (--segments 2)")
    return None


def constant_deceleration(inputs: FitInputs, trans: Observations | None,
                          rot: Observations | None) -> tuple[float | None, float | None]:
    """R² of the slide-to-stop baseline: constant deceleration from roll initiation to rest
    for both translation (``a = v0²/(2·df)``) and rotation (``α = ω0²/(2·(θf − θ0))``)."""
    x = inputs
    out: list[float | None] = []
    for obs in (trans, rot):
        if obs is None:
            out.append(None)
            continue
        if obs.kind in ("distance", "speed"):
            v0, total, start = float(x.v0_m_s), float(x.df_m), 0.0
        else:
            v0 = float(x.omega0_rad_s)
            total, start = float(x.thetaf_rad - x.theta0_rad), float(x.theta0_rad)
        if v0 <= 0 or total <= 0:
            out.append(None)
            continue
        a = v0**2 / (2.0 * total)
        tc = np.clip(obs.t_s, 0.0, v0 / a)
        rate = np.where(obs.t_s < v0 / a, v0 - a * tc, 0.0)
        pos = start + v0 * tc - 0.5 * a * tc**2
        pred = rate if obs.kind in ("speed", "roll_rate") else pos
        out.append(float(r_squared(pred, obs)))
    return out[0], out[1]
