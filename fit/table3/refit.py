"""Table 3 reproduced by fitting the tests and set beside the paper's.

Each test's setup (the fitter's inputs and data; `ingest.fit_setup.fit_bags` makes them from
the records in bags/) is fitted (`fit.inference.setup_fit.fit_setup`, sliding segments chosen
automatically) with the paper's g; every parameter, R² and derived row is compared with the
printed value: f_s within 0.05, h1 and h2 within 0.15 ft, R² no more than 0.05 below the
published, every other row within 5 % (or the printed value's rounding, as for the
reproduction from the paper). The fitter sees only the setups; the published numbers are used
only here, to compare.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.errors import FitError
from fit.inference.setup_fit import FitSetup, TestFit, fit_setup, fit_uncertainty
from fit.inference.uncertainty import (
    Intervals,
    TripSpeedEffect,
    f_s,
    h1_m,
    h2_m,
)
from fit.model import Solution
from fit.model.paper import PublishedTest, published_tests
from fit.model.units import m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.table3.recompute import (
    D1_ALLOWANCE_FT,
    DERIVED,
    RATIO_ALLOWANCE,
    Cell,
    Quantity,
    Reproduction,
)

FloatArray = npt.NDArray[np.float64]

REL_TOL = 0.05
F_S_TOL = 0.05
H_TOL_FT = 0.15
R2_TOL = 0.05


def _not_of_solution(sol: Solution) -> FloatArray:
    """R² is not a property of the solution: `_cells` takes it from the fit."""
    return np.full(sol.shape, np.nan)


PARAMETERS: tuple[Quantity, ...] = (
    Quantity("f_s", "f_s", "", f_s, F_S_TOL),
    Quantity("h1_ft", "h1", "ft", lambda s: m_to_ft(h1_m(0)(s)), H_TOL_FT),
    Quantity("h1b_ft", "h1 (part 2)", "ft", lambda s: m_to_ft(h1_m(1)(s)), H_TOL_FT),
    Quantity("h2_ft", "h2", "ft", lambda s: m_to_ft(h2_m(s)), H_TOL_FT),
    Quantity("R2_trans", "R² (trans)", "", _not_of_solution, R2_TOL, lower_only=True),
    Quantity("R2_rot", "R² (rot)", "", _not_of_solution, R2_TOL, lower_only=True),
)
INPUTS: tuple[Quantity, ...] = (
    Quantity("v0_mph", "v0 (input)", "mph", lambda s: m_s_to_mph(s.v0_m_s)),
    Quantity("omega0_deg_s", "ω0 (input)", "deg/s", lambda s: rad_to_deg(s.omega0_rad_s)),
    Quantity("theta0_rolls", "θ0 (input)", "rolls", lambda s: rad_to_rolls(s.theta0_rad),
             RATIO_ALLOWANCE),
    Quantity("t1_s", "t1 (input)", "s", lambda s: s.t1_s, RATIO_ALLOWANCE),
)
ROWS: tuple[Quantity, ...] = (*PARAMETERS, *DERIVED, *INPUTS)
"""Every row of the fitted table, in order."""


@dataclass(frozen=True)
class FittedTest:
    """One record fitted, with its comparison cells (and intervals where computed)."""

    test: PublishedTest
    fit: TestFit
    reproduction: Reproduction
    intervals: Intervals | None
    trip: TripSpeedEffect | None


def _cells(test: PublishedTest, tf: TestFit, intervals: Intervals | None) -> tuple[Cell, ...]:
    sol = tf.point.solution
    cells = []
    for q in ROWS:
        if q.column not in test.numbers:
            continue
        printed = test.numbers[q.column]
        if q.column in ("R2_trans", "R2_rot"):
            value = tf.point.r2_trans if q.column == "R2_trans" else tf.point.r2_rot
            if value is None:
                continue
            lo = hi = value
        else:
            try:
                value = float(np.ravel(q.get(sol))[0])
            except IndexError:  # a second sliding part the fit does not have
                continue
            lo, hi = intervals.interval(q.get) if intervals is not None else (value, value)
        if q.column in ("h1_over_r", "h1b_over_r", "h2_over_r"):
            tol = H_TOL_FT / test.value("r_ft")  # parameters too: h's tolerance over r
        elif q in PARAMETERS or q.allowance == D1_ALLOWANCE_FT:
            tol = q.allowance
        else:
            tol = max(REL_TOL * abs(printed.value), q.allowance)
        cells.append(Cell(test_id=test.test_id, quantity=q, printed=printed.text,
                          published=printed.value, computed=value, lo=lo, hi=hi,
                          tolerance=tol, half_digit=printed.half_digit))
    return tuple(cells)


def fit_table3(setups: Mapping[str, FitSetup], uncertainty: bool = False,
               replicates: int = 200, done: Callable[[str], object] | None = None
               ) -> list[FittedTest]:
    """Fit each test of Table 3 from its setup (by test id, in the table's order; made with
    the paper's g), compare with the printed table, with 90 % intervals and the trip-speed
    effect where ``uncertainty``; ``done(test_id)`` is called as each test is fitted (for
    progress).

    Raises:
        FitError: a setup cannot be fitted, or a test id not in Table 3.
    """
    known = {t.test_id: t for t in published_tests()}
    unknown = sorted(set(setups) - set(known))
    if unknown:
        raise FitError(f"not tests of Table 3: {', '.join(unknown)}")
    out = []
    for test in published_tests():
        if test.test_id not in setups:
            continue
        tf = fit_setup(setups[test.test_id])
        intervals = trip = None
        if uncertainty:
            n = replicates if tf.point.segments == 1 else max(20, replicates // 5)
            intervals, trip = fit_uncertainty(tf, n)
        split = (float(np.ravel(tf.point.solution.segment_start_s)[1])
                 if tf.point.segments > 1 else None)
        rep = Reproduction(test=test, solution=tf.point.solution, split_s=split,
                           cells=_cells(test, tf, intervals))
        out.append(FittedTest(test, tf, rep, intervals, trip))
        if done is not None:
            done(test.test_id)
    return out


def fitted_notes(fitted: Sequence[FittedTest]) -> list[str]:
    """Notes under the fitted table: tolerances, data used, cells outside, baselines."""
    notes = ["Notes",
             f"- Tolerance: f_s ±{F_S_TOL}, h1 and h2 ±{H_TOL_FT} ft (h/r: that over r), R² at "
             f"most {R2_TOL} below the published, every other row {100 * REL_TOL:.0f} % "
             f"(±{D1_ALLOWANCE_FT:g} ft for d1, ±{RATIO_ALLOWANCE:g} for values printed to "
             "0.01); the inputs are the record's.",
             "- The records are SYNTHETIC, made from Table 3 itself (bags/README.md): agreement "
             "shows the fitter recovers what went in, not that the model is right."]
    bad = [c for f in fitted for c in f.reproduction.cells if not c.within_tolerance]
    total = sum(len(f.reproduction.cells) for f in fitted)
    notes.append(f"- Cells outside tolerance: {len(bad)} of {total}.")
    for c in bad:
        notes.append(f"  ! {c.test_id} {c.quantity.label}: printed {c.printed}, fitted "
                     f"{c.computed:.4g} ({100 * c.rel_diff:+.1f} %)")
    if any(c.quantity.column == "theta1_rolls" for c in bad):
        notes.append("    (θ1 = θ0 + ω0·t1 follows from the inputs alone; the paper's printed θ1 "
                     "disagrees with its own θ0, ω0 and t1: docs/table3.md)")
    notes.append("- Data each R² used, and the constant-deceleration (slide-to-stop) baseline "
                 "R² (translation, rotation):")
    for f in fitted:
        s = f.fit.setup
        base = ", ".join("—" if v is None else f"{v:.2f}"
                         for v in (f.fit.baseline_r2_trans, f.fit.baseline_r2_rot))
        notes.append(f"  {s.test_id}: trans {s.trans.kind if s.trans else '—'} "
                     f"({s.trans.t_s.size if s.trans else 0}), rot "
                     f"{s.rot.kind if s.rot else '—'} ({s.rot.t_s.size if s.rot else 0}); "
                     f"{f.fit.point.segments} segment(s); baseline {base}")
        for note in f.fit.notes:
            notes.append(f"    {note}")
    if any(f.intervals is not None for f in fitted):
        notes.append("- 90 % intervals: bootstrap of residuals and inputs "
                     "(`rollover fit RECORD --uncertainty` prints them per test).")
    return notes
