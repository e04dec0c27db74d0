"""``rollover model``: evaluate the model for one parameter set (closed form, time history)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass

from fit.errors import RolloverError
from fit.model import RolloverParams, solve
from fit.model.units import (
    G_PAPER_M_S2,
    G_STANDARD_M_S2,
    deg_to_rad,
    ft_to_m,
    mph_to_m_s,
    rolls_to_rad,
)
from fit.present.atomic import write_text_atomic
from fit.present.model_report import history_csv, model_json, model_rows, model_text
from fit.table3.recompute import published_inputs
from rollover_ros.commands.arg_types import number_in, output_file
from rollover_ros.commands.log import log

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
    p.add_argument("--history", metavar="OUT.csv", type=output_file,
                   help="write the time history v, d, ω, θ and the phase (SI columns) to a CSV")
    p.add_argument("--dt", type=number_in(1e-4, 1.0, " s"), default=0.01, metavar="S",
                   help="time step of --history in s (1e-4–1; default 0.01)")
    p.add_argument("--plot", metavar="OUT.png", type=output_file,
                   help="draw speed, roll rate and sliding velocity v − ω·r vs time, phases "
                        "shaded (PNG)")
    p.set_defaults(run=run)


def _params(args: argparse.Namespace) -> RolloverParams:
    values = published_inputs(args.test) if args.test else {}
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


def run(args: argparse.Namespace) -> int:
    """Solve and print. Raises RolloverError (ModelError) for inputs outside the model."""
    params = _params(args)
    sol = solve(params)
    rows = model_rows(sol)
    if args.json:
        print(model_json(params, rows))
    else:
        print(model_text(params, rows, f"test {args.test.upper()} of Table 3, " if args.test
                         else ""))
    if args.history:
        write_text_atomic(args.history, history_csv(sol, args.dt))
        log.info(f"wrote {args.history}")
    if args.plot:
        from fit.present.figures import model_figure, save_png

        title = f"Test {args.test.upper()} (Table 3 parameters)" if args.test else "Model"
        save_png(model_figure(sol, title), args.plot)
        log.info(f"wrote {args.plot}")
    return 0
