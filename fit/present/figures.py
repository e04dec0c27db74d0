"""Figures of the model (matplotlib, Agg backend; nothing is shown on screen).

Functions return a matplotlib Figure; the caller saves it (see `save_png`).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from fit.model import Phase, Solution, history
from fit.model.units import m_s_to_mph, rad_to_deg
from fit.present.atomic import atomic_output

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

PHASE_COLOURS = {Phase.AIRBORNE: "#dddddd", Phase.SLIDING: "#fde0c5", Phase.ROLLING: "#d6e9f8",
                 Phase.REST: "#e6f2e0"}


def shade_phases(ax: Axes, sol: Solution) -> None:
    """Shade the airborne, sliding and rolling phases of one solution (time from roll
    initiation, s) behind everything else; `phase_legend` names the colours."""
    bounds = [(Phase.AIRBORNE, 0.0, float(sol.t1_s)), (Phase.SLIDING, float(sol.t1_s),
              float(sol.t2_s)), (Phase.ROLLING, float(sol.t2_s), float(sol.tf_s))]
    for phase, start, end in bounds:
        if end > start:
            ax.axvspan(start, end, color=PHASE_COLOURS[phase], lw=0, zorder=0)


def phase_legend(fig: Figure, extra: Sequence[Artist] = ()) -> None:
    """A legend of the phase colours (and ``extra`` entries) under the figure's axes."""
    from matplotlib.patches import Patch

    keys: list[Artist] = [Patch(color=PHASE_COLOURS[p], label=p.name.lower())
                          for p in (Phase.AIRBORNE, Phase.SLIDING, Phase.ROLLING)]
    keys += list(extra)
    fig.legend(handles=keys, loc="outside lower center", ncols=len(keys), fontsize="small",
               frameon=False)


def model_figure(sol: Solution, title: str = "") -> Figure:
    """Speed, roll rate and sliding velocity v − ω·r vs time (paper units), phases shaded.

    Raises:
        ModelError: the solution is not a single valid parameter set.
    """
    from matplotlib.figure import Figure

    t = np.linspace(0.0, 1.05 * float(sol.tf_s), 2001)
    h = history(sol, t)
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(t, m_s_to_mph(h.v_m_s), color="C0")
    axes[0].set_ylabel("CG speed (mph)")
    axes[1].plot(t, rad_to_deg(h.omega_rad_s), color="C3")
    axes[1].set_ylabel("roll rate (deg/s)")
    axes[2].plot(t, m_s_to_mph(h.sliding_velocity_m_s), color="C2")
    axes[2].set_ylabel("v − ω·r (mph)")
    axes[2].set_xlabel("time from roll initiation (s)")
    for ax in axes:
        shade_phases(ax, sol)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    phase_legend(fig)
    if title:
        fig.suptitle(title)
    return fig


def save_png(fig: Figure, path: str | os.PathLike[str]) -> None:
    """Save a figure as PNG atomically (temporary file, then rename). Raises OSError."""
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
