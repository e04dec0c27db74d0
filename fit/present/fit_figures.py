"""Figures of fits (matplotlib, PNG): per test as the paper's appendix figures and its
Figure 3; across tests its Figures 4, 5 and 6."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from fit.inference.fitter import Observations
from fit.inference.setup_fit import TestFit
from fit.model import Phase, Solution, history
from fit.model.paper import first_surface
from fit.model.units import m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.present.figures import PHASE_COLOURS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from fit.table3.refit import FittedTest


def _shade(ax: Axes, sol: Solution) -> None:
    for phase, a, b in ((Phase.AIRBORNE, 0.0, float(sol.t1_s)),
                        (Phase.SLIDING, float(sol.t1_s), float(sol.t2_s)),
                        (Phase.ROLLING, float(sol.t2_s), float(sol.tf_s))):
        ax.axvspan(a, b, color=PHASE_COLOURS[phase], lw=0, zorder=0)


def _data(ax: Axes, obs: Observations | None, kinds: tuple[str, ...], convert: object) -> None:
    if obs is None or obs.kind not in kinds:
        return
    assert callable(convert)
    style = "-" if obs.t_s.size > 200 else "o"
    ax.plot(obs.t_s, convert(obs.values), style, ms=3, lw=0.6, color="C0", label="data")


def fit_figure(tf: TestFit) -> Figure:
    """Distance, speed, roll rate or angle, and sliding velocity v − ω·r vs time: data and fit,
    phases shaded (the paper's appendix figures and Figure 3)."""
    from matplotlib.figure import Figure

    sol = tf.point.solution
    s = tf.setup
    t = np.linspace(0.0, float(sol.tf_s) * 1.08, 1200)
    h = history(sol, t)
    fig = Figure(figsize=(8.5, 9.0), layout="constrained")
    ax = fig.subplots(4, 1, sharex=True)
    fit_style = dict(color="C3", lw=1.4, label="fit", zorder=3)
    ax[0].plot(t, m_to_ft(h.d_m), **fit_style)
    _data(ax[0], s.trans, ("distance",), m_to_ft)
    ax[0].set_ylabel("distance (ft)")
    ax[1].plot(t, m_s_to_mph(h.v_m_s), **fit_style)
    _data(ax[1], s.trans, ("speed",), m_s_to_mph)
    ax[1].set_ylabel("CG speed (mph)")
    if s.rot is not None and s.rot.kind == "roll_angle":
        ax[2].plot(t, rad_to_rolls(h.theta_rad), **fit_style)
        _data(ax[2], s.rot, ("roll_angle",), rad_to_rolls)
        ax[2].set_ylabel("roll angle (rolls)")
    else:
        ax[2].plot(t, rad_to_deg(h.omega_rad_s), **fit_style)
        _data(ax[2], s.rot, ("roll_rate",), rad_to_deg)
        ax[2].set_ylabel("roll rate (deg/s)")
    ax[3].plot(t, m_s_to_mph(h.sliding_velocity_m_s), **fit_style)
    ax[3].axhline(0.0, color="k", lw=0.5)
    ax[3].set_ylabel("v − ω·r (mph)")
    ax[3].set_xlabel("time from roll initiation (s)")
    for a in ax:
        _shade(a, sol)
        a.grid(alpha=0.3)
    ax[0].legend(loc="lower right", fontsize="small")
    ax[2].legend(loc="upper right", fontsize="small")
    fig.suptitle(f"Test {s.test_id}: fit, R² trans {tf.point.r2_trans or float('nan'):.3f}, "
                 f"rot {tf.point.r2_rot or float('nan'):.3f}", fontsize=11)
    return fig


def _alpha1(sol: Solution) -> float:
    return float(rad_to_deg(np.ravel(sol.alpha1_rad_s2)[0]))


def accelerations_figure(fits: Sequence[TestFit], surfaces: Sequence[str]) -> Figure:
    """Translational vs roll acceleration per phase (the paper's Figures 4 and 5); tests with a
    split sliding phase are left out of the sliding panel, as the paper's Figure 4 does."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 4.5), layout="constrained")
    ax = fig.subplots(1, 2)
    for tf, surface in zip(fits, surfaces, strict=True):
        sol = tf.point.solution
        colour = "C1" if first_surface(surface) == "dirt" else "C0"
        if tf.point.segments == 1:
            ax[0].plot(float(sol.a1_g), _alpha1(sol), "o", color=colour)
            ax[0].annotate(tf.setup.test_id, (float(sol.a1_g), _alpha1(sol)), fontsize=8,
                           xytext=(3, 3), textcoords="offset points")
        a2, al2 = float(sol.a2_g), float(rad_to_deg(float(sol.alpha2_rad_s2)))
        ax[1].plot(a2, al2, "o", color=colour)
        ax[1].annotate(tf.setup.test_id, (a2, al2), fontsize=8, xytext=(3, 3),
                       textcoords="offset points")
    ax[0].set(xlabel="a1 (g)", ylabel="α1 (deg/s²)", title="sliding (one segment)")
    ax[1].set(xlabel="a2 (g)", ylabel="α2 (deg/s²)", title="rolling")
    for a in ax:
        a.grid(alpha=0.3)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], marker="o", ls="", color="C0", label="pavement first"),
               Line2D([], [], marker="o", ls="", color="C1", label="dirt first")]
    ax[1].legend(handles=handles, fontsize="small")
    return fig


def surface_figure(fits: Sequence[TestFit], surfaces: Sequence[str]) -> Figure:
    """Fitted quantities by the surface the vehicle slid on (the paper's Figure 6): means and
    the tests, pavement vs dirt (the first surface named)."""
    from matplotlib.figure import Figure

    def q(tf: TestFit) -> dict[str, float]:
        sol = tf.point.solution
        return {"f_s": float(np.asarray(sol.params.f_s)),
                "h1/r": float(np.ravel(sol.params.h1_segments_m())[0] / float(sol.r_m)),
                "h2/r": float(np.asarray(sol.params.h2_m) / float(sol.r_m)),
                "f2": float(sol.f2), "t2/tf": float(sol.t2_over_tf),
                "θ2/θf": float(sol.theta2_over_thetaf), "d2/df": float(sol.d2_over_df)}

    values = [q(tf) for tf in fits]
    dirt = np.array([first_surface(s) == "dirt" for s in surfaces])
    names = list(values[0])
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    ax = fig.subplots(1, 1)
    x = np.arange(len(names))
    for group, offset, colour, label in ((~dirt, -0.18, "C0", "pavement"),
                                         (dirt, 0.18, "C1", "dirt")):
        if not group.any():
            continue
        arr = np.array([[v[n] for n in names] for v, g in zip(values, group, strict=True) if g])
        ax.bar(x + offset, arr.mean(axis=0), 0.34, color=colour, alpha=0.5,
               label=f"{label} (n = {arr.shape[0]})")
        for row in arr:
            ax.plot(x + offset, row, ".", color=colour)
    ax.set_xticks(x, names)
    ax.set_ylabel("value")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize="small")
    ax.set_title("fitted quantities by the surface slid on first")
    return fig


def table3_figures(fitted: Sequence[FittedTest]) -> dict[str, Figure]:
    """The figures of a Table 3 refit by file name: each test's fit (``fit_<ID>.png``), and
    across tests the accelerations (``accelerations.png``) and surfaces (``surfaces.png``)."""
    figures = {f"fit_{f.test.test_id}.png": fit_figure(f.fit) for f in fitted}
    fits = [f.fit for f in fitted]
    surfaces = [f.test.surface for f in fitted]
    figures["accelerations.png"] = accelerations_figure(fits, surfaces)
    figures["surfaces.png"] = surface_figure(fits, surfaces)
    return figures
