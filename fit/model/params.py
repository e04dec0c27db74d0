"""The model's parameters (`RolloverParams`), its closed-form results (`Solution`), the
phases, and selecting parameter sets (`flatten`, `take`, `take_solution`); SI units.

Every field may be a float or a numpy array; arrays broadcast against each other, so one
call solves many parameter sets at once. A sliding phase of N segments is given by
``h1_m`` with a trailing axis of length N and ``split_s`` with a trailing axis of N − 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from enum import IntEnum
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from fit.errors import ModelError
from fit.model.units import G_STANDARD_M_S2
from fit.model.vehicle import Vehicle

FloatArray = npt.NDArray[np.float64]
ArrayLike = float | npt.ArrayLike


class Phase(IntEnum):
    """Phase of a rollover at a given time."""

    PRE_TRIP = 0
    AIRBORNE = 1
    SLIDING = 2
    ROLLING = 3
    REST = 4


def as_float(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def sliding_roll_acceleration(g: float, r: FloatArray, k: FloatArray, f_s: FloatArray,
                              h1: FloatArray) -> FloatArray:
    """Roll acceleration while sliding ``α1 = g/k²·(f_s·r − h1)``, rad/s²; ``h1`` (m) has a
    trailing segment axis, r, k (m) and f_s the parameter shape."""
    alpha1: FloatArray = g / k[..., np.newaxis] ** 2 * (
        f_s[..., np.newaxis] * r[..., np.newaxis] - h1)
    return alpha1


def rolling_friction(r: FloatArray, k: FloatArray, h2: FloatArray) -> FloatArray:
    """Friction coefficient rolling needs ``f2 = r·h2/(r² + k²)`` (r, k, h2 in m)."""
    f2: FloatArray = r * h2 / (r**2 + k**2)
    return f2


def sliding_lengths(segment_start_s: FloatArray, t2_s: FloatArray) -> FloatArray:
    """Time spent sliding in each segment (trailing axis N), s, given the segment starts and
    the end of sliding t2 (s)."""
    ends = np.concatenate([segment_start_s[..., 1:], t2_s[..., np.newaxis]], axis=-1)
    lengths: FloatArray = np.clip(np.minimum(ends, t2_s[..., np.newaxis]) - segment_start_s,
                                  0.0, None)
    return lengths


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
        split = as_float(self.split_s)
        return 1 + (split.shape[-1] if split.ndim else 1)

    def h1_segments_m(self) -> FloatArray:
        """h1 with a trailing segment axis of length N, m."""
        h1 = as_float(self.h1_m)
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
        split = as_float(self.split_s)
        return split if split.ndim else split[np.newaxis]


@dataclass(frozen=True)
class Solution:
    """Closed-form results of the model; every array has the parameter shape unless noted.

    Times in s from roll initiation, distances in m from the trip point, speeds in m/s, angles
    in rad (total, including θ0), accelerations in m/s² and rad/s².

    ``valid`` is False (and every result NaN) for parameter sets outside the model, with the
    reason in ``failure`` (`fit.errors.Condition` codes); only with ``solve(invalid="mask")``.

    The fields are what the closed form solves for; the results that are an input or one
    formula of the inputs (v0, ω0, θ0, t1, d1, θ1, the accelerations, f2, a_overall, the
    segments) are computed when first read, so a Monte Carlo solve that reads only tf, df and
    θf writes only what it needs.
    """

    params: RolloverParams
    t2_s: FloatArray
    tf_s: FloatArray
    v2_m_s: FloatArray
    omega2_rad_s: FloatArray
    d2_m: FloatArray
    df_m: FloatArray
    theta2_rad: FloatArray
    thetaf_rad: FloatArray
    end_segment: npt.NDArray[np.intp]
    """Index of the sliding segment in which sliding ends."""
    g_m_s2: float
    valid: npt.NDArray[np.bool_] = field(repr=False)
    failure: npt.NDArray[np.int8] = field(repr=False)

    def _input(self, x: ArrayLike) -> FloatArray:
        """An input broadcast to the parameter shape (a read-only view)."""
        return np.broadcast_to(as_float(x), self.shape)

    def _masked(self, x: FloatArray) -> FloatArray:
        """``x`` as an array of its own, NaN for the invalid sets (``x`` may have a trailing
        segment axis)."""
        valid = self.valid if x.ndim == self.valid.ndim else self.valid[..., np.newaxis]
        out: FloatArray = np.where(valid, x, np.nan)
        return out

    @cached_property
    def r_m(self) -> FloatArray:
        """Effective radius, m (not masked: the vehicle's, for every set)."""
        return np.array(self._input(self.params.r_m))

    @cached_property
    def t1_s(self) -> FloatArray:
        """First ground contact, s."""
        return self._masked(self._input(self.params.t1_s))

    @cached_property
    def v0_m_s(self) -> FloatArray:
        """CG speed at roll initiation, m/s."""
        return self._masked(self._input(self.params.v0_m_s))

    @cached_property
    def omega0_rad_s(self) -> FloatArray:
        """Roll rate at roll initiation, rad/s."""
        return self._masked(self._input(self.params.omega0_rad_s))

    @cached_property
    def theta0_rad(self) -> FloatArray:
        """Roll angle at roll initiation, rad."""
        return self._masked(self._input(self.params.theta0_rad))

    @cached_property
    def d1_m(self) -> FloatArray:
        """Distance at first contact ``v0·t1``, m."""
        return self.v0_m_s * self.t1_s

    @cached_property
    def theta1_rad(self) -> FloatArray:
        """Roll angle at first contact ``θ0 + ω0·t1``, rad."""
        return self.theta0_rad + self.omega0_rad_s * self.t1_s

    @cached_property
    def a1_m_s2(self) -> FloatArray:
        """Sliding deceleration ``−f_s·g``, m/s²."""
        return self._masked(-self._input(self.params.f_s) * self.g_m_s2)

    @cached_property
    def alpha1_rad_s2(self) -> FloatArray:
        """Roll acceleration of each sliding segment ``g/k²·(f_s·r − h1)``, rad/s² (trailing
        axis N)."""
        p = self.params
        return self._masked(sliding_roll_acceleration(
            self.g_m_s2, self._input(p.r_m), self._input(p.k_m), self._input(p.f_s),
            p.h1_segments_m()))

    @cached_property
    def f2(self) -> FloatArray:
        """Friction coefficient the rolling phase needs ``r·h2/(r² + k²)`` (dimensionless)."""
        p = self.params
        return self._masked(rolling_friction(self._input(p.r_m), self._input(p.k_m),
                                             self._input(p.h2_m)))

    @cached_property
    def a2_m_s2(self) -> FloatArray:
        """Rolling deceleration ``−f2·g``, m/s²."""
        return -self.f2 * self.g_m_s2

    @cached_property
    def alpha2_rad_s2(self) -> FloatArray:
        """Rolling roll acceleration ``a2/r``, rad/s²."""
        return self.a2_m_s2 / self.r_m

    @cached_property
    def a_overall_m_s2(self) -> FloatArray:
        """Slide-to-stop equivalent deceleration ``−v0²/(2·df)``, m/s²."""
        return -(self.v0_m_s**2) / (2.0 * self.df_m)

    @cached_property
    def segment_start_s(self) -> FloatArray:
        """Start time of each sliding segment, s (trailing axis N: t1, then the splits)."""
        splits = self.params.split_times_s()
        starts = np.concatenate([self._input(self.params.t1_s)[..., np.newaxis],
                                 np.broadcast_to(splits, (*self.shape, splits.shape[-1]))],
                                axis=-1)
        return self._masked(starts)

    @cached_property
    def segment_sliding_s(self) -> FloatArray:
        """Time spent sliding in each segment, s (trailing axis N); 0 for a segment after
        t2."""
        return sliding_lengths(self.segment_start_s, self.t2_s)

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


def flatten(params: RolloverParams, shape: tuple[int, ...]) -> RolloverParams:
    """Every field broadcast to ``shape`` (plus the segment axis) and flattened to 1-D."""
    n = int(np.prod(shape))
    segs = params.n_segments

    def flat(x: object, trailing: int) -> FloatArray:
        arr = np.asarray(x, dtype=np.float64)
        full = np.broadcast_to(arr, (*shape, *arr.shape[arr.ndim - trailing:]) if trailing
                               else shape)
        return np.ascontiguousarray(full).reshape(n, *full.shape[len(shape):])

    return RolloverParams(
        r_m=flat(params.r_m, 0), k_m=flat(params.k_m, 0), v0_m_s=flat(params.v0_m_s, 0),
        omega0_rad_s=flat(params.omega0_rad_s, 0), theta0_rad=flat(params.theta0_rad, 0),
        t1_s=flat(params.t1_s, 0), f_s=flat(params.f_s, 0),
        h1_m=flat(params.h1_m, 1 if segs > 1 else 0), h2_m=flat(params.h2_m, 0),
        split_s=None if params.split_s is None else flat(params.split_s, 1),
        g_m_s2=params.g_m_s2)


def take(params: RolloverParams, idx: npt.NDArray[np.intp]) -> RolloverParams:
    """The sets at ``idx`` of flattened parameters (see `flatten`)."""
    def pick(x: object) -> FloatArray:
        return np.asarray(x, dtype=np.float64)[idx]

    return RolloverParams(
        r_m=pick(params.r_m), k_m=pick(params.k_m), v0_m_s=pick(params.v0_m_s),
        omega0_rad_s=pick(params.omega0_rad_s), theta0_rad=pick(params.theta0_rad),
        t1_s=pick(params.t1_s), f_s=pick(params.f_s), h1_m=pick(params.h1_m),
        h2_m=pick(params.h2_m),
        split_s=None if params.split_s is None else pick(params.split_s),
        g_m_s2=params.g_m_s2)


def take_solution(sol: Solution, idx: npt.NDArray[np.intp]) -> Solution:
    """The sets at ``idx`` of a solution of 1-D parameter shape, with their parameters: what
    ``solve(take(flatten(params, sol.shape), idx))`` gives, without solving again."""
    arrays: dict[str, Any] = {f.name: np.asarray(getattr(sol, f.name))[idx] for f in fields(sol)
                              if f.name not in ("params", "g_m_s2")}
    return replace(sol, params=take(flatten(sol.params, sol.shape), idx), **arrays)
