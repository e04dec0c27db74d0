"""Table 3 of Funk et al. (2012) recomputed from its own printed inputs and fitted parameters.

For each test the model is solved with the printed r, k, v0, ω0, θ0, t1, f_s, h1, h2 (the
paper's g = 32.2 ft/s²) and every derived row is compared with the printed value. Test S0 has a
two-part sliding phase whose split time is not printed: it is solved so that the model's t2
equals the printed t2 (so S0's t2 matches by construction).

Because the inputs are printed to 2-3 digits, each derived value is also evaluated over the box
of every printed input anywhere within its rounding (all 2^n corners, one vectorised call): a
cell outside tolerance that the box still reaches is consistent with the printed numbers; one
the box cannot reach means the paper's printed numbers disagree with each other.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fit.errors import ModelError
from fit.model import FloatArray, RolloverParams, Solution, solve
from fit.model.paper import Printed, PublishedTest, published_ave_sd, published_tests
from fit.model.units import (
    G_PAPER_M_S2,
    deg_to_rad,
    ft_to_m,
    m_s_to_mph,
    m_to_ft,
    mph_to_m_s,
    rad_to_deg,
    rad_to_rolls,
    rolls_to_rad,
)

REL_TOL_SINGLE = 0.03
"""Relative tolerance of a derived cell, single-segment tests."""
REL_TOL_SPLIT = 0.05
"""Relative tolerance of a derived cell, tests with a split sliding phase (S0)."""
RATIO_ALLOWANCE = 0.005
"""Absolute allowance for values printed to 0.01 (θ1, h/r, the three ratios)."""
D1_ALLOWANCE_FT = 0.5
"""Absolute allowance for d1, printed in whole feet."""

INPUT_COLUMNS = ("r_ft", "k_ft", "v0_mph", "omega0_deg_s", "theta0_rolls", "t1_s",
                 "f_s", "h1_ft", "h1b_ft", "h2_ft")
"""The printed inputs and fitted parameters the model is evaluated from."""


@dataclass(frozen=True)
class Quantity:
    """A derived row of Table 3: CSV column, label, unit, how to get it from a solution."""

    column: str
    label: str
    unit: str
    get: Callable[[Solution], FloatArray]
    allowance: float = 0.0
    lower_only: bool = False
    """Only a shortfall counts (R²: not more than the tolerance below the published)."""


def _h1(i: int) -> Callable[[Solution], FloatArray]:
    return lambda s: np.asarray(s.params.h1_segments_m()[..., i] / s.r_m)


def _alpha1(i: int) -> Callable[[Solution], FloatArray]:
    return lambda s: rad_to_deg(s.alpha1_rad_s2[..., i])


DERIVED: tuple[Quantity, ...] = (
    Quantity("h1_over_r", "h1/r", "", _h1(0), RATIO_ALLOWANCE),
    Quantity("h1b_over_r", "h1/r (part 2)", "", _h1(1), RATIO_ALLOWANCE),
    Quantity("h2_over_r", "h2/r", "", lambda s: np.asarray(s.params.h2_m) / s.r_m,
             RATIO_ALLOWANCE),
    Quantity("a1_g", "a1", "g", lambda s: s.a1_g),
    Quantity("a2_g", "a2", "g", lambda s: s.a2_g),
    Quantity("a_overall_g", "a_overall", "g", lambda s: s.a_overall_g),
    Quantity("alpha1_deg_s2", "α1", "deg/s²", _alpha1(0)),
    Quantity("alpha1b_deg_s2", "α1 (part 2)", "deg/s²", _alpha1(1)),
    Quantity("alpha2_deg_s2", "α2", "deg/s²", lambda s: rad_to_deg(s.alpha2_rad_s2)),
    Quantity("t2_s", "t2", "s", lambda s: s.t2_s),
    Quantity("tf_s", "tf", "s", lambda s: s.tf_s),
    Quantity("omega2_deg_s", "ω2", "deg/s", lambda s: rad_to_deg(s.omega2_rad_s)),
    Quantity("theta1_rolls", "θ1", "rolls", lambda s: rad_to_rolls(s.theta1_rad),
             RATIO_ALLOWANCE),
    Quantity("theta2_rolls", "θ2", "rolls", lambda s: rad_to_rolls(s.theta2_rad)),
    Quantity("thetaf_rolls", "θf", "rolls", lambda s: rad_to_rolls(s.thetaf_rad)),
    Quantity("v2_mph", "v2", "mph", lambda s: m_s_to_mph(s.v2_m_s)),
    Quantity("d1_ft", "d1", "ft", lambda s: m_to_ft(s.d1_m), D1_ALLOWANCE_FT),
    Quantity("d2_ft", "d2", "ft", lambda s: m_to_ft(s.d2_m)),
    Quantity("df_ft", "df", "ft", lambda s: m_to_ft(s.df_m)),
    Quantity("t2_over_tf", "t2/tf", "", lambda s: s.t2_over_tf, RATIO_ALLOWANCE),
    Quantity("theta2_over_thetaf", "θ2/θf", "", lambda s: s.theta2_over_thetaf,
             RATIO_ALLOWANCE),
    Quantity("d2_over_df", "d2/df", "", lambda s: s.d2_over_df, RATIO_ALLOWANCE),
)
"""Every derived row of Table 3 the model computes, in the table's order."""


