"""``rollover speed``: the trip speed from scene evidence, with an interval."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from fit.errors import RolloverError
from fit.model.units import deg_to_rad, ft_to_m, m_s_to_mph, rolls_to_rad
from fit.present.atomic import write_text_atomic
from rollover_ros.commands.arg_types import number_in

HELP = "estimate the trip speed from rest distance, number of rolls, vehicle and surface"
DESCRIPTION = """\
Estimate the speed at roll initiation (trip speed, v0) from scene evidence: the distance from
the end of the tire marks to the rest position, the number of rolls, the vehicle and the
surface, under the pseudo-cylindrical model (Funk et al., SAE 2012-01-0605). Prints the
posterior median and 90 % interval (importance sampling; priors for the unknowns f_s, h1/r,
h2/r, ω0, θ0, t1 from the paper's Table 3 population, f_s by surface; see docs/speed.md),
the slide-to-stop answer v = √(2·f·g·d) with Table 3's overall drag factor 0.41 ± 0.07 g beside
it, and what drives the interval (--plot draws it as a tornado chart).

Example:  rollover speed --distance-ft 150 --rolls 4.5 --r-ft 3.6 --k-ft 2.25 --surface dirt
          rollover speed --validate --markdown docs/speed_validation.md
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("speed", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    d = p.add_mutually_exclusive_group()
    d.add_argument("--distance-ft", type=float, help="trip point to rest, ft")
    d.add_argument("--distance-m", type=float, help="trip point to rest, m")
    p.add_argument("--rolls", type=float, help="number of rolls (total roll angle / 360°); "
                   "omit if unknown (a wider interval)")
    r = p.add_mutually_exclusive_group()
    r.add_argument("--r-ft", type=float, help="effective radius r = (H + W)/π, ft")
    r.add_argument("--r-m", type=float, help="effective radius, m")
    r.add_argument("--hw-ft", type=float, nargs=2, metavar=("H", "W"),
                   help="overall height and width, ft")
    r.add_argument("--hw-m", type=float, nargs=2, metavar=("H", "W"),
                   help="overall height and width, m")
    kk = p.add_mutually_exclusive_group()
    kk.add_argument("--k-ft", type=float, help="roll radius of gyration, ft")
    kk.add_argument("--k-m", type=float, help="roll radius of gyration, m")
    p.add_argument("--surface", help="surface slid on: pavement or dirt")
    p.add_argument("--time-s", type=float, help="total rollover time (trip to rest), s")
    p.add_argument("--roll-rate-deg-s", type=float, nargs=2, metavar=("RATE", "AT_S"),
                   help="a roll rate (deg/s) at a time from roll initiation (s)")
    p.add_argument("--trip-angle-deg", type=float, help="roll angle at roll initiation, deg")
    p.add_argument("--first-contact-s", type=float,
                   help="first ground contact, s after roll initiation")
    p.add_argument("--draws", type=number_in(1000, 5_000_000, "", whole=True), default=400_000,
                   help="prior draws (1000–5000000; default 400000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="tornado chart of what drives the answer")
    p.add_argument("--validate", action="store_true",
                   help="leave-one-out check on the 12 Table 3 tests instead of an estimate")
    p.add_argument("--markdown", metavar="OUT.md", help="with --validate: write the table")
    p.set_defaults(run=run)


def _evidence(args: argparse.Namespace) -> Any:
    from fit.errors import SpeedError
    from fit.inference.speed import Evidence

    if args.distance_ft is None and args.distance_m is None:
        raise SpeedError("give the rest distance: --distance-ft or --distance-m")
    given, unit = ((args.distance_ft, "ft") if args.distance_ft is not None
                   else (args.distance_m, "m"))
    if not given > 0:  # said in the unit given (NaN fails too)
        raise SpeedError(f"the rest distance must be > 0, got {given:g} {unit}")
    distance = ft_to_m(given) if unit == "ft" else given
    if args.r_ft is not None:
        r = ft_to_m(args.r_ft)
    elif args.r_m is not None:
        r = args.r_m
    elif args.hw_ft is not None:
        r = ft_to_m(sum(args.hw_ft)) / math.pi
    elif args.hw_m is not None:
        r = sum(args.hw_m) / math.pi
    else:
        raise SpeedError("give the vehicle: --r-ft, --r-m, --hw-ft H W or --hw-m H W")
    k = ft_to_m(args.k_ft) if args.k_ft is not None else args.k_m
    if k is None:
        raise SpeedError("give the vehicle's roll radius of gyration: --k-ft or --k-m")
    rolls = args.rolls
    if rolls is not None and not rolls > 0:
        raise SpeedError(f"the number of rolls must be > 0, got {rolls:g}")
    rate = None
    if args.roll_rate_deg_s is not None:
        rate = (deg_to_rad(args.roll_rate_deg_s[0]), args.roll_rate_deg_s[1])
    return Evidence(distance_m=distance, thetaf_rad=None if rolls is None else rolls_to_rad(rolls),
                    r_m=r, k_m=k, tf_s=args.time_s, roll_rate=rate,
                    theta0_rad=None if args.trip_angle_deg is None
                    else deg_to_rad(args.trip_angle_deg),
                    t1_s=args.first_contact_s)


def _spread(item: tuple[str, tuple[float, float]]) -> float:
    a, b = item[1]
    return abs(b - a) if math.isfinite(a) and math.isfinite(b) else 0.0


def _opt_mph(x: float) -> str:
    """A speed in mph, or '—' where too few draws fall in that tenth to say."""
    return f"{m_s_to_mph(x):6.1f}" if math.isfinite(x) else "     —"


def _mph(x: float) -> str:
    return f"{m_s_to_mph(x):.1f} mph ({x:.2f} m/s)"


def run(args: argparse.Namespace) -> int:
    """Estimate (or validate) and print. Raises SpeedError for invalid evidence."""
    from fit.inference.speed import estimate
    from fit.model.paper import published_tests
    from fit.model.priors import Priors

    if args.validate:
        return _validate(args)
    evidence = _evidence(args)
    if args.surface is None:
        raise RolloverError("give the surface: --surface pavement or --surface dirt")
    priors = Priors.from_tests(published_tests(), args.surface.lower())
    est = estimate(evidence, priors, draws=args.draws, seed=args.seed)
    if args.json:
        print(json.dumps({
            "v0_median_m_s": est.median_m_s, "v0_interval90_m_s": list(est.interval_m_s),
            "v0_median_mph": m_s_to_mph(est.median_m_s),
            "v0_interval90_mph": [m_s_to_mph(x) for x in est.interval_m_s],
            "slide_to_stop_median_m_s": est.slide_to_stop_median_m_s,
            "slide_to_stop_interval90_m_s": list(est.slide_to_stop_interval_m_s),
            "draws": est.draws, "effective_draws": est.effective_draws,
            "sensitivity_median_m_s": {k: list(v) for k, v in est.sensitivity.items()},
            "priors_from": list(priors.tests), "surface": priors.surface,
        }, indent=2, ensure_ascii=False))
    else:
        lo, hi = est.interval_m_s
        s_lo, s_hi = est.slide_to_stop_interval_m_s
        print(f"Trip speed (pseudo-cylindrical model, priors from Table 3, {priors.surface}):")
        print(f"  median {_mph(est.median_m_s)}; 90 % interval {m_s_to_mph(lo):.1f} to "
              f"{m_s_to_mph(hi):.1f} mph ({est.effective_draws:.0f} effective of {est.draws} "
              "draws)")
        print(f"Slide to stop, f = {priors.drag_mean:.2f} ± {priors.drag_sd:.2f} g (Table 3 "
              f"overall drag factor): median {_mph(est.slide_to_stop_median_m_s)}; 90 % "
              f"interval {m_s_to_mph(s_lo):.1f} to {m_s_to_mph(s_hi):.1f} mph")
        print("What drives the interval: median v0 with each unknown in its lowest / highest "
              "tenth of the prior:")
        for name, (a, b) in sorted(est.sensitivity.items(), key=_spread, reverse=True):
            print(f"  {name:<5} {_opt_mph(a)} / {_opt_mph(b)} mph")
    if args.plot:
        _tornado(est, args.plot)
    return 0


def _tornado(est: Any, path: str) -> None:
    from matplotlib.figure import Figure

    from fit.present.figures import save_png

    items = sorted(est.sensitivity.items(), key=_spread)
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
    save_png(fig, path)
    print(f"wrote {path}", file=sys.stderr)


def _validate(args: argparse.Namespace) -> int:
    import numpy as np

    from fit.inference.speed import validate

    rows = validate(draws=args.draws, seed=args.seed)
    lines = ["| test | surface | Table 3 v0 (mph) | model median (mph) | model 90 % interval "
             "(mph) | covered | slide-to-stop median (mph) | slide-to-stop 90 % (mph) |",
             "|---|---|---|---|---|---|---|---|"]
    err_model, err_sts = [], []
    for v in rows:
        e = v.estimate
        lo, hi = e.interval_m_s
        s_lo, s_hi = e.slide_to_stop_interval_m_s
        truth = m_s_to_mph(v.v0_true_m_s)
        err_model.append(abs(m_s_to_mph(e.median_m_s) - truth))
        err_sts.append(abs(m_s_to_mph(e.slide_to_stop_median_m_s) - truth))
        lines.append(f"| {v.test_id} | {v.surface} | {truth:.0f} | {m_s_to_mph(e.median_m_s):.1f}"
                     f" | {m_s_to_mph(lo):.1f} – {m_s_to_mph(hi):.1f} | "
                     f"{'yes' if v.covered else 'no'} | "
                     f"{m_s_to_mph(e.slide_to_stop_median_m_s):.1f} | {m_s_to_mph(s_lo):.1f} – "
                     f"{m_s_to_mph(s_hi):.1f} |")
    covered = sum(v.covered for v in rows)
    s_cov = sum(v.estimate.slide_to_stop_interval_m_s[0] <= v.v0_true_m_s
                <= v.estimate.slide_to_stop_interval_m_s[1] for v in rows)
    summary = [
        "",
        f"Model: the 90 % interval covers the table's v0 in {covered} of {len(rows)} tests; "
        f"median absolute error {np.median(err_model):.1f} mph.",
        f"Slide to stop (f from the other 11 tests): covers {s_cov} of {len(rows)}; median "
        f"absolute error {np.median(err_sts):.1f} mph.",
    ]
    text = "\n".join(lines + summary) + "\n"
    if args.markdown:
        write_text_atomic(args.markdown, text)
        print(f"wrote {args.markdown}", file=sys.stderr)
    print(text, end="")
    return 0
