"""One test's fit in words and as JSON: parameters, every Table 3 quantity, R², the baseline,
the 90 % intervals and the trip-speed effect; paper units and SI."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fit.inference.setup_fit import TestFit
from fit.inference.uncertainty import Intervals, TripSpeedEffect, f_s, h1_m, h2_m
from fit.model import Solution
from fit.model.units import (
    m_s_to_mph,
    m_to_ft,
    rad_to_deg,
    rad_to_rolls,
)

FloatArray = npt.NDArray[np.float64]
Get = Callable[[Solution], FloatArray]


@dataclass(frozen=True)
class Row:
    """One reported quantity: key, label, how to get it (SI), its SI unit, and the paper's
    unit with the conversion."""

    key: str
    label: str
    get: Get
    si_unit: str
    paper_unit: str
    to_paper: Callable[[FloatArray], FloatArray]


def _same(x: FloatArray) -> FloatArray:
    return x


def _g(sol: Solution) -> Callable[[FloatArray], FloatArray]:
    return lambda a: a / sol.g_m_s2


def _h1_over_r(i: int) -> Get:
    return lambda s: h1_m(i)(s) / s.r_m


def _alpha1(i: int) -> Get:
    return lambda s: s.alpha1_rad_s2[..., i]


def _segment_start(i: int) -> Get:
    return lambda s: s.segment_start_s[..., i]


def rows(sol: Solution) -> list[Row]:
    """The reported quantities for a fit with ``sol``'s number of sliding segments."""
    n = int(np.asarray(sol.alpha1_rad_s2).shape[-1])
    g = _g(sol)
    out = [Row("f_s", "f_s  sliding drag coefficient", f_s, "", "", _same)]
    for i in range(n):
        part = f" (part {i + 1})" if n > 1 else ""
        out.append(Row(f"h1[{i}]", f"h1{part}  ground force ahead of CG, sliding", h1_m(i),
                       "m", "ft", m_to_ft))
    out.append(Row("h2", "h2  ground force ahead of CG, rolling", h2_m, "m", "ft", m_to_ft))
    for i in range(n):
        part = f" (part {i + 1})" if n > 1 else ""
        out.append(Row(f"h1_over_r[{i}]", f"h1/r{part}", _h1_over_r(i), "", "", _same))
    out.append(Row("h2_over_r", "h2/r", lambda s: h2_m(s) / s.r_m, "", "", _same))
    out += [
        Row("a1", "a1  sliding deceleration", lambda s: s.a1_m_s2, "m/s²", "g", g),
        Row("a2", "a2  rolling deceleration", lambda s: s.a2_m_s2, "m/s²", "g", g),
        Row("a_overall", "a_overall  slide-to-stop equivalent", lambda s: s.a_overall_m_s2,
            "m/s²", "g", g),
    ]
    for i in range(n):
        part = f" (part {i + 1})" if n > 1 else ""
        out.append(Row(f"alpha1[{i}]", f"α1{part}  roll acceleration, sliding", _alpha1(i),
                       "rad/s²", "deg/s²", rad_to_deg))
    if n > 1:
        for i in range(1, n):
            out.append(Row(f"split[{i - 1}]", f"split {i}  part {i} → part {i + 1}",
                           _segment_start(i), "s", "s", _same))
    out += [
        Row("alpha2", "α2  roll acceleration, rolling", lambda s: s.alpha2_rad_s2, "rad/s²",
            "deg/s²", rad_to_deg),
        Row("t1", "t1  first ground contact", lambda s: s.t1_s, "s", "s", _same),
        Row("t2", "t2  end of sliding", lambda s: s.t2_s, "s", "s", _same),
        Row("tf", "tf  rest", lambda s: s.tf_s, "s", "s", _same),
        Row("omega0", "ω0  roll rate at trip", lambda s: s.omega0_rad_s, "rad/s", "deg/s",
            rad_to_deg),
        Row("omega2", "ω2  peak roll rate", lambda s: s.omega2_rad_s, "rad/s", "deg/s",
            rad_to_deg),
        Row("theta0", "θ0  roll angle at trip", lambda s: s.theta0_rad, "rad", "rolls",
            rad_to_rolls),
        Row("theta1", "θ1  at first contact", lambda s: s.theta1_rad, "rad", "rolls",
            rad_to_rolls),
        Row("theta2", "θ2  at end of sliding", lambda s: s.theta2_rad, "rad", "rolls",
            rad_to_rolls),
        Row("thetaf", "θf  total", lambda s: s.thetaf_rad, "rad", "rolls", rad_to_rolls),
        Row("v0", "v0  trip speed", lambda s: s.v0_m_s, "m/s", "mph", m_s_to_mph),
        Row("v2", "v2  speed at end of sliding", lambda s: s.v2_m_s, "m/s", "mph",
            m_s_to_mph),
        Row("d1", "d1  distance at first contact", lambda s: s.d1_m, "m", "ft", m_to_ft),
        Row("d2", "d2  distance at end of sliding", lambda s: s.d2_m, "m", "ft", m_to_ft),
        Row("df", "df  rest distance", lambda s: s.df_m, "m", "ft", m_to_ft),
        Row("t2_over_tf", "t2/tf", lambda s: s.t2_over_tf, "", "", _same),
        Row("theta2_over_thetaf", "θ2/θf", lambda s: s.theta2_over_thetaf, "", "", _same),
        Row("d2_over_df", "d2/df", lambda s: s.d2_over_df, "", "", _same),
    ]
    return out


