"""What the estimator publishes at each update (`Estimate`)."""

from __future__ import annotations

from dataclasses import dataclass

from fit.model import Phase


@dataclass(frozen=True)
class Estimate:
    """One update (SI; times on the input clock).

    ``df_m`` is the predicted rest distance from the trip point, ``thetaf_rad`` the predicted
    total roll angle, ``tf_s`` the predicted time of rest (each the particles' weighted median,
    `fit.online.predict`); ``*_sd`` their standard deviations (NaN before roll
    initiation). ``speed_m_s``, ``distance_m``, ``roll_rate_rad_s``,
    ``roll_angle_rad`` the filtered state now; ``f_s``, ``h1_m``, ``h2_m`` the parameters'
    posterior means; ``phase_probability`` P(pre-trip), P(airborne), P(sliding), P(rolling),
    P(rest).
    """

    t_s: float
    phase: Phase
    df_m: float
    df_sd_m: float
    thetaf_rad: float
    thetaf_sd_rad: float
    tf_s: float
    tf_sd_s: float
    speed_m_s: float
    distance_m: float
    roll_rate_rad_s: float
    roll_angle_rad: float
    f_s: float
    h1_m: float
    h2_m: float
    trip_s: float | None
    first_contact_s: float | None
    peak_s: float | None
    phase_probability: tuple[float, float, float, float, float] = (1.0, 0.0, 0.0, 0.0, 0.0)
