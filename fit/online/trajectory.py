"""The model's motion of every particle at one time: vectorised over the particles.

`fit.model.history` evaluates many times for many sets; the estimator needs one time for
every particle at each update, which this does in a few array operations from the closed
form (`fit.model.solve`), one sliding segment.

The rolling phase has one more parameter than the paper's, its shape q: the roll rate falls
from ω2 at t2 to 0 at the model's rest tf as ω2·(1 − τ/T)^q (τ = t − t2, T = tf − t2, the
paper's rolling time). q = 1 is the paper's constant deceleration α2 = −ω2/T; q < 1 a
deceleration that grows as the roll slows (q = ½: the kinetic energy falls linearly in
time), as a body that must lift its CG over each corner does; so the roll to rest is
ω2·T/(q + 1) (the paper's ω2²/(2·|α2|) at q = 1). The CG goes r per radian, as in the
paper (d − d2 = r·(θ − θ2), v = ω·r).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.model import Phase, Solution

FloatArray = npt.NDArray[np.float64]
AIRBORNE, SLIDING, ROLLING, REST = (int(p) for p in (Phase.AIRBORNE, Phase.SLIDING,
                                                      Phase.ROLLING, Phase.REST))
"""The phases as plain ints, as `State.phase` holds them (comparing an array with an IntEnum
member is slow)."""


@dataclass(frozen=True)
class State:
    """The model's state of each particle at one time (SI, roll direction +), and its roll
    acceleration then."""

    theta_rad: FloatArray
    omega_rad_s: FloatArray
    d_m: FloatArray
    v_m_s: FloatArray
    alpha_rad_s2: FloatArray
    phase: npt.NDArray[np.int8]


@dataclass(frozen=True)
class Trajectories:
    """The closed form of each particle's parameter set (times from roll initiation, s)."""

    t1: FloatArray
    t2: FloatArray
    tf: FloatArray
    v0: FloatArray
    w0: FloatArray
    th0: FloatArray
    a1: FloatArray
    alpha1: FloatArray
    d1: FloatArray
    d2: FloatArray
    df: FloatArray
    th1: FloatArray
    th2: FloatArray
    thf: FloatArray
    w2: FloatArray
    v2: FloatArray
    q: FloatArray
    """The rolling phase's shape (module docstring)."""
    span: FloatArray
    """The rolling time T = tf − t2, s."""
    per_rad: FloatArray
    """The distance per radian rolled, v2/ω2 (r), m."""

    @classmethod
    def of(cls, sol: Solution, q: FloatArray | None = None) -> Trajectories:
        """From a solution of shape (N,), every set valid, one sliding segment, and the
        rolling phase's shapes ``q`` (None: 1, the paper's)."""
        shape = np.ones_like(sol.tf_s) if q is None else np.asarray(q, dtype=float)
        span = sol.tf_s - sol.t2_s
        roll = sol.omega2_rad_s * span / (shape + 1)  # to rest, rad
        per_rad = sol.v2_m_s / np.maximum(sol.omega2_rad_s, 1e-12)
        return cls(
            t1=sol.t1_s, t2=sol.t2_s, tf=sol.tf_s, v0=sol.v0_m_s, w0=sol.omega0_rad_s,
            th0=sol.theta0_rad, a1=sol.a1_m_s2, alpha1=sol.alpha1_rad_s2[..., 0],
            d1=sol.d1_m, d2=sol.d2_m, df=sol.d2_m + per_rad * roll, th1=sol.theta1_rad,
            th2=sol.theta2_rad, thf=sol.theta2_rad + roll, w2=sol.omega2_rad_s, v2=sol.v2_m_s,
            q=shape, span=span, per_rad=per_rad)

    def at(self, t_s: float) -> State:
        """Each particle's state at ``t_s`` from roll initiation (≥ 0)."""
        air = t_s < self.t1
        slide = ~air & (t_s < self.t2)
        rest = t_s >= self.tf
        # airborne and sliding (constant accelerations) for every particle, then the rolling
        # and resting ones overwritten
        s = np.where(air, t_s, t_s - self.t1)
        alpha = np.where(air, 0.0, self.alpha1)
        acc = np.where(air, 0.0, self.a1)
        th_base = np.where(air, self.th0, self.th1)
        d_base = np.where(air, 0.0, self.d1)
        half = 0.5 * s * s
        omega = self.w0 + alpha * s
        theta = th_base + self.w0 * s + alpha * half
        v = self.v0 + acc * s
        d = d_base + self.v0 * s + acc * half
        roll = np.flatnonzero(~(air | slide | rest))
        if roll.size:  # ω2·u^q, u = 1 − τ/T (module docstring)
            q, w2, span, per_rad = self.q[roll], self.w2[roll], self.span[roll], self.per_rad[roll]
            u = np.clip(1.0 - (t_s - self.t2[roll]) / span, 1e-9, 1.0)
            log_u = np.log(u)
            uq = np.exp(q * log_u)
            gone = w2 * span / (q + 1) * (1.0 - uq * u)
            omega[roll] = w2 * uq
            # the deceleration, held finite in the last 1 % of the rolling time (q < 1)
            alpha[roll] = -q * w2 / span * np.exp((q - 1) * np.maximum(log_u, math.log(0.01)))
            theta[roll] = self.th2[roll] + gone
            v[roll] = per_rad * omega[roll]
            d[roll] = self.d2[roll] + per_rad * gone
        if rest.any():
            omega[rest] = alpha[rest] = v[rest] = 0.0
            theta[rest] = self.thf[rest]
            d[rest] = self.df[rest]
        phase = np.full(self.t1.shape, ROLLING, dtype=np.int8)
        phase[air] = AIRBORNE
        phase[slide] = SLIDING
        phase[rest] = REST
        return State(theta, omega, d, v, alpha, phase)