@dataclass(frozen=True)
class Cell:
    """One derived cell: printed vs computed (paper units).

    Attributes:
        lo, hi: range of the computed value with every printed input anywhere within its
            rounding.
        tolerance: the absolute tolerance of this cell.
        by_construction: True where the value was used to solve an unprinted parameter
            (S0's t2 fixes its split time), so it matches by construction.
    """

    test_id: str
    quantity: Quantity
    printed: str
    published: float
    computed: float
    lo: float
    hi: float
    tolerance: float
    half_digit: float
    by_construction: bool = False

    @property
    def rel_diff(self) -> float:
        """(computed − published)/|published|."""
        return (self.computed - self.published) / abs(self.published)

    @property
    def within_tolerance(self) -> bool:
        """|computed − published| within the cell's tolerance (for a `lower_only` quantity:
        computed no more than the tolerance below the published value)."""
        if self.quantity.lower_only:
            return self.computed >= self.published - self.tolerance
        return abs(self.computed - self.published) <= self.tolerance

    @property
    def within_rounding(self) -> bool:
        """The printed value is reachable from printed inputs within their rounding."""
        return self.lo - self.half_digit <= self.published <= self.hi + self.half_digit


@dataclass(frozen=True)
class Reproduction:
    """One test recomputed: its cells, the nominal solution, S0's solved split time."""

    test: PublishedTest
    solution: Solution
    split_s: float | None
    cells: tuple[Cell, ...]

    def computed(self, column: str) -> float:
        """The computed value of a derived column (paper units). Raises KeyError."""
        for cell in self.cells:
            if cell.quantity.column == column:
                return cell.computed
        raise KeyError(column)


def _params(values: Mapping[str, FloatArray], split_s: FloatArray | None) -> RolloverParams:
    h1_ft = values["h1_ft"] if split_s is None else np.stack(
        [values["h1_ft"], values["h1b_ft"]], axis=-1)
    return RolloverParams(
        r_m=ft_to_m(values["r_ft"]),
        k_m=ft_to_m(values["k_ft"]),
        v0_m_s=mph_to_m_s(values["v0_mph"]),
        omega0_rad_s=deg_to_rad(values["omega0_deg_s"]),
        theta0_rad=rolls_to_rad(values["theta0_rolls"]),
        t1_s=values["t1_s"],
        f_s=values["f_s"],
        h1_m=ft_to_m(h1_ft),
        h2_m=ft_to_m(values["h2_ft"]),
        split_s=None if split_s is None else split_s[..., np.newaxis],
        g_m_s2=G_PAPER_M_S2,
    )


def solve_split_for_t2(values: Mapping[str, FloatArray], t2_s: FloatArray,
                       iterations: int = 60) -> FloatArray:
    """The split time of a two-part sliding phase that makes the model's t2 equal ``t2_s``.

    Vectorised bisection between t1 and t2 (the model's t2 increases with the split time while
    the first part slows the approach of v to ω·r). Inputs in the paper's units (column names
    of `INPUT_COLUMNS`), times in s.

    Raises:
        ModelError: no split time between t1 and t2 gives that t2.
    """
    t1 = np.asarray(values["t1_s"], dtype=np.float64)
    lo = np.broadcast_to(t1, np.broadcast_shapes(t1.shape, np.shape(t2_s))).copy()
    hi = np.broadcast_to(np.asarray(t2_s, dtype=np.float64), lo.shape).copy()

    def excess(split: FloatArray) -> FloatArray:
        sol = solve(_params(values, split), invalid="mask")
        return np.where(sol.valid, sol.t2_s - t2_s, np.inf)

    eps = 1e-9
    f_lo, f_hi = excess(lo + eps), excess(hi - eps)
    if not (np.all(f_lo < 0) and np.all(f_hi > 0)):
        raise ModelError(
            f"no split time between t1 and t2 = {np.ravel(t2_s)[0]:.4g} s gives that t2 "
            f"(t2 with the split at t1: {np.ravel(f_lo + t2_s)[0]:.4g} s, "
            f"at t2: {np.ravel(f_hi + t2_s)[0]:.4g} s)"
        )
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        below = excess(mid) < 0
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def published_inputs(test_id: str) -> dict[str, list[float]]:
    """The model's inputs and parameters of one test of Table 3, in SI units, as lists by key
    (r, k, v0, omega0, theta0, t1, f_s, h1 (one per sliding segment), h2, and split for S0's
    two-part sliding phase, solved so that its t2 is the printed one).

    Raises:
        ModelError: no test of that ID in Table 3.
    """
    tests = {t.test_id.upper(): t for t in published_tests()}
    test = tests.get(test_id.upper())
    if test is None:
        raise ModelError(f"no test {test_id!r} in Table 3; known: {', '.join(tests)}")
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


