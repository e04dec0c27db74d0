"""``rollover fit``: fit the model to one test's data."""

from __future__ import annotations

import argparse

from fit.model.units import G_PAPER_M_S2, G_STANDARD_M_S2
from rollover_ros.commands.arg_types import output_file
from rollover_ros.commands.ingest_cmd import FORMATS, add_input_options, read_and_warn
from rollover_ros.commands.log import log

HELP = "fit the model to one test (f_s, h1, h2), with R², intervals and figures"
DESCRIPTION = """\
Fit the pseudo-cylindrical model to one test: a record (.mcap from rollover ingest), a bag,
a video-analysis folder, or raw inputs as for 'rollover ingest'. Prints the fitted f_s, h1
and h2, every quantity of the paper's Table 3, R² (translation) and R² (rotation) with the data
each used, and the constant-deceleration (slide-to-stop) baseline; paper units and SI.

As the paper: the inputs r, k, v0, ω0, θ0, t1 come from the record; f_s, h1, h2 are fitted so
that the model gives the measured rest distance and total roll angle exactly, maximising the
mean of the two R². Flagged samples (clipped, failed, after trip) are left out. Where one
sliding segment cannot describe the roll rate (it falls after first contact), the sliding phase
is fitted in two parts (--segments auto, the default) and the output says so.

--uncertainty adds 90 % intervals (a bootstrap of residuals and inputs) and the effect of a
±8 % trip-speed error.

""" + FORMATS


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("fit", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    p.add_argument("--segments", default="auto", choices=("auto", "1", "2", "3"),
                   help="sliding segments (default auto: 1, or 2 where 1 cannot describe "
                        "the data)")
    p.add_argument("--g", choices=("standard", "paper"), default="standard",
                   help="gravity: standard 9.80665 m/s² (default) or the paper's 32.2 ft/s²")
    p.add_argument("--uncertainty", action="store_true",
                   help="90 %% intervals (bootstrap) and the ±8 %% trip-speed effect")
    p.add_argument("--replicates", type=int, default=200, metavar="N",
                   help="bootstrap replicates (default 200)")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the fit as JSON")
    p.add_argument("--plot", metavar="OUT.png", type=output_file,
                   help="draw distance, speed, roll rate or angle and v − ω·r: data and fit")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Fit and print. Raises RolloverError (IngestError, FitError) for bad input."""
    from fit.inference.setup_fit import fit_uncertainty
    from fit.present.fit_report import fit_document, format_fit
    from ingest.fit_setup import fit_record

    record = read_and_warn(args)
    segments = "auto" if args.segments == "auto" else int(args.segments)
    g = G_PAPER_M_S2 if args.g == "paper" else G_STANDARD_M_S2
    tf = fit_record(record, segments, g)  # type: ignore[arg-type]
    intervals = trip = None
    if args.uncertainty:
        intervals, trip = fit_uncertainty(tf, args.replicates, args.seed)
    if args.json:
        from fit.present.json_out import dumps

        print(dumps(fit_document(tf, record.synthetic, intervals, trip)))
    else:
        if record.synthetic:
            print(f"[test {record.test_id} holds SYNTHETIC data]")
        print(format_fit(tf, intervals, trip))
    if args.plot:
        from fit.present.figures import save_png
        from fit.present.fit_figures import fit_figure
        from ingest.fit_setup import figure_marks

        save_png(fit_figure(tf, record.synthetic, intervals, figure_marks(record, tf)),
                 args.plot)
        log.info(f"wrote {args.plot}")
    return 0
