"""Figures of fits (matplotlib, PNG): per test as the paper's appendix figures and its
Figure 3; across tests its Figures 4, 5 and 6."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from fit.inference.fitter import Observations
from fit.inference.setup_fit import TestFit
from fit.inference.uncertainty import Intervals
from fit.model import history
from fit.model.paper import first_surface
from fit.model.units import G_STANDARD_M_S2, m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.present.figures import phase_legend, shade_phases

FloatArray = npt.NDArray[np.float64]

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from fit.table3.refit import FittedTest


def _data(ax: Axes, obs: Observations | None, kinds: tuple[str, ...], convert: object) -> None:
    if obs is None or obs.kind not in kinds:
        return
    assert callable(convert)
    style = "-" if obs.t_s.size > 200 else "o"
    ax.plot(obs.t_s, convert(obs.values), style, ms=3, lw=0.6, color="C0", label="data")


@dataclass(frozen=True)
class DataMarks:
    """More data drawn on a fit's figure, not fitted (the caller builds them from its record):
    ``kind`` picks the panel ("distance", "speed", "roll_rate", "roll_angle"), times from roll
    initiation (s, negative before it), values in SI; drawn as markers of ``colour``."""

    kind: str
    t_s: FloatArray
    values: FloatArray
    label: str
    colour: str = "0.45"
    marker: str = "x"


def fit_figure(tf: TestFit, synthetic: bool = False, intervals: Intervals | None = None,
               marks: Sequence[DataMarks] = ()) -> Figure:
    """Distance, speed, roll rate or angle, and sliding velocity v − ω·r vs time: data and fit,
    phases shaded and named in a legend, the start of each further sliding segment marked
    (the paper's appendix figures and Figure 3); "SYNTHETIC data" in the title where the
    record says so. With ``intervals`` (bootstrap replicates) each fitted curve has its 90 %
    band; ``marks`` are more data on their panels (GPS speed before the trip, flagged
    samples), the time axis reaching back to the earliest."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    sol = tf.point.solution
    s = tf.setup
    start = min([0.0, *(float(m.t_s.min()) for m in marks if m.t_s.size)])
    t = np.linspace(0.0, float(sol.tf_s) * 1.08, 1200)
    h = history(sol, t)
    band = None if intervals is None else history(intervals.solution, t)
    fig = Figure(figsize=(8.5, 9.0), layout="constrained")
    ax = fig.subplots(4, 1, sharex=True)
    fit_style = dict(color="C3", lw=1.4, label="fit", zorder=3)
    roll_angle = s.rot is not None and s.rot.kind == "roll_angle"
    panels: list[tuple[str, str, Any, str]] = [
        ("d_m", "distance", m_to_ft, "distance (ft)"),
        ("v_m_s", "speed", m_s_to_mph, "CG speed (mph)"),
        ("theta_rad", "roll_angle", rad_to_rolls, "roll angle (rolls)") if roll_angle
        else ("omega_rad_s", "roll_rate", rad_to_deg, "roll rate (deg/s)"),
        ("sliding_velocity_m_s", "", m_s_to_mph, "v − ω·r (mph)")]
    for a, (field_name, kind, convert, ylabel) in zip(ax, panels, strict=True):
        a.plot(t, convert(getattr(h, field_name)), **fit_style)
        if band is not None:
            lo, hi = np.percentile(getattr(band, field_name), [5.0, 95.0], axis=0)
            a.fill_between(t, convert(lo), convert(hi), color="C3", alpha=0.18, lw=0,
                           zorder=2, label="fit, 90 % band (bootstrap)")
        _data(a, s.trans if kind in ("distance", "speed") else s.rot, (kind,), convert)
        for m in marks:
            if m.kind == kind and m.t_s.size:
                a.plot(m.t_s, convert(m.values), m.marker, ms=3.5, lw=0.7, color=m.colour,
                       label=m.label, zorder=4)
        a.set_ylabel(ylabel)
    ax[3].axhline(0.0, color="k", lw=0.5)
    ax[3].set_xlabel("time from roll initiation (s)")
    if start < 0:
        ax[3].set_xlim(left=start - 0.1)
    splits = [float(x) for x in np.ravel(sol.segment_start_s)[1:]]
    for a in ax:
        shade_phases(a, sol)
        for x in splits:
            a.axvline(x, color="C1", ls="--", lw=0.9, zorder=2)
        a.grid(alpha=0.3)
    ax[0].legend(loc="lower right", fontsize="small")
    if any(m.kind == "speed" for m in marks):
        ax[1].legend(loc="upper right", fontsize="small")
    ax[2].legend(loc="lower right" if roll_angle else "upper right", fontsize="small")
    phase_legend(fig, [Line2D([], [], color="C1", ls="--", lw=0.9,
                              label="next sliding segment (f_s, h1 change)")] if splits else [])
    fig.suptitle(f"Test {s.test_id}: fit, R² trans {tf.point.r2_trans or float('nan'):.3f}, "
                 f"rot {tf.point.r2_rot or float('nan'):.3f}"
                 + ("  (SYNTHETIC data)" if synthetic else ""), fontsize=11)
    return fig


@dataclass(frozen=True)
class FittedPoint:
    """One test on the across-test figures: its id, the surface it slid on (as the record
    names it), its fitted quantities in SI by `fit.present.fit_report` key (``a1``,
    ``alpha1[0]``, ``h1_over_r[0]``, ``h1[1]`` where the sliding phase is split, ...) and the
    g of the fit, m/s² (accelerations are drawn in g)."""

    test_id: str
    surface: str
    quantities: Mapping[str, float | None]
    g_m_s2: float = G_STANDARD_M_S2

    @classmethod
    def of(cls, tf: TestFit, surface: str) -> FittedPoint:
        """The point of a fit."""
        from fit.present.fit_report import fit_dict

        doc = fit_dict(tf)
        return cls(tf.setup.test_id, surface,
                   {k: v["si"] for k, v in doc["quantities"].items()}, doc["g_m_s2"])

    def get(self, key: str) -> float:
        """A quantity, NaN where not fitted."""
        v = self.quantities.get(key)
        return float("nan") if v is None else float(v)

    @property
    def split(self) -> bool:
        """Whether the sliding phase was fitted in more than one segment."""
        return "h1[1]" in self.quantities

    @property
    def dirt(self) -> bool:
        return first_surface(self.surface) == "dirt"


def _label_points(ax: Axes, points: Sequence[tuple[float, float, str]]) -> None:
    """Label each point with its test id, each label placed at the first of a few offsets
    where it does not overlap a label already placed (display coordinates, approximate)."""
    ax.autoscale_view()
    placed: list[tuple[float, float, float, float]] = []
    offsets = ((3, 3), (3, -11), (-3, 3), (-3, -11), (3, 12), (3, -20))
    for x, y, text in points:
        px, py = ax.transData.transform((x, y))
        width, height = 5.5 * len(text) + 2, 10.0
        for dx, dy in offsets:
            left = px + dx - (width if dx < 0 else 0)
            box = (left, py + dy, left + width, py + dy + height)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                       for b in placed):
                break
        placed.append(box)
        ax.annotate(text, (x, y), fontsize=8, xytext=(dx, dy), textcoords="offset points",
                    ha="right" if dx < 0 else "left")