def reproduce(test: PublishedTest) -> Reproduction:
    """Recompute every derived row of one test from its printed inputs and parameters.

    Raises:
        ModelError: the printed parameters are outside the model (not the case for Table 3).
    """
    inputs = [c for c in INPUT_COLUMNS if c in test.numbers]
    rounded = list(inputs)
    if test.two_part_sliding:
        rounded.append("t2_s")  # S0's t2 fixes the split time: its rounding counts too
    nominal = np.array([test.value(c) for c in rounded])
    half = np.array([test.numbers[c].half_digit for c in rounded])
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(rounded))))
    grid = np.vstack([nominal, nominal + signs * half])  # row 0: the printed values
    values = {c: grid[:, i] for i, c in enumerate(rounded)}

    split: FloatArray | None = None
    if test.two_part_sliding:
        split = solve_split_for_t2(values, values["t2_s"])
    sol = solve(_params(values, split))
    rel_tol = REL_TOL_SPLIT if test.two_part_sliding else REL_TOL_SINGLE

    cells = []
    for q in DERIVED:
        if q.column not in test.numbers:
            continue
        printed = test.numbers[q.column]
        x = q.get(sol)
        cells.append(Cell(
            test_id=test.test_id, quantity=q, printed=printed.text, published=printed.value,
            computed=float(x[0]), lo=float(x.min()), hi=float(x.max()),
            tolerance=max(rel_tol * abs(printed.value), q.allowance),
            half_digit=printed.half_digit,
            by_construction=test.two_part_sliding and q.column == "t2_s",
        ))
    nominal_sol = solve(_params({c: values[c][0] for c in rounded},
                                None if split is None else split[0]))
    return Reproduction(test=test, solution=nominal_sol,
                        split_s=None if split is None else float(split[0]),
                        cells=tuple(cells))


def reproduce_all() -> tuple[Reproduction, ...]:
    """`reproduce` for each of the paper's 12 tests."""
    return tuple(reproduce(t) for t in published_tests())


@dataclass(frozen=True)
class AveSd:
    """Table 3's "Ave ± SD" for one row: published, and recomputed from the computed values."""

    column: str
    published_mean: Printed
    published_sd: Printed
    mean: float
    sd: float
    n: int
    tests: tuple[str, ...]


SPLIT_EXCLUDED = ("h1_ft", "h1_over_r", "alpha1_deg_s2")
"""Rows whose "Ave ± SD" leaves out the two-part test S0 (it has two values there)."""

AVE_SD_RULE = (
    "mean and sample SD (n − 1) over the 12 tests, except h1, h1/r and α1, which leave S0 out "
    "(11 values). That is the rule the printed column follows: h1 with both S0 values (13) "
    "would give 1.75 ± 0.69 ft, not the printed 1.75 ± 0.59"
)


def ave_sd(reproductions: Sequence[Reproduction]) -> tuple[AveSd, ...]:
    """The "Ave ± SD" column recomputed: derived rows from computed values, inputs as printed.

    The rule is `AVE_SD_RULE`: S0 is left out of the rows in `SPLIT_EXCLUDED`.
    """
    rows = []
    for column, (mean, sd) in published_ave_sd().items():
        reps = [rep for rep in reproductions
                if not (column in SPLIT_EXCLUDED and rep.test.two_part_sliding)]
        arr = np.array([_value(rep, column) for rep in reps])
        rows.append(AveSd(column=column, published_mean=mean, published_sd=sd,
                          mean=float(arr.mean()), sd=float(arr.std(ddof=1)), n=arr.size,
                          tests=tuple(rep.test.test_id for rep in reps)))
    return tuple(rows)


def _value(rep: Reproduction, column: str) -> float:
    """A computed derived value, or the printed value of an input (copied)."""
    try:
        return rep.computed(column)
    except KeyError:
        return rep.test.value(column)
