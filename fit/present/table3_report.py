"""Text and CSV presentation of the Table 3 reproduction (`fit.table3.recompute`) and of a
refit's intervals (`interval_notes`); strings only, no I/O."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from fit.model.paper import CITATION, columns
from fit.table3.recompute import (
    AVE_SD_RULE,
    D1_ALLOWANCE_FT,
    DERIVED,
    RATIO_ALLOWANCE,
    REL_TOL_SINGLE,
    REL_TOL_SPLIT,
    AveSd,
    Cell,
    Quantity,
    Reproduction,
)

_LABEL_W = 18
_COL_W = 8

if TYPE_CHECKING:
    from fit.table3.refit import FittedTest


def _fmt(x: float, printed: str) -> str:
    """A computed value with one digit more than the printed one."""
    decimals = len(printed.partition(".")[2]) + 1
    return f"{x:.{decimals}f}"


def _row(label: str, cells: Sequence[str], ave: str) -> str:
    return f"{label:<{_LABEL_W}}" + "".join(f"{c:>{_COL_W}}" for c in cells) + f"  {ave}"


FROM_PAPER_TITLE = (
    "recomputed from its printed inputs (r, k, v0, ω0, θ0, t1) and fitted parameters "
    "(f_s, h1, h2), g = 32.2 ft/s².",
    "pub = printed in the paper; model = this program; Δ% = (model − pub)/|pub|; "
    "! = outside tolerance (see notes).",
)


def format_table(reps: Sequence[Reproduction], ave: Sequence[AveSd],
                 title: Sequence[str] = FROM_PAPER_TITLE,
                 quantities: Sequence[Quantity] = DERIVED,
                 notes: Sequence[str] | None = None, inputs_section: bool = True) -> str:
    """Published and computed Table 3 side by side (paper units), with relative differences,
    the "Ave ± SD" column and notes (by default: those of the reproduction from the paper)."""
    ids = [rep.test.test_id + ("*" if rep.test.two_part_sliding else "") for rep in reps]
    ave_by = {a.column: a for a in ave}
    lines = ["Table 3 of " + CITATION, *title, "", _row("", ids, "Ave ± SD")]
    cells_by = {(c.test_id, c.quantity.column): c for rep in reps for c in rep.cells}
    for q in quantities:
        row_cells = [cells_by.get((rep.test.test_id, q.column)) for rep in reps]
        if not any(row_cells):
            continue
        label = q.label + (f" ({q.unit})" if q.unit else "")
        a = ave_by.get(q.column)
        pub, mod, diff = [], [], []
        for c in row_cells:
            if c is None:
                pub.append("")
                mod.append("")
                diff.append("")
                continue
            pub.append(c.printed)
            mod.append(_fmt(c.computed, c.printed) + ("" if c.within_tolerance else "!"))
            diff.append("=" if c.by_construction else f"{100 * c.rel_diff:+.1f}")
        a_pub, a_mod, a_diff = _ave_texts(a)
        lines += [_row(label, pub, a_pub), _row("  model", mod, a_mod),
                  _row("  Δ%", diff, a_diff)]
    if inputs_section:
        lines += ["", "Inputs and fitted parameters, as printed (Ave ± SD recomputed from "
                  "them):"]
        for column, label in _INPUT_ROWS:
            a = ave_by.get(column)
            texts = [rep.test.texts.get(column, "") for rep in reps]
            pub_ave, mod_ave, _ = _ave_texts(a)
            lines.append(_row(label, [t if t != "NA" else "" for t in texts],
                              f"{pub_ave}   recomputed {mod_ave}" if a else ""))
    lines += ["", *(format_notes(reps) if notes is None else notes)]
    return "\n".join(lines)


_INPUT_ROWS = (
    ("f_s", "f_s"), ("h1_ft", "h1 (ft)"), ("h1b_ft", "h1 part 2 (ft)"), ("h2_ft", "h2 (ft)"),
    ("R2_trans", "R² (trans)"), ("R2_rot", "R² (rot)"), ("r_ft", "r (ft)"), ("k_ft", "k (ft)"),
    ("t1_s", "t1 (s)"), ("omega0_deg_s", "ω0 (deg/s)"), ("theta0_rolls", "θ0 (rolls)"),
    ("v0_mph", "v0 (mph)"),
)


def _ave_texts(a: AveSd | None) -> tuple[str, str, str]:
    """Published and recomputed Ave ± SD, and their relative difference (percent)."""
    if a is None:
        return "", "", ""
    decimals = len(a.published_sd.text.partition(".")[2]) + 1
    pub = f"{a.published_mean.text} ± {a.published_sd.text}"
    mod = f"{a.mean:.{decimals}f} ± {a.sd:.{decimals}f} (n={a.n})"
    diff = f"{100 * (a.mean - a.published_mean.value) / abs(a.published_mean.value):+.1f}"
    return pub, mod, diff


def _tolerance_text() -> str:
    return (
        f"{100 * REL_TOL_SINGLE:.0f} % of the printed value ({100 * REL_TOL_SPLIT:.0f} % for "
        f"S0), or ±{D1_ALLOWANCE_FT:g} ft for d1 (printed in whole feet) and "
        f"±{RATIO_ALLOWANCE:g} for θ1, h/r and the ratios (printed to 0.01), whichever is larger"
    )


def outside_tolerance(reps: Sequence[Reproduction]) -> list[Cell]:
    """Every derived cell whose computed value is outside its tolerance."""
    return [c for rep in reps for c in rep.cells if not c.within_tolerance]


def format_notes(reps: Sequence[Reproduction]) -> list[str]:
    """The notes under the table: S0's split, tolerance, cells outside it, the Ave ± SD rule."""
    notes = ["Notes"]
    for rep in reps:
        if rep.split_s is not None:
            notes.append(
                f"- {rep.test.test_id}*: sliding phase in two parts (one f_s, two h1); the split "
                f"time is not printed and is solved so that t2 = {rep.test.texts['t2_s']} s: "
                f"{rep.split_s:.3f} s ('=' in its t2 column)."
            )
    notes.append("- Tolerance: " + _tolerance_text() + ".")
    single = [c for rep in reps if rep.split_s is None for c in rep.cells]
    split = [c for rep in reps if rep.split_s is not None for c in rep.cells
             if not c.by_construction]
    for name, cells in (("the single-segment tests", single), ("S0", split)):
        if cells:
            w = max(cells, key=lambda c: abs(c.rel_diff))
            notes.append(f"- Largest |Δ| over {name}: {100 * w.rel_diff:+.1f} % "
                         f"({w.test_id} {w.quantity.label}).")
    bad = outside_tolerance(reps)
    notes.append(f"- Cells outside tolerance: {len(bad)} of {len(single) + len(split)}.")
    for c in bad:
        unit = f" {c.quantity.unit}" if c.quantity.unit else ""
        verdict = (
            "consistent with the printed numbers: with every printed input anywhere within its "
            f"rounding the model gives {c.lo:.3f} to {c.hi:.3f}, a range that reaches the printed "
            "value within its rounding"
            if c.within_rounding else
            f"the printed numbers disagree: with every printed input anywhere within its "
            f"rounding the model gives only {c.lo:.3f} to {c.hi:.3f}"
        )
        notes.append(f"  ! {c.test_id} {c.quantity.label}: printed {c.printed}{unit}, model "
                     f"{c.computed:.3f}{unit} ({100 * c.rel_diff:+.1f} %); {verdict}.")
    if any(c.quantity.column == "theta1_rolls" for c in bad):
        notes.append("    (θ1 = θ0 + ω0·t1 depends on printed inputs only: the paper's own "
                     "numbers disagree at their printed values; the model is not bent to fit.)")
    notes.append("- Ave ± SD: " + AVE_SD_RULE + ".")
    notes.append("- R² (trans, rot) are not derived from the printed numbers (they need the test "
                 "data); they are copied into --csv output.")
    return notes


