"""``rollover table3``: Table 3 of the paper, recomputed or refitted, and compared."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from fit.present.atomic import write_text_atomic
from fit.present.table3_report import format_table, interval_notes, table_csv
from fit.table3.recompute import ave_sd, reproduce_all
from rollover_ros.commands.arg_types import output_file
from rollover_ros.commands.log import log

if TYPE_CHECKING:
    from fit.table3.recompute import Reproduction
    from fit.table3.refit import FittedTest

HELP = "reproduce the paper's Table 3 (by fitting bags/ or from its numbers) and compare"
DESCRIPTION = """\
Reproduce Table 3 of Funk et al. (SAE 2012-01-0605) and print it beside the published table,
in the paper's units (ft, s, mph, deg, deg/s, deg/s², rolls, g; g = 32.2 ft/s² as in the paper),
with the relative difference of every cell and the "Ave ± SD" column.

Default: fit every test record in --bags (bags/<ID>.mcap, the SYNTHETIC sample data) with the
constrained fitter (as 'rollover fit') and compare the fitted f_s, h1, h2, R² and every derived
row with the printed ones; notes give the data each R² used and the constant-deceleration
baseline. --uncertainty adds 90 % intervals and the ±8 % trip-speed effect per test.

--from-paper: compute every derived row from the paper's own printed inputs (r, k, v0, ω0, θ0,
t1) and fitted parameters (f_s, h1, h2), no data needed. S0's two-part sliding phase has an
unprinted split time, solved so that its t2 equals the printed one. Cells outside tolerance
are marked '!' and explained.
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("table3", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--from-paper", action="store_true",
                   help="compute the derived rows from the paper's printed inputs and "
                        "parameters (no test data needed)")
    p.add_argument("--bags", default="bags", metavar="DIR",
                   help="folder of the test records to fit (default: bags)")
    p.add_argument("--json", action="store_true",
                   help="print every cell as JSON: printed, computed, 90 %% interval, "
                        "tolerance, within it or not")
    p.add_argument("--csv", metavar="OUT", type=output_file,
                   help="write the computed table as CSV instead: one row per test, the "
                        "column names of the paper's table2_table3.csv ('-' for standard "
                        "output)")
    p.add_argument("--figures", metavar="DIR",
                   help="with fitting: write a figure per test and the across-test figures "
                        "(a vs α per phase, pavement vs dirt) as PNG into DIR")
    p.add_argument("--uncertainty", action="store_true",
                   help="with fitting: 90 %% intervals (bootstrap) and the ±8 %% trip-speed "
                        "effect")
    p.set_defaults(run=run)


def _emit_csv(text: str, target: str, n: int) -> None:
    if target == "-":
        sys.stdout.write(text)
    else:
        write_text_atomic(target, text)
        log.info(f"wrote {target}: {n} tests")


def run(args: argparse.Namespace) -> int:
    """Print or write the reproduced table. Raises RolloverError for unusable inputs."""
    if args.from_paper:
        reps = reproduce_all()
        if args.json:
            print(_json(reps, "paper", synthetic=False, intervals=False))
            return 0
        if args.csv is not None:
            _emit_csv(table_csv(reps), args.csv, len(reps))
        else:
            print(format_table(reps, ave_sd(reps)))
        return 0
    from fit.table3.refit import ROWS, fitted_notes
    from ingest.fit_setup import fit_bags
    from rollover_ros.commands.progress import progress

    with progress(12, "fitting Table 3" + (" with intervals" if args.uncertainty else "")) as step:
        fitted = fit_bags(args.bags, uncertainty=args.uncertainty, done=step)
    fitted_reps = [f.reproduction for f in fitted]
    if args.json:
        print(_json(fitted_reps, f"fitted: {args.bags}", synthetic=_synthetic(args.bags),
                    intervals=args.uncertainty))
    elif args.csv is not None:
        _emit_csv(table_csv(fitted_reps, intervals=args.uncertainty,
                            synthetic=_synthetic(args.bags)), args.csv, len(fitted_reps))
    else:
        notes = fitted_notes(fitted)
        if args.uncertainty:
            notes += interval_notes(fitted)
        print(format_table(fitted_reps, ave_sd(fitted_reps),
                           title=(f"reproduced by fitting the test records in {args.bags}/ "
                                  "(SYNTHETIC data), g = 32.2 ft/s².",
                                  "pub = printed in the paper; model = fitted here; Δ% = "
                                  "(model − pub)/|pub|; ! = outside tolerance (see notes)."),
                           quantities=ROWS, notes=notes, inputs_section=False))
    if args.figures:
        _figures(fitted, Path(args.figures), bool(_synthetic(args.bags)))
    return 0


def _figures(fitted: Sequence[FittedTest], folder: Path, synthetic: bool) -> None:
    from fit.present.figures import save_png
    from fit.present.fit_figures import table3_figures

    figures = table3_figures(fitted, synthetic)
    folder.mkdir(parents=True, exist_ok=True)
    for name, figure in figures.items():
        save_png(figure, folder / name)
    log.info(f"wrote {len(figures)} figures to {folder}")


def _synthetic(folder: str) -> bool | None:
    """Whether every record in ``folder`` says it holds synthetic data (None: cannot tell)."""
    import json

    from ingest.errors import IngestError
    from ingest.mcap_record import RECORD_KEY, custom_data

    flags = []
    for path in sorted(Path(folder).glob("*.mcap")):
        try:
            flags.append(bool(json.loads(custom_data(path)[RECORD_KEY]).get("synthetic")))
        except (IngestError, KeyError, ValueError):
            return None
    return all(flags) if flags else None


def _json(reps: Sequence[Reproduction], source: str, synthetic: bool | None,
          intervals: bool) -> str:
    """The reproduced cells as a strict JSON document, in the paper's units; the 90 %
    interval where ``intervals`` (else null)."""
    from fit.present.json_out import dumps, rollover_version

    return dumps({
        "rollover_version": rollover_version(), "source": source,
        "synthetic": synthetic,
        "tests": {rep.test.test_id: {c.quantity.column: {
            "unit": c.quantity.unit, "printed": c.printed, "published": c.published,
            "computed": c.computed, "lo90": c.lo if intervals else None,
            "hi90": c.hi if intervals else None, "tolerance": c.tolerance,
            "within_tolerance": c.within_tolerance} for c in rep.cells} for rep in reps}})
