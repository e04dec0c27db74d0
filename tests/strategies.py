"""Hypothesis strategies: random parameter sets inside the model (SI units)."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from fit.model import RolloverParams, Solution, solve


def _f(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def valid_params(draw: st.DrawFn, segments: int = 1, h_min_m: float = -0.3) -> RolloverParams:
    """A parameter set the model accepts: realistic passenger-vehicle ranges.

    ``segments`` sliding parts; ``h_min_m`` the least h1 (0 for the energy property).
    """
    t1 = draw(_f(0.0, 0.6))
    splits = sorted(draw(st.lists(_f(0.05, 1.5), min_size=segments - 1,
                                  max_size=segments - 1, unique=True)))
    params = RolloverParams(
        r_m=draw(_f(0.8, 1.3)),
        k_m=draw(_f(0.5, 0.8)),
        v0_m_s=draw(_f(6.0, 35.0)),
        omega0_rad_s=draw(_f(0.0, 6.0)),
        theta0_rad=draw(_f(0.0, 2.0)),
        t1_s=t1,
        f_s=draw(_f(0.3, 1.6)),
        h1_m=draw(st.lists(_f(h_min_m, 1.0), min_size=segments, max_size=segments))
        if segments > 1 else draw(_f(h_min_m, 1.0)),
        h2_m=draw(_f(0.05, 0.8)),
        split_s=[t1 + s for s in splits] if segments > 1 else None,
    )
    sol = solve(params, invalid="mask")
    assume(bool(sol.valid))
    return params


def solved(params: RolloverParams) -> Solution:
    """Solve, asserting that the set is valid."""
    sol = solve(params)
    assert bool(np.all(sol.valid))
    return sol