def _synthetic_note(fig: Figure, label: str) -> None:
    if label:
        fig.suptitle(label, fontsize=10)


def accelerations_figure(points: Sequence[FittedPoint], synthetic: str = "") -> Figure:
    """Translational vs roll acceleration per phase (the paper's Figures 4 and 5); tests with a
    split sliding phase are left out of the sliding panel, as the paper's Figure 4 does. Each
    point is labelled with its test id (up to 40 tests); ``synthetic`` ("SYNTHETIC data", or
    "" for measured data) is the figure's title."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(10.0, 4.5), layout="constrained")
    ax = fig.subplots(1, 2)
    labels: list[list[tuple[float, float, str]]] = [[], []]
    for p in points:
        colour = "C1" if p.dirt else "C0"
        g = p.g_m_s2
        for panel, a_key, alpha_key in ((0, "a1", "alpha1[0]"), (1, "a2", "alpha2")):
            if panel == 0 and p.split:
                continue
            x, y = p.get(a_key) / g, float(rad_to_deg(p.get(alpha_key)))
            if not (np.isfinite(x) and np.isfinite(y)):
                continue
            ax[panel].plot(x, y, "o", color=colour)
            labels[panel].append((x, y, p.test_id))
    ax[0].set(xlabel="a1 (g)", ylabel="α1 (deg/s²)", title="sliding (one segment)")
    ax[1].set(xlabel="a2 (g)", ylabel="α2 (deg/s²)", title="rolling")
    for a, marks in zip(ax, labels, strict=True):
        a.grid(alpha=0.3)
        a.xaxis.set_major_locator(MaxNLocator(6))
        if len(points) <= 40:
            _label_points(a, marks)
    handles = [Line2D([], [], marker="o", ls="", color="C0", label="pavement first"),
               Line2D([], [], marker="o", ls="", color="C1", label="dirt first")]
    ax[1].legend(handles=handles, fontsize="small")
    _synthetic_note(fig, synthetic)
    return fig


_BY_SURFACE = ("f_s", "h1/r", "h2/r", "f2", "t2/tf", "θ2/θf", "d2/df")


def _surface_values(p: FittedPoint) -> list[float]:
    """The quantities of `surface_figure` (f2 = −a2/g: the rolling drag coefficient)."""
    return [p.get("f_s"), p.get("h1_over_r[0]"), p.get("h2_over_r"),
            -p.get("a2") / p.g_m_s2, p.get("t2_over_tf"),
            p.get("theta2_over_thetaf"), p.get("d2_over_df")]


def surface_figure(points: Sequence[FittedPoint], synthetic: str = "") -> Figure:
    """Fitted quantities by the surface the vehicle slid on (the paper's Figure 6): means and
    the tests, pavement vs dirt (the first surface named); ``synthetic`` as in
    `accelerations_figure`."""
    from matplotlib.figure import Figure

    dirt = np.array([p.dirt for p in points], dtype=bool)
    values = np.array([_surface_values(p) for p in points]).reshape(len(points), -1)
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    ax = fig.subplots(1, 1)
    x = np.arange(len(_BY_SURFACE))
    for group, offset, colour, label in ((~dirt, -0.18, "C0", "pavement"),
                                         (dirt, 0.18, "C1", "dirt")):
        if not group.any():
            continue
        arr = values[group]
        ax.bar(x + offset, np.nanmean(arr, axis=0), 0.34, color=colour, alpha=0.5,
               yerr=np.nanstd(arr, axis=0, ddof=1) if arr.shape[0] > 1 else None,
               capsize=3, ecolor=colour, label=f"{label}: mean ± SD (n = {arr.shape[0]})")
        for row in arr:
            ax.plot(x + offset, row, ".", color=colour)
    ax.plot([], [], ".", color="grey", label="one test")
    ax.set_xticks(x, _BY_SURFACE)
    ax.set_ylabel("value (dimensionless)")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize="small")
    ax.set_title("fitted quantities by the surface slid on first: bars the mean ± SD, dots "
                 "the tests")
    _synthetic_note(fig, synthetic)
    return fig


def table3_figures(fitted: Sequence[FittedTest], synthetic: bool = False) -> dict[str, Figure]:
    """The figures of a Table 3 refit by file name: each test's fit (``fit_<ID>.png``), and
    across tests the accelerations (``accelerations.png``) and surfaces (``surfaces.png``)."""
    figures = {f"fit_{f.test.test_id}.png": fit_figure(f.fit, synthetic, f.intervals)
               for f in fitted}
    points = [FittedPoint.of(f.fit, f.test.surface) for f in fitted]
    label = "SYNTHETIC data" if synthetic else ""
    figures["accelerations.png"] = accelerations_figure(points, label)
    figures["surfaces.png"] = surface_figure(points, label)
    return figures