def _val(row: Row, sol: Solution) -> float:
    return float(np.ravel(row.get(sol))[0])


def fit_document(tf: TestFit, synthetic: bool, intervals: Intervals | None = None,
                 trip: TripSpeedEffect | None = None) -> dict[str, Any]:
    """`fit_dict` as the document ``rollover fit --json`` prints and a batch writes: with the
    rollover version and whether the data are synthetic."""
    from fit.present.json_out import rollover_version

    return {"rollover_version": rollover_version(), "synthetic": synthetic,
            **fit_dict(tf, intervals, trip)}


def fit_dict(tf: TestFit, intervals: Intervals | None = None,
             trip: TripSpeedEffect | None = None) -> dict[str, Any]:
    """The fit as a JSON-ready dict: every quantity in SI and paper units, with its 90 %
    interval and its values at v0 ∓ 8 % where computed."""
    sol = tf.point.solution
    quantities: dict[str, Any] = {}
    for row in rows(sol):
        si = _val(row, sol)
        entry: dict[str, Any] = {"si": si, "si_unit": row.si_unit,
                                 "paper": float(row.to_paper(np.array(si))),
                                 "paper_unit": row.paper_unit}
        if intervals is not None:
            lo, hi = intervals.interval(row.get)
            entry["interval90_si"] = [lo, hi]
            entry["interval90_paper"] = sorted(float(row.to_paper(np.array(v)))
                                               for v in (lo, hi))
        if trip is not None:
            entry["trip_speed_minus_si"] = _val(row, trip.low)
            entry["trip_speed_plus_si"] = _val(row, trip.high)
        quantities[row.key] = entry
    s = tf.setup
    return {
        "test_id": s.test_id,
        "segments": tf.point.segments,
        "g_m_s2": sol.g_m_s2,
        "r2_trans": tf.point.r2_trans,
        "r2_rot": tf.point.r2_rot,
        "objective": tf.point.objective,
        "data_trans": s.trans.source if s.trans else None,
        "data_rot": s.rot.source if s.rot else None,
        "baseline_constant_deceleration": {"r2_trans": tf.baseline_r2_trans,
                                           "r2_rot": tf.baseline_r2_rot},
        "bootstrap": None if intervals is None else {
            "replicates": intervals.replicates, "failed": intervals.failed},
        "trip_speed_change": None if trip is None else trip.fraction,
        "quantities": quantities,
        "notes": list(tf.notes),
    }


def _r2(x: float | None) -> str:
    return "—" if x is None else f"{x:.3f}"


def format_fit(tf: TestFit, intervals: Intervals | None = None,
               trip: TripSpeedEffect | None = None) -> str:
    """The fit in words: a table of quantities (paper units, SI), R², baseline and notes."""
    sol = tf.point.solution
    s = tf.setup
    lines = [f"Fit of test {s.test_id}: {tf.point.segments} sliding segment(s), "
             f"g = {sol.g_m_s2:.5f} m/s²; constrained to the measured df and θf exactly",
             f"  R² translation {_r2(tf.point.r2_trans)}  from "
             f"{s.trans.source if s.trans else 'no translation data'}",
             f"  R² rotation    {_r2(tf.point.r2_rot)}  from "
             f"{s.rot.source if s.rot else 'no rotation data'}",
             f"  constant deceleration (slide-to-stop) baseline: R² translation "
             f"{_r2(tf.baseline_r2_trans)}, rotation {_r2(tf.baseline_r2_rot)}", ""]
    head = f"  {'quantity':<42}{'paper units':>20}  {'SI':>18}"
    if intervals is not None:
        head += f"   {'90 % interval (paper units)':>28}"
    if trip is not None:
        head += f"   v0 −/+{100 * trip.fraction:.0f} %"
    lines.append(head)
    for row in rows(sol):
        si = _val(row, sol)
        paper = float(row.to_paper(np.array(si)))
        line = (f"  {row.label:<42}{paper:>12.4g} {row.paper_unit:<7}  {si:>10.4g} "
                f"{row.si_unit:<7}")
        if intervals is not None:
            lo, hi = sorted(float(row.to_paper(np.array(v))) for v in intervals.interval(row.get))
            line += f"   {lo:>12.4g} to {hi:<12.4g}"
        if trip is not None:
            lo_t = float(row.to_paper(np.array(_val(row, trip.low))))
            hi_t = float(row.to_paper(np.array(_val(row, trip.high))))
            line += f"   {lo_t:.4g} / {hi_t:.4g}"
        lines.append(line)
    if intervals is not None:
        lines.append(f"  intervals: bootstrap of residuals and inputs, {intervals.replicates} "
                     f"replicates ({intervals.failed} could not be refitted)")
    for note in tf.notes:
        lines.append(f"  note: {note}")
    return "\n".join(lines)
