"""The fields of a ``rollover_msgs/msg/RolloverEstimate`` from an `fit.online.Estimate`: one
mapping for the node's rclpy messages and the rosbags messages ``rollover estimate`` writes;
the one line ``rollover estimate`` and ``rollover node --print`` show for each; and the
estimates file ``rollover estimate -o`` and ``rollover batch`` write. No rclpy here."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from fit.model import Phase
from fit.model.units import m_to_ft, rad_to_rolls
from fit.online import Estimate

if TYPE_CHECKING:
    from ingest.record import TestRecord


def estimate_fields(est: Estimate) -> dict[str, float | int | npt.NDArray[np.float64]]:
    """Every field but the header (SI; times on the input clock; NaN where unknown)."""

    def f(x: float | None) -> float:
        return float("nan") if x is None else float(x)

    return {
        "phase": int(est.phase),
        "phase_probability": np.asarray(est.phase_probability, dtype=np.float64),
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


def phase_line(t_rel_s: float, phase: int, df_m: float, df_sd_m: float, thf_rad: float,
               thf_sd_rad: float) -> str:
    """One line for an estimate: its time from roll initiation (s), its phase and the
    predictions with their SDs in the paper's units (ft, rolls), or "no prediction yet"."""
    said = (f"predicted df {m_to_ft(df_m):7.1f} ± {m_to_ft(df_sd_m):5.1f} ft, θf "
            f"{rad_to_rolls(thf_rad):5.2f} ± {rad_to_rolls(thf_sd_rad):4.2f} rolls"
            if math.isfinite(df_m) and math.isfinite(thf_rad) else "no prediction yet")
    label = Phase(phase).name.lower().replace("_", "-")
    return f"{t_rel_s:+8.3f} s  {label:<9} {said}"


def estimate_message(est: Any, store: Any, stamp_ns: int | None = None) -> Any:
    """A rollover_msgs/msg/RolloverEstimate from an `fit.online.Estimate`, stamped with
    ``stamp_ns`` (default: its time in ns)."""
    from ingest import ros_types as rt

    t_ns = round(est.t_s * 1e9) if stamp_ns is None else stamp_ns
    return store.types[rt.ESTIMATE](header=rt.header(t_ns, "base_link"),
                                    **estimate_fields(est))


def write_estimates(record: TestRecord, estimates: Sequence[Estimate], output: str | Path) -> None:
    """Write the estimates file: the record (every channel, its metadata) plus
    /rollover/estimate. Raises IngestError where it cannot be written."""
    from ingest import ros_types as rt
    from ingest.mcap_bulk import TopicMessages
    from ingest.mcap_record import clock_offset_ns, write_record

    store = rt.typestore()
    offset_ns = clock_offset_ns(record)
    t_ns = np.array([max(round(est.t_s * 1e9) + offset_ns, 0) for est in estimates],
                    dtype=np.int64)
    payloads = [bytes(store.serialize_cdr(estimate_message(est, store, int(t)), rt.ESTIMATE))
                for est, t in zip(estimates, t_ns.tolist(), strict=True)]
    block = np.frombuffer(b"".join(payloads), dtype=np.uint8).reshape(len(payloads), -1)
    write_record(record, output,
                 extra=[TopicMessages("/rollover/estimate", rt.ESTIMATE, t_ns, block)],
                 custom={"rollover.estimate": f"test {record.test_id}; synthetic "
                                              f"{record.synthetic}"})
