"""Time histories of the model (`history`): v(t), d(t), ω(t), θ(t) and the phase, vectorised;
SI units, t = 0 at roll initiation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.errors import ModelError
from fit.model.params import ArrayLike, FloatArray, Phase, Solution, as_float
from fit.model.solve import ramp, ramp_integral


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
    t = as_float(t_s)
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
    v = v0 + a1 * ramp(tc, t1, slide) + a2 * ramp(tc, t2, roll)
    d = v0 * tc + a1 * ramp_integral(tc, t1, slide) + a2 * ramp_integral(tc, t2, roll)

    # Rotation: ω0 until t1, α1 of each sliding segment until t2, α2 until tf.
    omega = w0 + alpha2 * ramp(tc, t2, roll)
    theta = p(sol.theta0_rad) + w0 * tc + alpha2 * ramp_integral(tc, t2, roll)
    for i in range(sol.segment_start_s.shape[-1]):
        alpha = seg(sol.alpha1_rad_s2, i)
        start, length = seg(sol.segment_start_s, i), seg(sol.segment_sliding_s, i)
        omega = omega + alpha * ramp(tc, start, length)
        theta = theta + alpha * ramp_integral(tc, start, length)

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
