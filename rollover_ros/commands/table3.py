"""``rollover table3``: Table 3 of the paper, recomputed and compared."""

from __future__ import annotations

import argparse
import sys

from fit.atomic import write_text_atomic
from fit.errors import RolloverError
from fit.table3 import ave_sd, reproduce_all
from fit.table3_report import format_table, table_csv

HELP = "reproduce the paper's Table 3 and compare it with the published one"
DESCRIPTION = """\
Reproduce Table 3 of Funk et al. (SAE 2012-01-0605) and print it beside the published table,
in the paper's units (ft, s, mph, deg, deg/s, deg/s², rolls, g; g = 32.2 ft/s² as in the paper),
with the relative difference of every cell and the "Ave ± SD" column.

--from-paper: every derived row (t2, tf, ω2, v2, θ1, θ2, θf, d1, d2, df, a1, a2, a_overall,
α1, α2, h/r, t2/tf, θ2/θf, d2/df) is computed by the model from the paper's own printed inputs
(r, k, v0, ω0, θ0, t1) and fitted parameters (f_s, h1, h2). S0's two-part sliding phase has an
unprinted split time, solved so that its t2 equals the printed one. Cells outside tolerance are
marked '!' and explained: whether the printed inputs, within their rounding, can give the
printed value.
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("table3", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--from-paper", action="store_true",
                   help="compute the derived rows from the paper's printed inputs and "
                        "parameters (no test data needed)")
    p.add_argument("--csv", metavar="OUT",
                   help="write the computed table as CSV instead: one row per test, the "
                        "column names of the paper's table2_table3.csv, inputs copied as "
                        "printed ('-' for standard output)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print or write the reproduced table. Raises RolloverError if the inputs cannot be used."""
    if not args.from_paper:
        raise RolloverError(
            "fitting the test records in bags/ is not built yet; use --from-paper to recompute "
            "Table 3 from the paper's printed inputs and parameters"
        )
    reps = reproduce_all()
    if args.csv is not None:
        text = table_csv(reps)
        if args.csv == "-":
            sys.stdout.write(text)
        else:
            write_text_atomic(args.csv, text)
            print(f"wrote {args.csv}: {len(reps)} tests", file=sys.stderr)
        return 0
    print(format_table(reps, ave_sd(reps)))
    return 0
