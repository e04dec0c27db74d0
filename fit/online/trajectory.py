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
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from fit.model import Phase, Solution

FloatArray = npt.NDArray[np.float64]
LOG_1_PERCENT = math.log(0.01)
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
    roll: FloatArray
    """The roll from the peak to rest, ω2·T/(q + 1), rad."""
    decel_peak: FloatArray
    """−q·ω2/T: the roll acceleration at the peak, rad/s²."""
    roll_share: FloatArray
    """q/(q + 1): the roll to rest over ω²/D from a roll rate ω at deceleration D."""
    rolling_s: tuple[float, float] = field(init=False, repr=False, compare=False)
    """From the last particle's end of sliding to the first one's rest (s): every particle
    rolls then (no span where a time is NaN)."""

    def __post_init__(self) -> None:
        start = float(np.maximum(self.t1, self.t2).max(initial=-math.inf))  # NaN: no span
        object.__setattr__(self, "rolling_s", (start, float(self.tf.min(initial=math.inf))))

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
            q=shape, span=span, per_rad=per_rad, roll=roll,
            decel_peak=-shape * sol.omega2_rad_s / span, roll_share=shape / (shape + 1))

    def at(self, t_s: float) -> State:
        """Each particle's state at ``t_s`` from roll initiation (≥ 0)."""
        if self.rolling_s[0] <= t_s < self.rolling_s[1]:  # no other phase's values
            return State(*self._rolling(t_s), np.full(self.t1.shape, ROLLING, dtype=np.int8))
        air = t_s < self.t1
        slide = ~air & (t_s < self.t2)
        rest = t_s >= self.tf
        if rest.all():
            zero = np.zeros_like(self.t1)
            return State(self.thf.copy(), zero, self.df.copy(), zero.copy(), zero.copy(),
                         np.full(self.t1.shape, REST, dtype=np.int8))
        # every particle's rolling state (fresh arrays), the others' then put in their place
        theta, omega, d, v, alpha = self._rolling(t_s)
        pre = np.flatnonzero(air | slide)
        if pre.size:  # airborne, then sliding: constant accelerations
            up = air[pre]
            s = np.where(up, t_s, t_s - self.t1[pre])
            acc_roll = np.where(up, 0.0, self.alpha1[pre])
            acc = np.where(up, 0.0, self.a1[pre])
            w0, v0 = self.w0[pre], self.v0[pre]
            half = 0.5 * s * s
            omega[pre] = w0 + acc_roll * s
            theta[pre] = np.where(up, self.th0[pre], self.th1[pre]) + w0 * s + acc_roll * half
            v[pre] = v0 + acc * s
            d[pre] = np.where(up, 0.0, self.d1[pre]) + v0 * s + acc * half
            alpha[pre] = acc_roll
        omega[rest] = alpha[rest] = v[rest] = 0.0
        theta[rest] = self.thf[rest]
        d[rest] = self.df[rest]
        phase = np.full(self.t1.shape, ROLLING, dtype=np.int8)
        phase[air] = AIRBORNE
        phase[slide] = SLIDING
        phase[rest] = REST
        return State(theta, omega, d, v, alpha, phase)

    def _rolling(self, t_s: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                                            FloatArray]:
        """The rolling phase's θ, ω, d, v and α at ``t_s`` of every particle (u held in
        [1e−9, 1]: finite before and after its rolling): ω2·u^q, u = 1 − τ/T (module
        docstring)."""
        q, w2, span, per_rad = self.q, self.w2, self.span, self.per_rad
        u = np.minimum(np.maximum(1.0 - (t_s - self.t2) / span, 1e-9), 1.0)
        log_u = np.log(u)
        uq = np.exp(q * log_u)
        gone = self.roll * (1.0 - uq * u)
        omega = w2 * uq
        # the deceleration, held finite in the last 1 % of the rolling time (q < 1)
        alpha = self.decel_peak * np.exp((q - 1) * np.maximum(log_u, LOG_1_PERCENT))
        return self.th2 + gone, omega, self.d2 + per_rad * gone, per_rad * omega, alpha
