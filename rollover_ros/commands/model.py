"""``rollover model``: evaluate the model for one parameter set (closed form, time history)."""

from __future__ import annotations

import argparse
import io
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fit.errors import RolloverError
from fit.model import Phase, RolloverParams, Solution, history, solve
from fit.model.paper import published_tests
from fit.model.units import (
    G_PAPER_M_S2,
    G_STANDARD_M_S2,
    deg_to_rad,
    ft_to_m,
    m_s_to_mph,
    m_to_ft,
    mph_to_m_s,
    rad_to_deg,
    rad_to_rolls,
    rolls_to_rad,
)
from fit.present.atomic import write_text_atomic
from fit.table3.recompute import solve_split_for_t2
from rollover_ros.commands.arg_types import number_in

HELP = "evaluate the model for one parameter set: phases, rest distance, rolls, time history"
DESCRIPTION = """\
Evaluate the pseudo-cylindrical rollover model for one parameter set and print every phase
boundary and derived quantity, in the paper's units and SI.

Give each input in either unit (e.g. --v0-mph or --v0-m-s), or start from a test of the paper's
Table 3 with --test ID and override any input. Times are from roll initiation (end of tire marks);
distances from the trip point. g is standard gravity unless --g paper (32.2 ft/s²; the default
with --test, so that the table's numbers come out).

A sliding phase in N parts: give N values to --h1-ft/--h1-m and N-1 split times to --split-s.

Example:  rollover model --test O5
          rollover model --r-ft 3.5 --k-ft 2.2 --v0-mph 45 --omega0-deg-s 200 \\
              --theta0-rolls 0.15 --t1-s 0.25 --f-s 0.8 --h1-ft 1.8 --h2-ft 1.3
"""


@dataclass(frozen=True)
class _Input:
    """One model input and its unit flags: (flag, converter to SI, unit)."""

    key: str
    text: str
    flags: tuple[tuple[str, Callable[[float], float], str], ...]
    many: bool = False


def _same(x: float) -> float:
    return x


