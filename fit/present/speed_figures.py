"""A tornado chart of what drives a trip-speed estimate (matplotlib, Agg; nothing on screen):
the median trip speed with each unknown in its lowest and highest tenth of the prior, mph."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from fit.inference.speed import SpeedEstimate
from fit.model.units import m_s_to_mph
from fit.present.speed_report import spread

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def tornado_figure(est: SpeedEstimate) -> Figure:
    """The sensitivities of `est` as horizontal bars about its median, largest on top."""
    from matplotlib.figure import Figure

    items = sorted(est.sensitivity.items(), key=spread)
    fig = Figure(figsize=(7.0, 3.8), layout="constrained")
    ax = fig.subplots()
    med = m_s_to_mph(est.median_m_s)
    for i, (_name, (a, b)) in enumerate(items):
        lo = m_s_to_mph(a) - med if math.isfinite(a) else 0.0
        hi = m_s_to_mph(b) - med if math.isfinite(b) else 0.0
        ax.barh(i, lo, color="C0", label="lowest tenth" if i == 0 else None)
        ax.barh(i, hi, color="C3", label="highest tenth" if i == 0 else None)
    ax.set_yticks(range(len(items)), [n for n, _ in items])
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel(f"change of the median trip speed from {med:.1f} mph (mph)")
    ax.legend(fontsize="small")
    ax.set_title("what drives the trip-speed estimate")
    return fig
