"""``rollover speed``: the trip speed from scene evidence, with an interval."""

from __future__ import annotations

import argparse
import math
from typing import Any

from fit.errors import RolloverError
from fit.model.units import deg_to_rad, ft_to_m, rolls_to_rad
from fit.present.atomic import write_text_atomic
from rollover_ros.commands.arg_types import number_in, output_file
from rollover_ros.commands.log import log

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
    p.add_argument("--json", action="store_true",
                   help="print the result (or with --validate, every test's) as JSON")
    p.add_argument("--plot", metavar="OUT.png", type=output_file,
                   help="tornado chart of what drives the answer")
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


def run(args: argparse.Namespace) -> int:
    """Estimate (or validate) and print. Raises SpeedError for invalid evidence."""
    from fit.inference.speed import estimate
    from fit.model.paper import published_tests
    from fit.model.priors import Priors
    from fit.present.speed_report import estimate_json, estimate_text

    if args.validate:
        return _validate(args)
    evidence = _evidence(args)
    if args.surface is None:
        raise RolloverError("give the surface: --surface pavement or --surface dirt")
    priors = Priors.from_tests(published_tests(), args.surface.lower())
    est = estimate(evidence, priors, draws=args.draws, seed=args.seed)
    if args.json:
        print(estimate_json(est, priors))
    else:
        print(estimate_text(est, priors))
    if args.plot:
        from fit.present.figures import save_png
        from fit.present.speed_figures import tornado_figure

        save_png(tornado_figure(est, evidence, args.surface.lower()), args.plot)
        log.info(f"wrote {args.plot}")
    return 0


def _validate(args: argparse.Namespace) -> int:
    from fit.inference.speed import validate
    from fit.present.speed_report import validation_markdown
    from rollover_ros.commands.progress import progress

    with progress(12, "leave-one-out over Table 3") as step:
        rows = validate(draws=args.draws, seed=args.seed, done=step)
    if args.json:
        from fit.present.json_out import dumps, rollover_version

        print(dumps({"rollover_version": rollover_version(), "tests": [
            {"test_id": v.test_id, "surface": v.surface, "v0_table3_m_s": v.v0_true_m_s,
             "v0_median_m_s": v.estimate.median_m_s,
             "v0_interval90_m_s": list(v.estimate.interval_m_s), "covered": v.covered,
             "slide_to_stop_median_m_s": v.estimate.slide_to_stop_median_m_s,
             "slide_to_stop_interval90_m_s": list(v.estimate.slide_to_stop_interval_m_s)}
            for v in rows]}))
        return 0
    text = validation_markdown(rows)
    if args.markdown:
        write_text_atomic(args.markdown, text)
        log.info(f"wrote {args.markdown}")
    print(text, end="")
    return 0


