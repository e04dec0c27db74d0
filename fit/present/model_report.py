"""One parameter set of the model in words, as JSON and as a time-history CSV: every phase
boundary and derived quantity, in the paper's units and SI; strings only, no I/O."""

from __future__ import annotations

import io

import numpy as np

from fit.errors import ModelError
from fit.model import Phase, RolloverParams, Solution, history
from fit.model.units import m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.present.json_out import dumps, rollover_version

Row = tuple[str, str, float, str, float, str]
"""(key, description, value in paper units, unit, value in SI, SI unit)."""


def model_rows(sol: Solution) -> list[Row]:
    """(key, description, value in paper units, unit, value in SI, SI unit) for one set."""
    f = float
    rows = [
        ("t1", "first ground contact", f(sol.t1_s), "s", f(sol.t1_s), "s"),
        ("t2", "end of sliding (peak roll rate)", f(sol.t2_s), "s", f(sol.t2_s), "s"),
        ("tf", "rest", f(sol.tf_s), "s", f(sol.tf_s), "s"),
        ("v0", "speed at roll initiation", m_s_to_mph(f(sol.v0_m_s)), "mph", f(sol.v0_m_s), "m/s"),
        ("v2", "speed at end of sliding", m_s_to_mph(f(sol.v2_m_s)), "mph", f(sol.v2_m_s), "m/s"),
        ("omega2", "peak roll rate ω2", rad_to_deg(f(sol.omega2_rad_s)), "deg/s",
         f(sol.omega2_rad_s), "rad/s"),
        ("d1", "distance at first contact", m_to_ft(f(sol.d1_m)), "ft", f(sol.d1_m), "m"),
        ("d2", "distance at end of sliding", m_to_ft(f(sol.d2_m)), "ft", f(sol.d2_m), "m"),
        ("df", "rest distance from trip", m_to_ft(f(sol.df_m)), "ft", f(sol.df_m), "m"),
        ("theta1", "roll angle at first contact", rad_to_rolls(f(sol.theta1_rad)), "rolls",
         f(sol.theta1_rad), "rad"),
        ("theta2", "roll angle at end of sliding", rad_to_rolls(f(sol.theta2_rad)), "rolls",
         f(sol.theta2_rad), "rad"),
        ("thetaf", "total roll angle", rad_to_rolls(f(sol.thetaf_rad)), "rolls",
         f(sol.thetaf_rad), "rad"),
        ("a1", "sliding deceleration", f(sol.a1_g), "g", f(sol.a1_m_s2), "m/s²"),
        ("a2", "rolling deceleration", f(sol.a2_g), "g", f(sol.a2_m_s2), "m/s²"),
        ("a_overall", "slide-to-stop equivalent", f(sol.a_overall_g), "g",
         f(sol.a_overall_m_s2), "m/s²"),
    ]
    for i, alpha in enumerate(np.ravel(sol.alpha1_rad_s2)):
        rows.append((f"alpha1[{i}]", f"roll acceleration, sliding part {i + 1}",
                     rad_to_deg(f(alpha)), "deg/s²", f(alpha), "rad/s²"))
    rows += [
        ("alpha2", "roll acceleration, rolling", rad_to_deg(f(sol.alpha2_rad_s2)), "deg/s²",
         f(sol.alpha2_rad_s2), "rad/s²"),
        ("f2", "friction needed to roll", f(sol.f2), "-", f(sol.f2), "-"),
        ("t2_over_tf", "t2/tf", f(sol.t2_over_tf), "-", f(sol.t2_over_tf), "-"),
        ("theta2_over_thetaf", "θ2/θf", f(sol.theta2_over_thetaf), "-",
         f(sol.theta2_over_thetaf), "-"),
        ("d2_over_df", "d2/df", f(sol.d2_over_df), "-", f(sol.d2_over_df), "-"),
    ]
    return rows


def history_csv(sol: Solution, dt_s: float) -> str:
    """The time history of one parameter set as CSV, every `dt_s` s from 0 to rest (SI units),
    each row saying it is synthetic (the model's output, not data) and the rollover version.

    Raises:
        ModelError: `dt_s` is not a positive number of seconds.
    """
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ModelError(f"--dt must be > 0 s, got {dt_s}")
    t = np.arange(0.0, float(sol.tf_s) + dt_s, dt_s)
    h = history(sol, t)
    buf = io.StringIO()
    buf.write("t_s,phase,v_m_s,d_m,omega_rad_s,theta_rad,synthetic,rollover_version\n")
    tail = f",true,{rollover_version()}\n"
    for row in zip(h.t_s, h.phase, h.v_m_s, h.d_m, h.omega_rad_s, h.theta_rad, strict=True):
        buf.write(f"{row[0]:.6f},{Phase(int(row[1])).name.lower()},"
                  + ",".join(f"{x:.6g}" for x in row[2:]) + tail)
    return buf.getvalue()


def model_json(params: RolloverParams, rows: list[Row]) -> str:
    """The rows of `model_rows` as a JSON document (both units), with g and the split times."""
    out = {"rollover_version": rollover_version(), "g_m_s2": params.g_m_s2,
           "split_s": [float(s) for s in params.split_times_s()],
           "quantities": {key: {"si": si, "si_unit": si_unit, "paper": paper,
                                "paper_unit": unit}
                          for key, _, paper, unit, si, si_unit in rows}}
    return dumps(out)


def model_text(params: RolloverParams, rows: list[Row], source: str = "") -> str:
    """The rows of `model_rows` as an aligned table, paper units first, SI where different.
    `source` (e.g. "test O5 of Table 3, ") names where the inputs came from."""
    lines = [f"Rollover model ({source}g = {params.g_m_s2:.5f} m/s²)"]
    splits = params.split_times_s()
    if splits.size:
        lines.append("sliding in parts split at " + ", ".join(f"{s:.3f} s" for s in splits))
    for key, text, paper, unit, si, si_unit in rows:
        paper_text = f"{paper:10.4g} {unit if unit != '-' else '':<7}"
        si_text = f"{si:10.4g} {si_unit}" if si_unit != unit else ""
        lines.append(f"  {key:<19}{text:<38}{paper_text}{si_text}")
    return "\n".join(lines)
