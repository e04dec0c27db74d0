"""The closed-form solution of the pseudo-cylindrical rollover model (Funk et al., SAE
2012-01-0605), vectorised: `solve`.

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
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from fit.errors import ERROR_FOR_CONDITION, Condition, ModelError
from fit.model.params import (
    FloatArray,
    RolloverParams,
    Solution,
    as_float,
    rolling_friction,
    sliding_lengths,
    sliding_roll_acceleration,
)
from fit.model.units import rad_to_deg


def ramp(t: FloatArray, start: FloatArray, length: FloatArray) -> FloatArray:
    """Time spent in [start, start + length] up to t (0 before, length after)."""
    return np.clip(t - start, 0.0, length)


def ramp_integral(t: FloatArray, start: FloatArray, length: FloatArray) -> FloatArray:
    """Integral of `ramp` from −∞ to t."""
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


CHUNK_SETS = 16384
"""``invalid="mask"`` solves at most this many parameter sets at a time (along the first
axis): each step's temporaries then stay in the processor's cache, which makes a solve of 10⁶
sets about twice as fast as one pass over whole arrays."""

_RESULTS = ("t2_s", "tf_s", "v2_m_s", "omega2_rad_s", "d2_m", "df_m", "theta2_rad",
            "thetaf_rad")
"""What `_solve_core` stores in a `Solution`; the rest it computes when read."""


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
        "r": as_float(params.r_m),
        "k": as_float(params.k_m),
        "v0": as_float(params.v0_m_s),
        "omega0": as_float(params.omega0_rad_s),
        "theta0": as_float(params.theta0_rad),
        "t1": as_float(params.t1_s),
        "f_s": as_float(params.f_s),
        "h2": as_float(params.h2_m),
    }
    try:
        shape = np.broadcast_shapes(
            *(x.shape for x in scalars.values()), h1_seg.shape[:-1], split.shape[:-1]
        )
    except ValueError as exc:
        raise ModelError(f"model parameter shapes do not broadcast: {exc}") from None
    n_seg = h1_seg.shape[-1]
    sv = {name: np.broadcast_to(x, shape) for name, x in scalars.items()}
    h1 = np.broadcast_to(h1_seg, (*shape, n_seg))
    splits = np.broadcast_to(split, (*shape, n_seg - 1))
    rows = max(1, CHUNK_SETS // max(1, int(np.prod(shape[1:], dtype=np.int64))))
    if invalid == "mask" and shape and shape[0] > rows:
        results, end_seg, failure = _solve_chunked(sv, h1, splits, g, rows)
    else:
        step = _solve_core(sv, h1, splits, g)
        if invalid == "raise" and not step.valid.all():
            values = {**sv, "omega2": step.raw["omega2_rad_s"], "t2": step.raw["t2_s"],
                      "f2": step.f2, "alpha_last": step.alpha1[..., -1],
                      "rate_last": step.rate[..., -1]}
            seg_start = step.seg_start
            domain, finite = _domain(sv, h1, splits, seg_start)
            _raise_first(step.failure, values, _domain_messages(domain, finite, sv, seg_start))
        results, end_seg, failure = step.masked(), step.end_segment, step.failure
    sol = Solution(
        params=params, **results, end_segment=end_seg, g_m_s2=g, valid=failure == Condition.OK,
        failure=failure)
    _check_finite(sol)
    return sol


@dataclass(frozen=True)
class _Step:
    """One pass of the closed form over an array of parameter sets: the raw results (not yet
    NaN where invalid) and what the checks found."""

    raw: dict[str, FloatArray]
    end_segment: npt.NDArray[np.intp]
    failure: npt.NDArray[np.int8]
    rate: FloatArray
    """α1·r + f_s·g, how fast the relative speed falls in each segment (for the messages)."""
    alpha1: FloatArray
    f2: FloatArray
    seg_start: FloatArray

    @property
    def valid(self) -> npt.NDArray[np.bool_]:
        """Sets inside the model."""
        ok: npt.NDArray[np.bool_] = self.failure == Condition.OK
        return ok

    def masked(self) -> dict[str, FloatArray]:
        """Each result as an array of its own (no view of the inputs), NaN for invalid sets."""
        valid = self.valid
        all_valid = bool(valid.all())
        out: dict[str, FloatArray] = {}
        for name, x in self.raw.items():
            if all_valid:
                out[name] = x if x.flags.owndata else np.array(x, dtype=np.float64)
            else:
                mask = ~valid if x.ndim == valid.ndim else ~valid[..., np.newaxis]
                out[name] = np.where(mask, np.nan, x)
        return out


def _solve_chunked(sv: dict[str, FloatArray], h1: FloatArray, splits: FloatArray, g: float,
                   rows: int) -> tuple[dict[str, FloatArray], npt.NDArray[np.intp],
                                       npt.NDArray[np.int8]]:
    """`_solve_core` over ``rows`` rows of the first axis at a time, into whole arrays."""
    n = sv["r"].shape[0]
    results: dict[str, FloatArray] = {}
    end_seg = np.empty(sv["r"].shape, dtype=np.intp)
    failure = np.empty(sv["r"].shape, dtype=np.int8)
    for lo in range(0, n, rows):
        part = slice(lo, min(lo + rows, n))
        step = _solve_core({k: x[part] for k, x in sv.items()}, h1[part], splits[part], g)
        bad = ~step.valid
        any_bad = bool(bad.any())
        for name, x in step.raw.items():
            if name not in results:
                results[name] = np.empty((n, *x.shape[1:]), dtype=np.float64)
            dst = results[name][part]
            dst[...] = x
            if any_bad:
                dst[bad] = np.nan
        end_seg[part], failure[part] = step.end_segment, step.failure
    return results, end_seg, failure


def _solve_core(sv: dict[str, FloatArray], h1: FloatArray, splits: FloatArray,
                g: float) -> _Step:
    """The closed form and its checks over parameter sets of one shape (the inputs broadcast
    to it; ``h1`` and ``splits`` with their trailing segment axes)."""
    r, k, v0, w0, th0, t1, fs, h2 = (sv[n] for n in
                                     ("r", "k", "v0", "omega0", "theta0", "t1", "f_s", "h2"))
    shape = r.shape
    n_seg = h1.shape[-1]
    seg_start = (t1[..., np.newaxis] if n_seg == 1
                 else np.concatenate([t1[..., np.newaxis], splits], axis=-1))
    in_domain = ~np.logical_or.reduce(list(_domain(sv, h1, splits, seg_start)[0].values()))

    with np.errstate(all="ignore"):
        # Sliding, segment by segment: u = v − ω·r falls at rate c = f_s·g + α·r.
        a1 = -fs * g
        alpha1 = sliding_roll_acceleration(g, r, k, fs, h1)
        rate = -a1[..., np.newaxis] + alpha1 * r[..., np.newaxis]
        u0 = v0 - w0 * r
        f2 = rolling_friction(r, k, h2)
        if n_seg == 1:
            # One segment: sliding lasts τ = u0/c (the general path's ramps, in closed form).
            c, al = rate[..., 0], alpha1[..., 0]
            tau2 = np.where(c > 0, u0 / c, np.inf)
            ended = np.isfinite(tau2)
            t2 = t1 + tau2
            end_seg = np.zeros(shape, dtype=np.intp)
            slid = np.maximum(tau2, 0.0)
            w2 = w0 + al * slid
            th2 = th0 + w0 * t2 + 0.5 * al * slid**2
        else:
            t2, ended, end_seg = _sliding_end(seg_start, rate, u0)
            seg_len = sliding_lengths(seg_start, t2)
            tau2 = t2 - t1
            w2 = w0 + (alpha1 * seg_len).sum(axis=-1)
            th2 = th0 + w0 * t2 + (
                alpha1 * ramp_integral(t2[..., np.newaxis], seg_start, seg_len)).sum(axis=-1)
        v2 = v0 + a1 * tau2
        d2 = v0 * t2 + 0.5 * a1 * tau2**2  # airborne v0·t1, then sliding

        a2 = -f2 * g
        alpha2 = a2 / r
        tf = t2 - w2 / alpha2
        thf = th2 + w2**2 / (2.0 * np.abs(alpha2))
        df = d2 + v2**2 / (2.0 * np.abs(a2))

    raw = dict(zip(_RESULTS, (t2, tf, v2, w2, d2, df, th2, thf), strict=True))
    # The first condition a set fails, in the order of the checks: assigned last to first.
    # ω may dip below zero inside a split sliding phase (S0's printed parameters do, by
    # 8 deg/s, as its roll "nearly stopped"); it must be positive when rolling starts.
    failure = np.zeros(shape, dtype=np.int8)
    with np.errstate(invalid="ignore"):
        for cond, bad in ((Condition.STOPS_WHILE_SLIDING, ~(w2 > 0)),
                          (Condition.SLIDING_NEVER_ENDS, ~ended),
                          (Condition.INSUFFICIENT_FRICTION, f2 > fs),
                          (Condition.NEVER_STOPS_ROLLING, ~(h2 > 0)),
                          (Condition.NO_SLIDING, ~(u0 > 0)),
                          (Condition.INVALID_PARAMETER, ~in_domain)):
            failure[bad] = cond
    ok = failure == Condition.OK
    return _Step(raw=raw, end_segment=np.where(ok, end_seg, -1), failure=failure, rate=rate,
                 alpha1=alpha1, f2=f2, seg_start=seg_start)


def _sliding_end(seg_start: FloatArray, rate: FloatArray, u0: FloatArray
                 ) -> tuple[FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.intp]]:
    """When sliding ends (t2, inf if never), whether it does, and in which segment, for N
    segments starting at ``seg_start`` whose relative speed falls at ``rate``."""
    shape = u0.shape
    n_seg = seg_start.shape[-1]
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
    return t2, ended, end_seg


def _domain(sv: dict[str, FloatArray], h1: FloatArray, splits: FloatArray,
            seg_start: FloatArray) -> tuple[dict[str, npt.NDArray[np.bool_]],
                                            dict[str, npt.NDArray[np.bool_]]]:
    """Each domain check's failure mask, and which inputs are finite (for the messages)."""
    finite: dict[str, npt.NDArray[np.bool_]] = {name: np.isfinite(x) for name, x in sv.items()}
    finite["h1"] = np.asarray(np.isfinite(h1).all(axis=-1))
    finite["split"] = np.asarray(np.isfinite(splits).all(axis=-1))
    domain = {"nonfinite": ~np.logical_and.reduce(list(finite.values()))}
    r, k, v0, w0, t1, fs = (sv[n] for n in ("r", "k", "v0", "omega0", "t1", "f_s"))
    with np.errstate(invalid="ignore"):
        domain |= {
            "r": ~(r > 0), "k": ~(k > 0), "v0": ~(v0 > 0), "omega0": ~(w0 >= 0),
            "t1": ~(t1 >= 0), "f_s": ~(fs > 0),
            "split": ~(np.diff(seg_start, axis=-1) > 0).all(axis=-1),
        }
    return domain, finite


def _check_finite(sol: Solution) -> None:
    """Guard: a valid parameter set must never produce a non-finite result."""
    all_valid = bool(sol.valid.all())
    for name in _RESULTS:
        x = getattr(sol, name)
        ok = np.isfinite(x) if all_valid else np.isfinite(x) | ~sol.valid
        if not ok.all():
            raise ModelError(f"internal error: non-finite {name} for a valid parameter set")
