"""A tornado chart of what drives a trip-speed estimate (matplotlib, Agg; nothing on screen):
the median trip speed with each unknown in its lowest and highest tenth of the prior, mph."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from fit.inference.speed import Evidence, SpeedEstimate
from fit.model.units import m_s_to_mph, m_to_ft, rad_to_rolls
from fit.present.speed_report import spread

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _evidence_text(ev: Evidence, surface: str) -> str:
    """The evidence in the paper's units, for the figure's subtitle."""
    parts = [f"rest distance {m_to_ft(ev.distance_m):.0f} ft"]
    if ev.thetaf_rad is not None:
        parts.append(f"{rad_to_rolls(ev.thetaf_rad):.2f} rolls")
    parts += [f"r {m_to_ft(ev.r_m):.2f} ft", f"k {m_to_ft(ev.k_m):.2f} ft", surface]
    return ", ".join(parts)


def tornado_figure(est: SpeedEstimate, evidence: Evidence | None = None,
                   surface: str = "") -> Figure:
    """The sensitivities of `est` as horizontal bars about its median, largest on top: for
    each unknown the median with it in its lowest tenth of the prior and, beside it, in its
    highest; where too few draws in a tenth reproduce the evidence (fewer than 10
    effective), no bar, and the reason on the chart. The title gives the posterior median
    and 90 % interval and the slide-to-stop answer; the subtitle the evidence."""
    from matplotlib.figure import Figure

    items = sorted(est.sensitivity.items(), key=spread)
    fig = Figure(figsize=(7.5, 4.4), layout="constrained")
    ax = fig.subplots()
    med = m_s_to_mph(est.median_m_s)
    labelled: set[str] = set()
    missing: list[str] = []
    for i, (name, pair) in enumerate(items):
        for value, colour, label, dy in zip(
                pair, ("C0", "C3"), ("lowest tenth of the prior", "highest tenth"),
                (-0.2, 0.2), strict=True):
            if not math.isfinite(value):
                missing.append(f"{name} in its {label.split(' of')[0]}")
                continue
            ax.barh(i + dy, m_s_to_mph(value) - med, height=0.38, color=colour,
                    label=None if label in labelled else label)
            labelled.add(label)
    ax.set_yticks(range(len(items)), [n for n, _ in items])
    ax.axvline(0, color="k", lw=0.8)
    xlabel = f"change of the median trip speed from {med:.1f} mph (mph)"
    if missing:
        xlabel += ("\nno bar: too few prior draws reproduce the evidence with "
                   + ", ".join(missing))
    ax.set_xlabel(xlabel)
    ax.legend(fontsize="small", loc="lower left")
    lo, hi = (m_s_to_mph(x) for x in est.interval_m_s)
    s_med = m_s_to_mph(est.slide_to_stop_median_m_s)
    title = (f"trip speed {med:.1f} mph (90 % {lo:.1f}–{hi:.1f}); slide-to-stop {s_med:.1f} "
             "mph: what drives it")
    if evidence is not None:
        title += "\n" + _evidence_text(evidence, surface)
    ax.set_title(title, fontsize=10)
    return fig
