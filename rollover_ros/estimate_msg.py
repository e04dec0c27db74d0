"""The fields of a ``rollover_msgs/msg/RolloverEstimate`` from an `fit.online.Estimate`: one
mapping for the node's rclpy messages and the rosbags messages ``rollover estimate`` writes.
No rclpy here."""

from __future__ import annotations

from fit.online import Estimate


def estimate_fields(est: Estimate) -> dict[str, float | int]:
    """Every field but the header (SI; times on the input clock; NaN where unknown)."""

    def f(x: float | None) -> float:
        return float("nan") if x is None else float(x)

    return {
        "phase": int(est.phase),
        "rest_distance_m": f(est.df_m), "rest_distance_sd_m": f(est.df_sd_m),
        "total_roll_angle_rad": f(est.thetaf_rad),
        "total_roll_angle_sd_rad": f(est.thetaf_sd_rad),
        "rest_time_s": f(est.tf_s), "rest_time_sd_s": f(est.tf_sd_s),
        "cg_speed_m_s": f(est.speed_m_s), "cg_distance_m": f(est.distance_m),
        "roll_rate_rad_s": f(est.roll_rate_rad_s), "roll_angle_rad": f(est.roll_angle_rad),
        "sliding_drag_coefficient": f(est.f_s), "h1_m": f(est.h1_m), "h2_m": f(est.h2_m),
        "roll_initiation_s": f(est.trip_s), "first_contact_s": f(est.first_contact_s),
        "peak_roll_rate_s": f(est.peak_s),
    }

