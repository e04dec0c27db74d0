"""fit.online.discrepancy: the correlated discrepancy filter behind the likelihood."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

from fit.online.config import Tuning
from fit.online.discrepancy import ANGLE, ANGLE_H, DIM, DIST, FAST, RATE_H, SLOPE, Discrepancy


def test_the_fast_part_is_an_ar1_with_its_stationary_variance() -> None:
    tu = Tuning()
    f = Discrepancy(tu)
    disc = np.full((1, DIM), 0.0)
    disc[0, FAST] = 1.0
    disc = f.predict(disc, tu.fast_tau_s, 0.0)
    assert disc[0, FAST] == pytest.approx(math.exp(-1.0))
    for _ in range(200):
        f.predict(disc, 0.05, 0.0)
    assert f.P[FAST, FAST] == pytest.approx(tu.fast_sd_rad_s**2, rel=1e-6)
    # the slope offset's random walk: its variance grows by slope_walk² per second
    before = f.P[SLOPE, SLOPE]
    f.predict(disc, 2.0, 0.0)
    assert f.P[SLOPE, SLOPE] - before == pytest.approx(2.0 * tu.slope_walk_rad_s2**2)


def test_the_weight_is_the_predictive_density_and_the_mean_moves_by_the_gain() -> None:
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 0.5, 0.0)
    S = f.innovation_var(RATE_H, 0.01)
    K = f.P @ RATE_H / S
    disc = np.zeros((3, DIM))
    model = np.array([0.0, 1.0, 2.0])
    P_before = f.P.copy()
    loglik = f.update(disc, model, 1.5, RATE_H, 0.01)
    assert loglik == pytest.approx(norm.logpdf(1.5, model, math.sqrt(S)))
    assert disc == pytest.approx(np.outer(1.5 - model, K))
    assert f.P[FAST, FAST] < P_before[FAST, FAST]


def test_truncation_moves_the_mean_into_the_interval() -> None:
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 0.0)
    noise = 0.01
    disc = np.zeros((2, DIM))
    model = np.array([10.0, 11.0])  # one particle inside [10, 10.5], one above it
    S = f.innovation_var(ANGLE_H, noise)
    logp, kept = f.truncate(disc, model, 10.0, 10.5, ANGLE_H, noise)
    s = math.sqrt(S)
    assert logp == pytest.approx(np.log(norm.cdf((10.5 - model) / s)
                                        - norm.cdf((10.0 - model) / s)))
    after = model + disc[:, ANGLE]
    assert 10.0 < after[0] < 10.5 and after[1] < 11.0
    S_after = f.innovation_var(ANGLE_H, noise)
    assert S_after < S
    # what the Gaussian after the step keeps inside the interval: the baseline the next
    # censoring's probability is measured against (its weight is the change since)
    s_after = math.sqrt(S_after)
    assert kept == pytest.approx(np.log(norm.cdf((10.5 - after) / s_after)
                                        - norm.cdf((10.0 - after) / s_after)))
    assert np.all(kept > logp) and np.all(kept < 0)


def test_the_future_roll_variance_grows_with_the_time_left() -> None:
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 0.3, 0.0)
    disc = np.zeros((3, DIM))
    extra, var_total, var_inc, _ = f.future(disc, np.array([0.0, 1.0, 3.0]))
    assert np.all(extra == 0)
    assert var_inc[0] == pytest.approx(0.0, abs=1e-12)
    assert var_total[0] == pytest.approx(f.P[ANGLE, ANGLE])
    assert np.all(np.diff(var_inc) > 0) and np.all(var_total >= var_inc)


def test_the_distance_discrepancy_walks_while_the_vehicle_moves() -> None:
    tu = Tuning()
    f = Discrepancy(tu)
    disc = np.zeros((1, DIM))
    f.predict(disc, 2.0, 1.0)  # 2 s of motion
    assert f.P[DIST, DIST] == pytest.approx(2.0 * tu.distance_walk_m**2)
    f.predict(disc, 5.0, 0.0)  # at rest it does not walk
    assert f.P[DIST, DIST] == pytest.approx(2.0 * tu.distance_walk_m**2)
    f.predict(disc, 1.0, 0.25)  # a quarter of the particles move
    assert f.P[DIST, DIST] == pytest.approx(2.25 * tu.distance_walk_m**2)


def test_a_censoring_replaces_the_last_instead_of_compounding() -> None:
    # that the next quarter-roll step has not come is the same fact at every update: told it
    # again with no time passed, the covariance stays the one it was told once (within what
    # the means' moves into the interval change), not narrowed 20 times over
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 1.0)
    free = f.innovation_var(ANGLE_H, 0.0)
    disc = np.zeros((2, DIM))
    model = np.array([10.2, 10.3])
    f.truncate(disc, model, 10.0, 10.5, ANGLE_H, 0.0)
    once = f.P.copy()
    for _ in range(20):
        f.truncate(disc, model, 10.0, 10.5, ANGLE_H, 0.0)
    np.testing.assert_allclose(f.P, once, rtol=1e-3, atol=1e-9)
    assert 0.0 < f.innovation_var(ANGLE_H, 0.0) < free
    # an exact reading still narrows both
    f.update(disc, model, 10.25, ANGLE_H, 1e-4)
    assert f.P_free is not None
    assert f.innovation_var(ANGLE_H, 0.0) < 1e-4 and f.P_free[ANGLE, ANGLE] < 1e-4
