"""The "true" motion of a synthetic test: the model with a test's Table 3 numbers, plus what
real rollovers show on top of it.

The averaged motion follows the pseudo-cylindrical model (`fit.model`) with the test's printed
inputs and fitted parameters (S0 with its two-part sliding phase). On top of it:

- a tripping phase before roll initiation: the roll rate rises from 0 (level vehicle) to ω0
  over 2·θ0/ω0 s, so that the roll angle is θ0 at t = 0; the speed is v0;
- a ground impact about every half roll: a short burst in the roll rate (a derivative of a
  Gaussian, so it changes the roll angle only during the burst, not after), airborne stretches
  between;
- the roll rate's corner at the peak rounded (a 0.12 s moving average near t2): it
  plateaus near its peak.

Everything is SI, on a fine time grid (`FINE_HZ`), times from roll initiation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.integrate import cumulative_trapezoid
from scipy.ndimage import uniform_filter1d

from fit.model import Solution, history

FloatArray = npt.NDArray[np.float64]

FINE_HZ = 10_000.0
"""Sample rate of the true motion, Hz."""
PRE_TRIP_S = 3.0
"""Time before roll initiation the data start (the vehicle level, at v0), s."""
POST_REST_S = 1.5
"""Time after rest the data go on, s."""
BURST_WIDTH_S = 0.025
SMOOTH_S = 0.12


@dataclass(frozen=True)
class Motion:
    """The true motion on the fine grid (SI; t from roll initiation)."""

    t_s: FloatArray
    v_m_s: FloatArray
    d_m: FloatArray
    omega_rad_s: FloatArray
    theta_rad: FloatArray
    model_omega_rad_s: FloatArray
    model_theta_rad: FloatArray
    tf_s: float
    impacts_s: FloatArray


def true_motion(sol: Solution, rng: np.random.Generator, burst_fraction: float = 0.10
                ) -> Motion:
    """The motion of one test from its model solution (a single parameter set).

    ``burst_fraction``: the mean size of an impact burst relative to the roll rate.
    """
    tf = float(sol.tf_s)
    w0, th0 = float(sol.omega0_rad_s), float(sol.theta0_rad)
    t = np.arange(-PRE_TRIP_S, tf + POST_REST_S, 1.0 / FINE_HZ)
    h = history(sol, np.maximum(t, 0.0))
    v = np.where(t < 0, float(sol.v0_m_s), h.v_m_s)
    d = np.where(t < 0, float(sol.v0_m_s) * t, h.d_m)

    # tripping: ω rises linearly from 0 to ω0 over 2·θ0/ω0 before t = 0
    t_trip = 2.0 * th0 / w0 if w0 > 0 else 0.0
    if t_trip > PRE_TRIP_S - 0.5:
        raise ValueError(f"tripping phase of {t_trip:.2f} s does not fit in the "
                         f"{PRE_TRIP_S} s before roll initiation")
    ramp = np.clip((t + t_trip) / t_trip, 0.0, 1.0) if t_trip > 0 else (t >= 0).astype(float)
    model_omega = np.where(t < 0, w0 * ramp, h.omega_rad_s)

    # the roll angle from the level start: θ0 at t = 0 (the tripping ramp's area)
    model_theta = cumulative_trapezoid(model_omega, t, initial=0)
    # impacts about every half roll after first contact
    half_rolls = np.arange(np.ceil(model_theta[t >= float(sol.t1_s)][0] / np.pi),
                           np.floor(model_theta[-1] / np.pi) + 1) * np.pi
    crossings = np.interp(half_rolls, model_theta, t)
    impacts = crossings[(crossings > float(sol.t1_s)) & (crossings < tf - 0.1)]
    impacts = impacts + rng.normal(0.0, 0.03, impacts.size)
    bursts = np.zeros_like(t)
    for ti in impacts:
        size = burst_fraction * rng.uniform(0.5, 1.5) * np.interp(ti, t, model_omega)
        x = (t - ti) / BURST_WIDTH_S
        # derivative of a Gaussian: zero net effect on the roll angle after the burst
        bursts += size * rng.choice([-1.0, 1.0]) * (-x * np.exp(0.5 - 0.5 * x * x))
    # a plateau near the peak: the corner at t2 rounded by a moving average, blended in only
    # around t2 (the other corners, at trip and first contact, stay as the model has them)
    window = int(SMOOTH_S * FINE_HZ)
    near_peak = np.exp(-0.5 * ((t - float(sol.t2_s)) / SMOOTH_S) ** 2)
    rounded = uniform_filter1d(model_omega, window, mode="nearest")
    omega = model_omega + near_peak * (rounded - model_omega) + bursts
    omega = np.where(t >= tf + SMOOTH_S, 0.0, omega)
    theta = cumulative_trapezoid(omega, t, initial=0)  # level at the start of the data
    return Motion(t_s=t, v_m_s=v, d_m=d, omega_rad_s=omega, theta_rad=theta,
                  model_omega_rad_s=model_omega, model_theta_rad=model_theta, tf_s=tf,
                  impacts_s=np.asarray(impacts, dtype=np.float64))
