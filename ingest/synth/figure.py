"""One figure per synthetic test: the record's channels over the model curves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fit.model import Solution, history
from fit.model.units import m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.present.figures import phase_legend, save_png, shade_phases
from ingest.record import Channel, TestRecord
from ingest.synth.motion import Motion


def _plot(ax: object, ch: Channel, t_trip: float, convert: object, marker: str) -> None:
    from matplotlib.axes import Axes

    assert isinstance(ax, Axes) and callable(convert)
    t = ch.t_s - t_trip
    good = ch.usable
    ax.plot(t[good], convert(ch.values[good]), marker, ms=2.5, lw=0.6, color="C0",
            label="record (usable)")
    if (~good).any():
        ax.plot(t[~good], convert(ch.values[~good]), "x", ms=3, color="C3",
                label="record (flagged, not used)")


def test_figure(record: TestRecord, sol: Solution, motion: Motion, t_trip: float,
                path: Path) -> None:
    """Roll rate, roll angle, distance and speed: data (usable and flagged) over the model
    with the test's Table 3 numbers; phases shaded. Saved as PNG (atomically)."""
    t = np.linspace(-2.0, float(sol.tf_s) + 1.0, 1500)
    h = history(sol, np.maximum(t, 0.0))
    fig = Figure(figsize=(9.0, 9.5), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    model = dict(color="k", lw=1.2, label="model, Table 3 parameters")
    axes[0].plot(motion.t_s, rad_to_deg(motion.model_omega_rad_s), **model)
    axes[0].set_ylabel("roll rate (deg/s)")
    axes[1].plot(motion.t_s, rad_to_rolls(motion.model_theta_rad), **model)
    axes[1].set_ylabel("roll angle (rolls)")
    axes[2].plot(t, m_to_ft(np.where(t < 0, float(sol.v0_m_s) * t, h.d_m)), **model)
    axes[2].set_ylabel("distance from trip (ft)")
    axes[3].plot(t, m_s_to_mph(np.where(t < 0, float(sol.v0_m_s), h.v_m_s)), **model)
    axes[3].set_ylabel("speed (mph)")
    axes[3].set_xlabel("time from roll initiation (s)")
    if record.roll_rate is not None:
        _plot(axes[0], record.roll_rate, t_trip, rad_to_deg, "-")
    if record.roll_angle is not None:
        _plot(axes[1], record.roll_angle, t_trip, rad_to_rolls, "o")
    if record.distance is not None:
        _plot(axes[2], record.distance, t_trip, m_to_ft, "o")
    if record.gps_speed is not None:
        _plot(axes[3], record.gps_speed, t_trip, m_s_to_mph, ".")
    for ax in axes:
        shade_phases(ax, sol)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize="x-small")
    phase_legend(fig)
    axes[0].set_xlim(t[0], t[-1])
    # flagged garbage would hide the rest: keep the scale of the model
    top = rad_to_deg(float(np.max(motion.model_omega_rad_s)))
    axes[0].set_ylim(-0.25 * top, 1.35 * top)
    vmax = m_s_to_mph(float(sol.v0_m_s))
    axes[3].set_ylim(-0.1 * vmax, 1.6 * vmax)
    fig.suptitle(f"Test {record.test_id}: SYNTHETIC data reconstructed from Table 3 "
                 "(not measured)", fontsize=11)
    save_png(fig, path)
