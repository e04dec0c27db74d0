"""The model's parameters (`RolloverParams`), its closed-form results (`Solution`), the
phases, and selecting parameter sets (`flatten`, `take`, `take_solution`); SI units.

Every field may be a float or a numpy array; arrays broadcast against each other, so one
call solves many parameter sets at once. A sliding phase of N segments is given by
``h1_m`` with a trailing axis of length N and ``split_s`` with a trailing axis of N − 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from enum import IntEnum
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
