"""fit.online.discrepancy: the correlated discrepancy filter behind the likelihood."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.stats import norm

from fit.online.config import Tuning
from fit.online.discrepancy import (
    ANGLE,
    ANGLE_H,
    DIM,
    DIST,
    FAST,
    GAIN,
    OFFSET,
    RADIUS,
    RATE_H,
    SLOPE,
    SLOW,
    Discrepancy,
    gain_h,
    position_h,
)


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
    extra, var_total, var_inc, _, _ = f.future(disc, np.array([0.0, 1.0, 3.0]))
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


def test_a_step_is_the_exact_discretisation_of_the_continuous_processes() -> None:
    # Van Loan: FAST an Ornstein–Uhlenbeck process (intensity 2σ²/τ), SLOW and SLOPE random
    # walks, ANGLE and GAIN the integral of FAST + SLOW
    tu = Tuning()
    f = Discrepancy(tu)
    A = np.zeros((DIM, DIM))
    A[FAST, FAST] = -1.0 / tu.fast_tau_s
    A[SLOW, SLOPE] = 1.0
    A[ANGLE, FAST] = A[ANGLE, SLOW] = A[GAIN, FAST] = A[GAIN, SLOW] = 1.0
    L = np.zeros((DIM, DIM))
    L[FAST, FAST] = 2 * tu.fast_sd_rad_s**2 / tu.fast_tau_s
    L[SLOW, SLOW] = tu.slow_walk_rad_s**2
    L[SLOPE, SLOPE] = tu.slope_walk_rad_s2**2
    for dt in (0.001, 0.01, 0.25):
        E = expm(np.block([[-A, L], [np.zeros((DIM, DIM)), A.T]]) * dt)
        F_exact = E[DIM:, DIM:].T
        F, Q = f._step(dt)
        np.testing.assert_allclose(F, F_exact, atol=1e-12)
        np.testing.assert_allclose(Q, F_exact @ E[:DIM, DIM:], rtol=1e-6, atol=1e-15)


def test_the_samples_average_pins_the_angle_to_the_integrated_roll_rate() -> None:
    # a staircase roll rate about a model at 0 (steps of 2 rad/s every 0.3 s), 1 kHz samples
    # with 0.02 rad/s noise, taken 10 at a time as their interval's average: the filtered
    # angle is the integral of the samples, within what their noise leaves (1e-3 rad in 3 s)
    tu = Tuning()
    f = Discrepancy(tu)
    disc = np.zeros((1, DIM))
    rng = np.random.default_rng(2)
    t = np.arange(1, 3001) * 1e-3
    rate = 2.0 * (np.floor(t / 0.3) % 2) + rng.normal(0.0, 0.02, t.size)
    for k in range(300):
        disc = f.predict(disc, 0.01, 1.0)
        f.update(disc, np.zeros(1), float(rate[10 * k:10 * k + 10].mean()), gain_h(0.01),
                 0.02**2 / 10)
        f.restart_gain(disc)
        assert disc[0, GAIN] == 0.0 and f.P[GAIN, GAIN] == 0.0
    assert disc[0, ANGLE] == pytest.approx(float(rate.sum()) * 1e-3, abs=1e-3)
    # what is left: the samples' noise integrated, 0.02 rad/s · √(3 s · 1 ms)
    assert math.sqrt(f.P[ANGLE, ANGLE]) == pytest.approx(0.02 * math.sqrt(3e-3), rel=0.1)


def test_the_trip_angle_is_seen_by_roll_angles_not_by_rates_or_positions() -> None:
    f = Discrepancy(Tuning())
    f.start(0.05, 0.1)
    assert f.P[OFFSET, OFFSET] == pytest.approx(0.05**2)
    disc = np.zeros((1, DIM))
    disc = f.predict(disc, 0.1, 1.0)
    f.update(disc, np.zeros(1), 0.3, RATE_H, 1e-4)
    f.update(disc, np.zeros(1), 0.2, position_h(1.1), 0.09)
    assert disc[0, OFFSET] == 0.0 and f.P[OFFSET, OFFSET] == pytest.approx(0.05**2)
    f.update(disc, np.zeros(1), 0.04, ANGLE_H, 0.01**2)
    assert 0.0 < disc[0, OFFSET] < 0.04 and f.P[OFFSET, OFFSET] < 0.05**2


def test_the_distance_gains_radius_per_radian_rolled() -> None:
    f = Discrepancy(Tuning())
    f.start(0.0, 0.1)
    disc = np.zeros((1, DIM))
    disc[0, RADIUS] = 0.1
    before = f.P[DIST, DIST]
    disc = f.predict(disc, 0.5, 0.0, rolled_rad=4.0)  # at the model's rest, rolling on
    assert disc[0, DIST] == pytest.approx(0.4)
    assert f.P[DIST, DIST] == pytest.approx(before + 16 * 0.1**2)
    assert f.P[DIST, RADIUS] == pytest.approx(4 * 0.1**2)
    # a position then says how far the vehicle goes per radian
    f.update(disc, np.zeros(1), 1.0, position_h(1.0), 0.01)
    assert disc[0, RADIUS] > 0.1 and f.P[RADIUS, RADIUS] < 0.1**2
