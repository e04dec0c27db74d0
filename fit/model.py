"""The pseudo-cylindrical rollover model (Funk et al., SAE 2012-01-0605), vectorised.

Equations as written out in ``MODEL_NOTES.md`` (not the printed paper, which has typos).
SI units throughout: m, s, rad, m/s, rad/s, m/s², rad/s². ``t = 0`` and ``d = 0`` at roll
initiation (end of tire marks).

Phases:
    airborne ``0 <= t < t1`` (v = v0, ω = ω0);
    sliding ``t1 <= t < t2`` (a1 = −f_s·g, α1 = g/k²·(f_s·r − h1), one h1 per segment);
    rolling ``t2 <= t < tf`` (v = ω·r, a2 = −r·g·h2/(r² + k²), α2 = a2/r);
    rest ``t >= tf`` (the state at rest holds).

Every parameter may be a float or a numpy array; arrays broadcast against each other, so one
call solves many parameter sets at once (Monte Carlo). A sliding phase of N segments is given by
``h1_m`` with a trailing axis of length N and ``split_s`` with a trailing axis of N − 1 (the
absolute times at which one segment hands over to the next); with ``split_s=None`` there is one
segment and ``h1_m`` has the parameter shape.

`solve` returns the closed-form results; `history` the time histories v(t), d(t), ω(t), θ(t).
A parameter set outside the model raises a `fit.errors.ModelError` subclass naming the failed
condition and its values, or (``invalid="mask"``) is marked in ``Solution.valid`` and
``Solution.failure`` with NaN results; a NaN never leaves unmarked.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Literal

import numpy as np
import numpy.typing as npt

from fit.errors import ERROR_FOR_CONDITION, Condition, ModelError
from fit.units import G_STANDARD_M_S2, rad_to_deg
from fit.vehicle import Vehicle

FloatArray = npt.NDArray[np.float64]
ArrayLike = float | npt.ArrayLike


class Phase(IntEnum):
    """Phase of a rollover at a given time."""

    PRE_TRIP = 0
    AIRBORNE = 1
    SLIDING = 2
    ROLLING = 3
    REST = 4


def _as_float(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


@dataclass(frozen=True)
class RolloverParams:
    """Inputs and parameters of the model; each field a float or an array (SI units).

    Attributes:
        r_m: effective radius r = (H + W)/π, m.
        k_m: roll radius of gyration, m.
        v0_m_s: CG speed at roll initiation, m/s (> 0).
        omega0_rad_s: roll rate at roll initiation, rad/s (>= 0, in the roll direction).
        theta0_rad: roll angle at roll initiation, rad.
        t1_s: time of first ground contact after roll initiation, s (>= 0).
        f_s: sliding drag coefficient (> 0), dimensionless.
        h1_m: ground-force location forward of the CG in the sliding phase, m; with
            ``split_s`` given, a trailing axis of one value per sliding segment.
        h2_m: ground-force location forward of the CG in the rolling phase, m (> 0).
        split_s: times (from roll initiation, s) at which sliding segment i hands over to
            segment i + 1; trailing axis N − 1; None for one segment.
        g_m_s2: gravity, m/s²; standard gravity by default (the paper's 32.2 ft/s² is
            `fit.units.G_PAPER_M_S2`).
    """

    r_m: ArrayLike
    k_m: ArrayLike
    v0_m_s: ArrayLike
    omega0_rad_s: ArrayLike
    theta0_rad: ArrayLike
    t1_s: ArrayLike
    f_s: ArrayLike
    h1_m: ArrayLike
    h2_m: ArrayLike
    split_s: ArrayLike | None = None
    g_m_s2: float = G_STANDARD_M_S2

    @classmethod
    def from_vehicle(
        cls,
        vehicle: Vehicle,
        *,
        v0_m_s: ArrayLike,
        omega0_rad_s: ArrayLike,
        theta0_rad: ArrayLike,
        t1_s: ArrayLike,
        f_s: ArrayLike,
        h1_m: ArrayLike,
        h2_m: ArrayLike,
        split_s: ArrayLike | None = None,
        g_m_s2: float = G_STANDARD_M_S2,
    ) -> RolloverParams:
        """The parameters for one `Vehicle` (its r and k)."""
        return cls(
            r_m=vehicle.r_m,
            k_m=vehicle.k_m,
            v0_m_s=v0_m_s,
            omega0_rad_s=omega0_rad_s,
            theta0_rad=theta0_rad,
            t1_s=t1_s,
            f_s=f_s,
            h1_m=h1_m,
            h2_m=h2_m,
            split_s=split_s,
            g_m_s2=g_m_s2,
        )

    @property
    def n_segments(self) -> int:
        """Number of sliding segments N."""
        if self.split_s is None:
            return 1
        split = _as_float(self.split_s)
        return 1 + (split.shape[-1] if split.ndim else 1)

    def h1_segments_m(self) -> FloatArray:
        """h1 with a trailing segment axis of length N, m."""
        h1 = _as_float(self.h1_m)
        if self.split_s is None:
            return h1[..., np.newaxis]
        n = self.n_segments
        if h1.ndim == 0 or h1.shape[-1] != n:
            raise ModelError(
                f"h1_m must have a trailing axis of {n} values (one per sliding segment, "
                f"from split_s with {n - 1} split times); got shape {h1.shape}"
            )
        return h1

    def split_times_s(self) -> FloatArray:
        """Split times with a trailing axis of length N − 1 (empty for one segment), s."""
        if self.split_s is None:
            return np.zeros((0,), dtype=np.float64)
        split = _as_float(self.split_s)
        return split if split.ndim else split[np.newaxis]


@dataclass(frozen=True)
class Solution:
    """Closed-form results of the model; every array has the parameter shape unless noted.

    Times in s from roll initiation, distances in m from the trip point, speeds in m/s, angles
    in rad (total, including θ0), accelerations in m/s² and rad/s².

    ``valid`` is False (and every result NaN) for parameter sets outside the model, with the
    reason in ``failure`` (`fit.errors.Condition` codes); only with ``solve(invalid="mask")``.
    """

    params: RolloverParams
    t1_s: FloatArray
    t2_s: FloatArray
    tf_s: FloatArray
    v0_m_s: FloatArray
    v2_m_s: FloatArray
    omega0_rad_s: FloatArray
    omega2_rad_s: FloatArray
    d1_m: FloatArray
    d2_m: FloatArray
    df_m: FloatArray
    theta0_rad: FloatArray
    theta1_rad: FloatArray
    theta2_rad: FloatArray
    thetaf_rad: FloatArray
    a1_m_s2: FloatArray
    a2_m_s2: FloatArray
    alpha1_rad_s2: FloatArray
    """Roll acceleration of each sliding segment: trailing axis N."""
    alpha2_rad_s2: FloatArray
    f2: FloatArray
    """Friction coefficient the rolling phase needs (dimensionless)."""
    a_overall_m_s2: FloatArray
    """Slide-to-stop equivalent deceleration ``−v0²/(2·df)``."""
    segment_start_s: FloatArray
    """Start time of each sliding segment (trailing axis N)."""
    segment_sliding_s: FloatArray
    """Time spent sliding in each segment (trailing axis N); 0 for a segment after t2."""
    end_segment: npt.NDArray[np.intp]
    """Index of the sliding segment in which sliding ends."""
    r_m: FloatArray
    g_m_s2: float
    valid: npt.NDArray[np.bool_] = field(repr=False)
    failure: npt.NDArray[np.int8] = field(repr=False)

    @property
    def shape(self) -> tuple[int, ...]:
        """The parameter shape."""
        return self.t2_s.shape

    @property
    def t2_over_tf(self) -> FloatArray:
        """Fraction of the rollover time spent sliding."""
        return self.t2_s / self.tf_s

    @property
    def theta2_over_thetaf(self) -> FloatArray:
        """Fraction of the total roll angle reached at the end of sliding."""
        return self.theta2_rad / self.thetaf_rad

    @property
    def d2_over_df(self) -> FloatArray:
        """Fraction of the rest distance covered at the end of sliding."""
        return self.d2_m / self.df_m

    @property
    def a1_g(self) -> FloatArray:
        """Sliding deceleration in g (with this solution's g)."""
        return self.a1_m_s2 / self.g_m_s2

    @property
    def a2_g(self) -> FloatArray:
        """Rolling deceleration in g (with this solution's g)."""
        return self.a2_m_s2 / self.g_m_s2

    @property
    def a_overall_g(self) -> FloatArray:
        """Overall (slide-to-stop equivalent) deceleration in g: Table 3's a_overall."""
        return self.a_overall_m_s2 / self.g_m_s2


def _ramp(t: FloatArray, start: FloatArray, length: FloatArray) -> FloatArray:
    """Time spent in [start, start + length] up to t (0 before, length after)."""
    return np.clip(t - start, 0.0, length)


def _ramp_integral(t: FloatArray, start: FloatArray, length: FloatArray) -> FloatArray:
    """Integral of `_ramp` from −∞ to t."""
    x = np.maximum(t - start, 0.0)
    inside = np.minimum(x, length)
    integral: FloatArray = 0.5 * inside**2 + length * (x - inside)
    return integral


def _raise_first(
    failure: npt.NDArray[np.int8],
    values: dict[str, FloatArray],
    domain: dict[str, tuple[npt.NDArray[np.bool_], Callable[[tuple[int, ...]], str]]],
) -> None:
    """Raise the ModelError for the first failing parameter set, with its values."""
    idx: tuple[int, ...] = (
        tuple(int(i) for i in np.argwhere(failure != Condition.OK)[0]) if failure.ndim else ()
    )
    condition = Condition(int(failure[idx]))
    count = int(np.count_nonzero(failure == condition))

    def v(name: str) -> float:
        return float(values[name][idx])

    deg = rad_to_deg
    if condition is Condition.INVALID_PARAMETER:
        msg = "invalid model parameter: " + "; ".join(
            text(idx) for bad, text in domain.values() if bad[idx]
        )
    elif condition is Condition.NO_SLIDING:
        msg = (
            "v0 <= ω0·r: no relative sliding at first contact, the sliding phase has zero "
            f"length (v0 = {v('v0'):.4g} m/s, ω0·r = {v('omega0') * v('r'):.4g} m/s with "
            f"ω0 = {deg(v('omega0')):.4g} deg/s, r = {v('r'):.4g} m)"
        )
    elif condition is Condition.SLIDING_NEVER_ENDS:
        msg = (
            "α1·r + f_s·g <= 0 in the last sliding segment: sliding never ends "
            f"(α1 = {deg(v('alpha_last')):.4g} deg/s², r = {v('r'):.4g} m, f_s = {v('f_s'):.4g}, "
            f"α1·r + f_s·g = {v('rate_last'):.4g} m/s²)"
        )
    elif condition is Condition.NEVER_STOPS_ROLLING:
        msg = f"h2 <= 0: the vehicle never stops rolling (h2 = {v('h2'):.4g} m)"
    elif condition is Condition.INSUFFICIENT_FRICTION:
        msg = (
            "f2 > f_s: rolling without sliding needs more friction than is available "
            f"(f2 = r·h2/(r² + k²) = {v('f2'):.4g}, f_s = {v('f_s'):.4g}, h2 = {v('h2'):.4g} m)"
        )
    else:
        msg = (
            "ω2 <= 0: the roll stops (or reverses) before sliding ends, so rolling cannot "
            f"start (ω2 = {deg(v('omega2')):.4g} deg/s at t2 = {v('t2'):.4g} s)"
        )
    if failure.ndim:
        msg += f" [parameter set {idx}; {count} of {failure.size} sets fail this condition]"
    raise ERROR_FOR_CONDITION[condition](msg, index=idx, count=count)


def _domain_messages(
    domain: dict[str, npt.NDArray[np.bool_]],
    finite: dict[str, npt.NDArray[np.bool_]],
    sv: dict[str, FloatArray],
    seg_start: FloatArray,
) -> dict[str, tuple[npt.NDArray[np.bool_], Callable[[tuple[int, ...]], str]]]:
    """For each domain check: its failure mask and a function giving the message at an index."""
    rules = {
        "r": ("effective radius r must be > 0", "m"),
        "k": ("radius of gyration k must be > 0", "m"),
        "v0": ("trip speed v0 must be > 0", "m/s"),
        "omega0": ("roll rate ω0 at roll initiation must be >= 0 (in the roll direction)",
                   "rad/s"),
        "t1": ("first ground contact time t1 must be >= 0", "s"),
        "f_s": ("sliding drag coefficient f_s must be > 0", ""),
    }

    def nonfinite(i: tuple[int, ...]) -> str:
        names = [name for name, ok in finite.items() if not ok[i]]
        return "not finite (NaN or inf): " + ", ".join(names)

    def split(i: tuple[int, ...]) -> str:
        return f"t1 and the sliding split times must increase strictly, got {seg_start[i]} s"

    def rule(name: str) -> Callable[[tuple[int, ...]], str]:
        text, unit = rules[name]
        return lambda i: f"{text}, got {float(sv[name][i]):.6g} {unit}".rstrip()

    out: dict[str, tuple[npt.NDArray[np.bool_], Callable[[tuple[int, ...]], str]]] = {
        "nonfinite": (domain["nonfinite"], nonfinite),
        "split": (domain["split"], split),
    }
    out |= {name: (domain[name], rule(name)) for name in rules}
    return out


def _sliding_lengths(segment_start_s: FloatArray, t2_s: FloatArray) -> FloatArray:
    """Time spent sliding in each segment (trailing axis N), given the segment starts and t2."""
    ends = np.concatenate([segment_start_s[..., 1:], t2_s[..., np.newaxis]], axis=-1)
    lengths: FloatArray = np.clip(np.minimum(ends, t2_s[..., np.newaxis]) - segment_start_s,
                                  0.0, None)
    return lengths


def solve(params: RolloverParams, *, invalid: Literal["raise", "mask"] = "raise") -> Solution:
    """Solve the model in closed form for one or many parameter sets.

    Args:
        params: the inputs and parameters (SI).
        invalid: ``"raise"`` (default) raises for the first parameter set outside the model;
            ``"mask"`` marks such sets in ``Solution.valid``/``failure`` and sets their results
            to NaN (for Monte Carlo).

    Raises:
        InvalidParameterError: a parameter is not finite or outside its domain (r, k, v0,
            f_s <= 0; ω0 < 0; t1 < 0; split times not increasing after t1; g <= 0).
        NoSlidingPhaseError: v0 <= ω0·r.
        SlidingNeverEndsError: α1·r + f_s·g <= 0 (in the last sliding segment).
        NeverStopsRollingError: h2 <= 0.
        InsufficientFrictionError: f2 > f_s.
        StopsWhileSlidingError: ω2 <= 0 (the roll stops or reverses before sliding ends).
    """
    if not (np.isfinite(params.g_m_s2) and params.g_m_s2 > 0):
        raise ERROR_FOR_CONDITION[Condition.INVALID_PARAMETER](
            f"invalid model parameter: g must be finite and > 0, got {params.g_m_s2!r} m/s²"
        )
    g = float(params.g_m_s2)
    h1_seg = params.h1_segments_m()
    split = params.split_times_s()
    scalars = {
        "r": _as_float(params.r_m),
        "k": _as_float(params.k_m),
        "v0": _as_float(params.v0_m_s),
        "omega0": _as_float(params.omega0_rad_s),
        "theta0": _as_float(params.theta0_rad),
        "t1": _as_float(params.t1_s),
        "f_s": _as_float(params.f_s),
        "h2": _as_float(params.h2_m),
    }
    try:
        shape = np.broadcast_shapes(
            *(x.shape for x in scalars.values()), h1_seg.shape[:-1], split.shape[:-1]
        )
    except ValueError as exc:
        raise ModelError(f"model parameter shapes do not broadcast: {exc}") from None
    n_seg = h1_seg.shape[-1]
    sv = {name: np.broadcast_to(x, shape) for name, x in scalars.items()}
    r, k, v0, w0, th0, t1, fs, h2 = (sv[n] for n in
                                     ("r", "k", "v0", "omega0", "theta0", "t1", "f_s", "h2"))
    h1 = np.broadcast_to(h1_seg, (*shape, n_seg))
    splits = np.broadcast_to(split, (*shape, n_seg - 1))

    failure = np.zeros(shape, dtype=np.int8)

    def mark(cond: Condition, where: npt.NDArray[np.bool_]) -> None:
        failure[(failure == Condition.OK) & where] = cond

    # Domain checks: every input finite, lengths and speeds positive, times ordered.
    seg_start = np.concatenate([t1[..., np.newaxis], splits], axis=-1)
    finite: dict[str, npt.NDArray[np.bool_]] = {name: np.isfinite(x) for name, x in sv.items()}
    finite["h1"] = np.asarray(np.isfinite(h1).all(axis=-1))
    finite["split"] = np.asarray(np.isfinite(splits).all(axis=-1))
    domain = {"nonfinite": ~np.logical_and.reduce(list(finite.values()))}
    with np.errstate(invalid="ignore"):
        domain |= {
            "r": ~(r > 0), "k": ~(k > 0), "v0": ~(v0 > 0), "omega0": ~(w0 >= 0),
            "t1": ~(t1 >= 0), "f_s": ~(fs > 0),
            "split": ~(np.diff(seg_start, axis=-1) > 0).all(axis=-1),
        }
    for bad in domain.values():
        mark(Condition.INVALID_PARAMETER, bad)

    with np.errstate(all="ignore"):
        # Airborne.
        d1 = v0 * t1
        th1 = th0 + w0 * t1
        # Sliding, segment by segment: u = v − ω·r falls at rate c = f_s·g + α·r.
        a1 = -fs * g
        alpha1 = g / k[..., np.newaxis] ** 2 * (fs[..., np.newaxis] * r[..., np.newaxis] - h1)
        rate = -a1[..., np.newaxis] + alpha1 * r[..., np.newaxis]
        u0 = v0 - w0 * r
        mark(Condition.NO_SLIDING, ~(u0 > 0))
        # Rolling constants (needed for two more checks before the sliding end is searched).
        f2 = r * h2 / (r**2 + k**2)
        mark(Condition.NEVER_STOPS_ROLLING, ~(h2 > 0))
        mark(Condition.INSUFFICIENT_FRICTION, f2 > fs)

        t2 = np.full(shape, np.inf)
        end_seg = np.full(shape, n_seg - 1, dtype=np.intp)
        ended = np.zeros(shape, dtype=bool)
        u = u0.copy()
        for i in range(n_seg):
            start = seg_start[..., i]
            length = seg_start[..., i + 1] - start if i + 1 < n_seg else np.full(shape, np.inf)
            c = rate[..., i]
            tau = np.where(c > 0, u / c, np.inf)
            here = ~ended & np.isfinite(tau) & (tau <= length)
            t2 = np.where(here, start + tau, t2)
            end_seg = np.where(here, i, end_seg)
            ended |= here
            u = u - c * length
        mark(Condition.SLIDING_NEVER_ENDS, ~ended)

        seg_len = _sliding_lengths(seg_start, t2)
        tau2 = t2 - t1
        v2 = v0 + a1 * tau2
        d2 = d1 + v0 * tau2 + 0.5 * a1 * tau2**2
        w2 = w0 + (alpha1 * seg_len).sum(axis=-1)
        th2 = th0 + w0 * t2 + (
            alpha1 * _ramp_integral(t2[..., np.newaxis], seg_start, seg_len)).sum(axis=-1)
        # ω may dip below zero inside a split sliding phase (S0's printed parameters do, by
        # 8 deg/s, as its roll "nearly stopped"); it must be positive when rolling starts.
        mark(Condition.STOPS_WHILE_SLIDING, ~(w2 > 0))

        a2 = -f2 * g
        alpha2 = -g * h2 / (r**2 + k**2)
        tf = t2 - w2 / alpha2
        thf = th2 + w2**2 / (2.0 * np.abs(alpha2))
        df = d2 + v2**2 / (2.0 * np.abs(a2))
        a_overall = -(v0**2) / (2.0 * df)

    valid = failure == Condition.OK
    if not valid.all() and invalid == "raise":
        values = {**sv, "omega2": w2, "t2": t2, "f2": f2, "alpha_last": alpha1[..., -1],
                  "rate_last": rate[..., -1]}
        _raise_first(failure, values, _domain_messages(domain, finite, sv, seg_start))

    def out(x: FloatArray) -> FloatArray:
        x = np.array(x, dtype=np.float64)
        mask = ~valid if x.ndim == valid.ndim else ~valid[..., np.newaxis]
        x[np.broadcast_to(mask, x.shape)] = np.nan
        return x

    sol = Solution(
        params=params,
        t1_s=out(t1), t2_s=out(t2), tf_s=out(tf),
        v0_m_s=out(v0), v2_m_s=out(v2),
        omega0_rad_s=out(w0), omega2_rad_s=out(w2),
        d1_m=out(d1), d2_m=out(d2), df_m=out(df),
        theta0_rad=out(th0), theta1_rad=out(th1), theta2_rad=out(th2), thetaf_rad=out(thf),
        a1_m_s2=out(a1), a2_m_s2=out(a2),
        alpha1_rad_s2=out(alpha1), alpha2_rad_s2=out(alpha2),
        f2=out(f2), a_overall_m_s2=out(a_overall),
        segment_start_s=out(seg_start), segment_sliding_s=out(seg_len),
        end_segment=np.where(valid, end_seg, -1),
        r_m=np.array(r, dtype=np.float64), g_m_s2=g,
        valid=valid, failure=failure,
    )
    _check_finite(sol)
    return sol


def _check_finite(sol: Solution) -> None:
    """Guard: a valid parameter set must never produce a non-finite result."""
    for name in ("t2_s", "tf_s", "v2_m_s", "omega2_rad_s", "d2_m", "df_m", "theta2_rad",
                 "thetaf_rad", "alpha2_rad_s2", "a_overall_m_s2"):
        x = getattr(sol, name)
        if not np.isfinite(x[sol.valid]).all():
            raise ModelError(f"internal error: non-finite {name} for a valid parameter set")


@dataclass(frozen=True)
class History:
    """Time histories of the model; arrays have the broadcast shape of parameters and times.

    Attributes:
        t_s: the times, s from roll initiation.
        v_m_s: CG speed over ground, m/s.
        d_m: CG distance from the trip point, m.
        omega_rad_s: roll rate, rad/s.
        theta_rad: roll angle, rad (total, including θ0).
        sliding_velocity_m_s: v − ω·r, the perimeter's sliding velocity over the ground, m/s
            (the paper's Figure 3; zero from t2 on).
        phase: `Phase` code at each time.
    """

    t_s: FloatArray
    v_m_s: FloatArray
    d_m: FloatArray
    omega_rad_s: FloatArray
    theta_rad: FloatArray
    sliding_velocity_m_s: FloatArray
    phase: npt.NDArray[np.int8]


def history(solution: Solution, t_s: ArrayLike) -> History:
    """Evaluate v(t), d(t), ω(t), θ(t), v − ω·r and the phase at the given times.

    Times ``t_s`` are in s from roll initiation. For one parameter set (a solution of shape
    ``()``) any array of times works and the results have its shape. For a solution of shape
    S, the times broadcast against ``S + (1,)``: pass ``(T,)`` for the same times for every
    set, or ``S + (T,)`` for times of each set's own; the results have shape ``S + (T,)``.

    Before t = 0 the roll-initiation state is extrapolated (v = v0, ω = ω0); after tf the state
    at rest holds (v = ω = 0, d = df, θ = θf).

    Raises:
        ModelError: a time is NaN or infinite, the times do not broadcast, or the solution
            holds parameter sets outside the model.
    """
    t = _as_float(t_s)
    if not np.isfinite(t).all():
        raise ModelError("history: times must be finite (got NaN or inf)")
    if not solution.valid.all():
        raise ModelError(
            f"history: {int(np.count_nonzero(~solution.valid))} parameter set(s) are outside "
            "the model (see Solution.failure); evaluate only the valid ones"
        )
    sol = solution
    many = sol.shape != ()

    def p(x: FloatArray) -> FloatArray:
        """A per-set array, aligned with the time axis."""
        return x[..., np.newaxis] if many else x

    def seg(x: FloatArray, i: int) -> FloatArray:
        """Segment i of a per-segment array, aligned with the time axis."""
        return p(x[..., i])

    try:
        shape = np.broadcast_shapes((*sol.shape, 1) if many else (), t.shape)
    except ValueError:
        raise ModelError(f"history: times of shape {t.shape} do not broadcast against the "
                         f"parameter shape {sol.shape} + (1,)") from None
    t = np.broadcast_to(t, shape)
    t1, t2, tf = p(sol.t1_s), p(sol.t2_s), p(sol.tf_s)
    v0, w0, r = p(sol.v0_m_s), p(sol.omega0_rad_s), p(sol.r_m)
    a1, a2, alpha2 = p(sol.a1_m_s2), p(sol.a2_m_s2), p(sol.alpha2_rad_s2)
    tc = np.minimum(t, tf)  # the clock stops at rest

    # Translation: v0 until t1, a1 until t2, a2 until tf.
    slide, roll = t2 - t1, tf - t2
    v = v0 + a1 * _ramp(tc, t1, slide) + a2 * _ramp(tc, t2, roll)
    d = v0 * tc + a1 * _ramp_integral(tc, t1, slide) + a2 * _ramp_integral(tc, t2, roll)

    # Rotation: ω0 until t1, α1 of each sliding segment until t2, α2 until tf.
    omega = w0 + alpha2 * _ramp(tc, t2, roll)
    theta = p(sol.theta0_rad) + w0 * tc + alpha2 * _ramp_integral(tc, t2, roll)
    for i in range(sol.segment_start_s.shape[-1]):
        alpha = seg(sol.alpha1_rad_s2, i)
        start, length = seg(sol.segment_start_s, i), seg(sol.segment_sliding_s, i)
        omega = omega + alpha * _ramp(tc, start, length)
        theta = theta + alpha * _ramp_integral(tc, start, length)

    at_rest = t >= tf
    v = np.where(at_rest, 0.0, v)
    omega = np.where(at_rest, 0.0, omega)
    phase = np.select(
        [t < 0, t < t1, t < t2, t < tf],
        [Phase.PRE_TRIP, Phase.AIRBORNE, Phase.SLIDING, Phase.ROLLING],
        default=Phase.REST,
    ).astype(np.int8)
    return History(t_s=np.array(t), v_m_s=v, d_m=d, omega_rad_s=omega, theta_rad=theta,
                   sliding_velocity_m_s=v - omega * r, phase=phase)
