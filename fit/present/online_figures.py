"""A figure of the streaming estimator's run over a test (matplotlib, Agg; nothing on screen):
how the predicted rest distance and number of rolls converge, with their 1-σ bands, against
the measured values, the phases it declared shaded. Paper units (ft, rolls, deg/s)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from fit.model import Phase
from fit.model.units import m_to_ft, rad_to_deg, rad_to_rolls
from fit.online import Estimate
from fit.present.figures import PHASE_COLOURS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

def _phase_spans(t: np.ndarray, phases: Sequence[Phase]) -> list[tuple[Phase, float, float]]:
    """(phase, start, end) of each run of one declared phase."""
    spans: list[tuple[Phase, float, float]] = []
    start = 0
    for i in range(1, len(phases) + 1):
        if i == len(phases) or phases[i] != phases[start]:
            spans.append((phases[start], float(t[start]), float(t[min(i, len(t) - 1)])))
            start = i
    return spans


BAND = "#6a3d9a"
"""The predictions and their bands: a colour no phase shading has."""


def _shade(ax: Axes, spans: list[tuple[Phase, float, float]], label: bool,
           height: float = 1.0) -> None:
    """The declared phases as spans, the axes' full height or a strip at its foot."""
    for phase, a, b in spans:
        colour = PHASE_COLOURS.get(phase)  # none before roll initiation
        if colour is not None and b > a:
            ax.axvspan(a, b, ymin=0.0, ymax=height, color=colour, lw=0, zorder=0,
                       label=phase.name.lower() if label else None)


def estimates_figure(estimates: Sequence[Estimate], *, measured_df_m: float | None = None,
                     measured_thetaf_rad: float | None = None, title: str = "") -> Figure:
    """Three panels against time from roll initiation (the estimator's, else the first
    estimate's time): the roll rate it tracked (deg/s); the predicted rest distance (ft) and
    total roll angle (rolls), each with its 1-σ band and the measured value where given. The
    phases it declared are shaded behind the roll rate, and as a strip under the predictions
    (whose bands are in a colour of their own). Estimates before roll initiation have no
    prediction (NaN) and are left out of the prediction panels.

    Raises:
        ValueError: no estimates.
    """
    from matplotlib.figure import Figure

    if not estimates:
        raise ValueError("estimates_figure: no estimates to plot")
    trip = next((e.trip_s for e in reversed(estimates) if e.trip_s is not None),
                estimates[0].t_s)
    t = np.array([e.t_s for e in estimates]) - trip
    spans = _phase_spans(t, [e.phase for e in estimates])
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(t, rad_to_deg(np.array([e.roll_rate_rad_s for e in estimates])), color="C3",
                 lw=0.8)
    axes[0].set_ylabel("roll rate tracked (deg/s)")
    panels = ((axes[1], [e.df_m for e in estimates], [e.df_sd_m for e in estimates], m_to_ft,
               measured_df_m, "rest distance df (ft)"),
              (axes[2], [e.thetaf_rad for e in estimates], [e.thetaf_sd_rad for e in estimates],
               rad_to_rolls, measured_thetaf_rad, "total roll θf (rolls)"))
    for ax, means, sds, convert, measured, ylabel in panels:
        mean, sd = np.array(means), np.array(sds)
        shown = np.isfinite(mean) & np.isfinite(sd)
        ax.fill_between(t[shown], convert(mean[shown] - sd[shown]),
                        convert(mean[shown] + sd[shown]), color=BAND, alpha=0.22, lw=0,
                        label="1-σ band")
        ax.plot(t[shown], convert(mean[shown]), color=BAND, lw=1.0, label="predicted")
        if measured is not None:
            ax.axhline(float(convert(measured)), color="k", ls="--", lw=0.9, label="measured")
        ax.set_ylabel(ylabel)
    axes[2].set_xlabel("time from roll initiation (s)")
    for i, ax in enumerate(axes):
        _shade(ax, spans, label=i == 0, height=1.0 if i == 0 else 0.04)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize="small", ncol=5)
    axes[1].legend(loc="upper right", fontsize="small")
    if title:
        fig.suptitle(title)
    return fig
