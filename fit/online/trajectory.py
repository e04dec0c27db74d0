"""The model's motion of every particle at one time: vectorised over the particles.

`fit.model.history` evaluates many times for many sets; the estimator needs one time for
every particle at each update, which this does in a few array operations from the closed
form (`fit.model.solve`), one sliding segment.
"""

from __future__ import annotations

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
    a2: FloatArray
    alpha2: FloatArray
    d1: FloatArray
    d2: FloatArray
    df: FloatArray
    th1: FloatArray
    th2: FloatArray
    thf: FloatArray
    w2: FloatArray
    v2: FloatArray

    @classmethod
    def of(cls, sol: Solution) -> Trajectories:
        """From a solution of shape (N,), every set valid, one sliding segment."""
        return cls(
            t1=sol.t1_s, t2=sol.t2_s, tf=sol.tf_s, v0=sol.v0_m_s, w0=sol.omega0_rad_s,
            th0=sol.theta0_rad, a1=sol.a1_m_s2, alpha1=sol.alpha1_rad_s2[..., 0],
            a2=sol.a2_m_s2, alpha2=sol.alpha2_rad_s2, d1=sol.d1_m, d2=sol.d2_m, df=sol.df_m,
            th1=sol.theta1_rad, th2=sol.theta2_rad, thf=sol.thetaf_rad, w2=sol.omega2_rad_s,
            v2=sol.v2_m_s)

    def at(self, t_s: float) -> State:
        """Each particle's state at ``t_s`` from roll initiation (≥ 0)."""
        air = t_s < self.t1
        slide = ~air & (t_s < self.t2)
        rest = t_s >= self.tf
        s = np.where(air, t_s, np.where(slide, t_s - self.t1, t_s - self.t2))
        s = np.where(rest, 0.0, s)
        w_base = np.where(air | slide, self.w0, self.w2)
        alpha = np.where(air, 0.0, np.where(slide, self.alpha1, self.alpha2))
        th_base = np.where(air, self.th0, np.where(slide, self.th1, self.th2))
        v_base = np.where(air | slide, self.v0, self.v2)
        acc = np.where(air, 0.0, np.where(slide, self.a1, self.a2))
        d_base = np.where(air, 0.0, np.where(slide, self.d1, self.d2))
        half = 0.5 * s * s
        omega = np.where(rest, 0.0, w_base + alpha * s)
        theta = np.where(rest, self.thf, th_base + w_base * s + alpha * half)
        v = np.where(rest, 0.0, v_base + acc * s)
        d = np.where(rest, self.df, d_base + v_base * s + acc * half)
        phase = np.full(self.t1.shape, ROLLING, dtype=np.int8)
        phase[air] = AIRBORNE
        phase[slide] = SLIDING
        phase[rest] = REST
        return State(theta, omega, d, v, np.where(rest, 0.0, alpha), phase)