INPUTS = (
    _Input("r", "effective radius r = (H + W)/π", (("--r-ft", ft_to_m, "ft"),
                                                    ("--r-m", _same, "m"))),
    _Input("k", "roll radius of gyration k", (("--k-ft", ft_to_m, "ft"), ("--k-m", _same, "m"))),
    _Input("v0", "CG speed at roll initiation", (("--v0-mph", mph_to_m_s, "mph"),
                                                  ("--v0-m-s", _same, "m/s"))),
    _Input("omega0", "roll rate at roll initiation", (("--omega0-deg-s", deg_to_rad, "deg/s"),
                                                       ("--omega0-rad-s", _same, "rad/s"))),
    _Input("theta0", "roll angle at roll initiation", (("--theta0-rolls", rolls_to_rad, "rolls"),
                                                        ("--theta0-deg", deg_to_rad, "deg"))),
    _Input("t1", "time of first ground contact", (("--t1-s", _same, "s"),)),
    _Input("f_s", "sliding drag coefficient (dimensionless)", (("--f-s", _same, "-"),)),
    _Input("h1", "ground-force location forward of the CG while sliding, one per segment",
           (("--h1-ft", ft_to_m, "ft"), ("--h1-m", _same, "m")), many=True),
    _Input("split", "times at which one sliding segment hands over to the next",
           (("--split-s", _same, "s"),), many=True),
    _Input("h2", "ground-force location forward of the CG while rolling",
           (("--h2-ft", ft_to_m, "ft"), ("--h2-m", _same, "m"))),
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("model", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--test", metavar="ID",
                   help="start from this test's printed inputs and parameters in the paper's "
                        "Table 3 (O5, O6, T6, S0, S1, S2, S3, S4, A1, A2, A8, AN)")
    for inp in INPUTS:
        group = p.add_mutually_exclusive_group()
        for flag, _, unit in inp.flags:
            group.add_argument(flag, type=float, nargs="+" if inp.many else None,
                               metavar=unit.upper() if unit != "-" else "X",
                               help=f"{inp.text}" + (f", {unit}" if unit != "-" else ""))
    p.add_argument("--g", choices=("standard", "paper"),
                   help="gravity: standard (9.80665 m/s², default) or paper (32.2 ft/s², "
                        "default with --test)")
    p.add_argument("--json", action="store_true", help="print the results as JSON (SI and "
                   "paper units)")
    p.add_argument("--history", metavar="OUT.csv",
                   help="write the time history v, d, ω, θ and the phase (SI columns) to a CSV")
    p.add_argument("--dt", type=number_in(1e-4, 1.0, " s"), default=0.01, metavar="S",
                   help="time step of --history in s (1e-4–1; default 0.01)")
    p.add_argument("--plot", metavar="OUT.png",
                   help="draw speed, roll rate and sliding velocity v − ω·r vs time, phases "
                        "shaded (PNG)")
    p.set_defaults(run=run)


def _from_test(test_id: str) -> dict[str, list[float]]:
    tests = {t.test_id.upper(): t for t in published_tests()}
    test = tests.get(test_id.upper())
    if test is None:
        raise RolloverError(f"no test {test_id!r} in Table 3; known: {', '.join(tests)}")
    v = test.value
    values = {
        "r": [ft_to_m(v("r_ft"))], "k": [ft_to_m(v("k_ft"))], "v0": [mph_to_m_s(v("v0_mph"))],
        "omega0": [deg_to_rad(v("omega0_deg_s"))], "theta0": [rolls_to_rad(v("theta0_rolls"))],
        "t1": [v("t1_s")], "f_s": [v("f_s")], "h1": [ft_to_m(v("h1_ft"))],
        "h2": [ft_to_m(v("h2_ft"))],
    }
    if test.two_part_sliding:
        values["h1"].append(ft_to_m(v("h1b_ft")))
        printed = {c: np.array([v(c)]) for c in
                   ("r_ft", "k_ft", "v0_mph", "omega0_deg_s", "theta0_rolls", "t1_s", "f_s",
                    "h1_ft", "h1b_ft", "h2_ft")}
        values["split"] = [float(solve_split_for_t2(printed, np.array([v("t2_s")]))[0])]
    return values


def _params(args: argparse.Namespace) -> RolloverParams:
    values = _from_test(args.test) if args.test else {}
    for inp in INPUTS:
        for flag, to_si, _ in inp.flags:
            given = getattr(args, flag.lstrip("-").replace("-", "_"))
            if given is not None:
                values[inp.key] = [to_si(x) for x in (given if inp.many else [given])]
    missing = [inp.flags[0][0] for inp in INPUTS if inp.key not in values and inp.key != "split"]
    if missing:
        raise RolloverError("missing inputs (or give --test ID): " + ", ".join(missing))
    n_split = len(values.get("split", []))
    if len(values["h1"]) != n_split + 1:
        raise RolloverError(f"{len(values['h1'])} h1 value(s) need {len(values['h1']) - 1} "
                            f"split time(s) (--split-s), got {n_split}")
    g = args.g or ("paper" if args.test else "standard")
    return RolloverParams(
        r_m=values["r"][0], k_m=values["k"][0], v0_m_s=values["v0"][0],
        omega0_rad_s=values["omega0"][0], theta0_rad=values["theta0"][0],
        t1_s=values["t1"][0], f_s=values["f_s"][0],
        h1_m=values["h1"] if n_split else values["h1"][0], h2_m=values["h2"][0],
        split_s=values["split"] if n_split else None,
        g_m_s2=G_PAPER_M_S2 if g == "paper" else G_STANDARD_M_S2,
    )


def results(sol: Solution) -> list[tuple[str, str, float, str, float, str]]:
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


def _history_csv(sol: Solution, dt_s: float) -> str:
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise RolloverError(f"--dt must be > 0 s, got {dt_s}")
    t = np.arange(0.0, float(sol.tf_s) + dt_s, dt_s)
    h = history(sol, t)
    buf = io.StringIO()
    buf.write("t_s,phase,v_m_s,d_m,omega_rad_s,theta_rad\n")
    for row in zip(h.t_s, h.phase, h.v_m_s, h.d_m, h.omega_rad_s, h.theta_rad, strict=True):
        buf.write(f"{row[0]:.6f},{Phase(int(row[1])).name.lower()},"
                  + ",".join(f"{x:.6g}" for x in row[2:]) + "\n")
    return buf.getvalue()


def run(args: argparse.Namespace) -> int:
    """Solve and print. Raises RolloverError (ModelError) for inputs outside the model."""
    params = _params(args)
    sol = solve(params)
    rows = results(sol)
    if args.json:
        out = {"g_m_s2": params.g_m_s2,
               "split_s": [float(s) for s in params.split_times_s()],
               "results": {key: {"si": si, "si_unit": si_unit, "paper": paper,
                                 "paper_unit": unit}
                           for key, _, paper, unit, si, si_unit in rows}}
        print(json.dumps(out, indent=2, ensure_ascii=False))
    else:
        source = f"test {args.test.upper()} of Table 3, " if args.test else ""
        print(f"Rollover model ({source}g = {params.g_m_s2:.5f} m/s²)")
        splits = params.split_times_s()
        if splits.size:
            print("sliding in parts split at " + ", ".join(f"{s:.3f} s" for s in splits))
        for key, text, paper, unit, si, si_unit in rows:
            paper_text = f"{paper:10.4g} {unit if unit != '-' else '':<7}"
            si_text = f"{si:10.4g} {si_unit}" if si_unit != unit else ""
            print(f"  {key:<19}{text:<38}{paper_text}{si_text}")
    if args.history:
        write_text_atomic(args.history, _history_csv(sol, args.dt))
        print(f"wrote {args.history}", file=sys.stderr)
    if args.plot:
        from fit.present.figures import model_figure, save_png

        title = f"Test {args.test.upper()} (Table 3 parameters)" if args.test else "Model"
        save_png(model_figure(sol, title), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0
