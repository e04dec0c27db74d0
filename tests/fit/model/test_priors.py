"""fit.model.priors: the Table 3 priors keep their sample sizes; the posterior predictive of
a new vehicle is a scaled Student t."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from fit.model.paper import published_tests
from fit.model.priors import Priors, predictive_deviates


@pytest.mark.parametrize("surface", ["pavement", "dirt"])
def test_each_prior_keeps_the_number_of_tests_it_was_fitted_to(surface: str) -> None:
    p = Priors.from_tests(published_tests(), surface)
    # f_s from the tests that slid first on the surface (6 each), h1/r without S0's split
    # sliding (11), h2/r from all 12
    assert (p.f_s.n, p.h1_over_r.n, p.h2_over_r.n) == (6, 11, 12)
    left_out = Priors.from_tests([t for t in published_tests() if t.test_id != "A1"],
                                 surface)
    assert left_out.h2_over_r.n == 11


@pytest.mark.parametrize("n", [6, 12])
def test_the_predictive_spread_and_tails_are_a_student_t_times_the_sample_factor(
        n: int) -> None:
    z = predictive_deviates(n, np.random.default_rng(5), 400_000)
    scale = math.sqrt(1 + 1 / n)
    # SD: scale · √(ν/(ν − 2)), ν = n − 1 (1.39 at n = 6, 1.15 at n = 12)
    assert np.std(z) == pytest.approx(scale * math.sqrt((n - 1) / (n - 3)), rel=0.02)
    # beyond 3 sample SDs: the t's tail, several times the normal's 0.27 %
    tail = 2 * stats.t.sf(3 / scale, n - 1)
    assert np.mean(np.abs(z) > 3) == pytest.approx(tail, rel=0.05)
    assert tail > 4 * 2 * stats.norm.sf(3)


def test_without_a_sample_the_deviates_are_standard_normal() -> None:
    z = predictive_deviates(0, np.random.default_rng(5), 200_000)
    assert np.std(z) == pytest.approx(1.0, rel=0.01)
    assert np.mean(np.abs(z) > 3) == pytest.approx(2 * stats.norm.sf(3), rel=0.1)