def table_csv(reps: Sequence[Reproduction], intervals: bool = False,
              synthetic: bool | None = False) -> str:
    """One row per test with the column names of the paper's table: inputs copied as printed,
    derived columns holding the computed values (6 significant digits).

    ``intervals``: after them, ``<column>_lo90`` and ``<column>_hi90`` for every fitted
    quantity (the 90 % bootstrap interval, in the column's unit; empty for R², which has
    none, and for a test without the quantity). Last, ``synthetic`` (whether the values come
    from synthetic data: true, false, or empty where that is not known) and
    ``rollover_version``."""
    from fit.present.json_out import rollover_version

    version = rollover_version()
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    cols = list(columns())
    banded = [] if not intervals else list(dict.fromkeys(
        c.quantity.column for rep in reps for c in rep.cells
        if not c.quantity.column.startswith("R2_")))
    writer.writerow(cols + [f"{col}_{end}90" for col in banded for end in ("lo", "hi")]
                    + ["synthetic", "rollover_version"])
    for rep in reps:
        computed = {c.quantity.column: f"{c.computed:.6g}" for c in rep.cells}
        bands = {c.quantity.column: (f"{c.lo:.6g}", f"{c.hi:.6g}") for c in rep.cells}
        row = [computed.get(col, rep.test.texts[col]) for col in cols]
        for col in banded:
            row += list(bands.get(col, ("", "")))
        writer.writerow([*row, "" if synthetic is None else str(synthetic).lower(), version])
    return buf.getvalue()


def interval_notes(fitted: Sequence[FittedTest]) -> list[str]:
    """Notes of the 90 % intervals and the ±8 % trip-speed effect of each fitted test that has
    them, in the paper's units."""
    from fit.present.fit_report import rows

    out = ["- 90 % intervals (bootstrap of residuals and inputs), and the fit with v0 −8 % / "
           "+8 %:"]
    for f in fitted:
        if f.intervals is None or f.trip is None:
            continue
        sol = f.fit.point.solution
        parts = []
        for row in rows(sol):
            if row.key in ("f_s", "h1[0]", "h1[1]", "h2", "t2", "d2", "omega2"):
                lo, hi = sorted(float(row.to_paper(np.array(v)))
                                for v in f.intervals.interval(row.get))
                low = float(row.to_paper(row.get(f.trip.low)))
                high = float(row.to_paper(row.get(f.trip.high)))
                parts.append(f"{row.key} {lo:.3g}–{hi:.3g} {row.paper_unit} "
                             f"({low:.3g}/{high:.3g})".replace("  ", " "))
        out.append(f"  {f.test.test_id}: " + "; ".join(parts))
    return out
