"""fit.online.discrepancy: the correlated discrepancy filter behind the likelihood."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.stats import norm, truncnorm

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
    _truncated,
    _truncated_in,
    gain_h,
    position_h,
)


def test_the_fast_part_is_an_ar1_with_its_stationary_variance() -> None:
    tu = Tuning()
    f = Discrepancy(tu)
    disc = np.full((1, DIM), 0.0)
    disc[0, FAST] = 1.0
    f.predict(disc, tu.fast_tau_s, 0.0)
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
    logp = f.truncate(disc, disc.copy(), model, 10.0, 10.5, ANGLE_H, noise)
    s = math.sqrt(S)
    a, b = (10.0 - model) / s, (10.5 - model) / s
    assert logp == pytest.approx(np.log(norm.cdf(b) - norm.cdf(a)))
    # each mean is its truncated normal's, along the gain
    assert f.P_free is not None
    K = f.P_free @ ANGLE_H / S
    after = model + disc[:, ANGLE]
    assert after == pytest.approx(model + s * truncnorm.mean(a, b) * K[ANGLE])
    assert 10.0 < after[0] < 10.5 and after[1] < 11.0
    assert f.innovation_var(ANGLE_H, noise) < S


def test_truncation_far_outside_the_interval_stays_finite() -> None:
    # particles whose angle is 40 or 500 SDs from the interval: the truncated normal's
    # moments from the tail (the probability itself underflows a double)
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 0.0)
    s = math.sqrt(f.innovation_var(ANGLE_H, 0.0))  # no reading error: the gain is 1
    model = 10.25 + s * np.array([0.0, 40.0, -40.0, -500.0])
    disc = np.zeros((4, DIM))
    logp = f.truncate(disc, disc.copy(), model, 10.0, 10.5, ANGLE_H, 0.0)
    a, b = (10.0 - model) / s, (10.5 - model) / s
    assert np.all(np.isfinite(logp)) and np.all(np.isfinite(disc)) and np.all(np.isfinite(f.P))
    assert logp[1] == pytest.approx(norm.logcdf(b[1]) + math.log1p(
        -math.exp(norm.logcdf(a[1]) - norm.logcdf(b[1]))), rel=1e-9)
    assert logp[3] == pytest.approx(norm.logsf(a[3]) + math.log1p(
        -math.exp(norm.logsf(b[3]) - norm.logsf(a[3]))), rel=1e-9)
    with np.errstate(invalid="ignore"):  # scipy's skewness, which is not used, at 500 SDs
        mean = truncnorm.mean(a, b)
    assert disc[:, ANGLE] == pytest.approx(s * mean, rel=1e-6)


def test_a_one_sided_truncation_has_the_upper_tails_moments() -> None:
    # short of the next step only (the lower end −inf): the moments of a normal truncated
    # above, finite for a particle well inside and for one 30 SDs past the end
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 0.0)
    s = math.sqrt(f.innovation_var(ANGLE_H, 0.0))  # no reading error: the gain is 1
    model = 10.0 + s * np.array([-3.0, 0.0, 30.0])
    disc = np.zeros((3, DIM))
    P_before = f.P.copy()
    logp = f.truncate(disc, disc.copy(), model, -math.inf, 10.0, ANGLE_H, 0.0)
    b = (10.0 - model) / s
    assert logp == pytest.approx(norm.logcdf(b), rel=1e-9)
    assert disc[:, ANGLE] == pytest.approx(s * truncnorm.mean(-np.inf, b), rel=1e-6)
    factor = truncnorm.var(-np.inf, b)
    assert f.P[ANGLE, ANGLE] == pytest.approx(P_before[ANGLE, ANGLE] * factor.mean(), rel=1e-6)


@pytest.mark.parametrize("below", [True, False], ids=["short of an upper end",
                                                     "beyond a lower end"])
def test_a_one_sided_interval_is_the_general_truncation_to_the_bit(below: bool) -> None:
    # the quarter-roll censoring's interval (−inf, next step] and a clipped roll rate's
    # [limit, inf): the shorter paths give the general one's numbers exactly, from 60 SDs
    # inside to 60 SDs past the end
    mu = np.concatenate([np.linspace(-60.0, 60.0, 2001), [0.0, -0.0, 1e-300, 37.5]])
    for end, s in ((0.0, 1.0), (10.0, 0.37), (-3.2, 2e-3)):
        bounds = np.array([[-math.inf], [end]] if below else [[end], [math.inf]])
        fast = _truncated(bounds, end + s * mu, s)
        general = _truncated_in(bounds, end + s * mu, s)
        for x, y in zip(fast, general, strict=True):
            assert x.shape == y.shape and np.array_equal(x, y)
            assert np.array_equal(np.signbit(x), np.signbit(y))


def test_the_future_roll_variance_grows_with_the_time_left() -> None:
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 0.3, 0.0)
    disc = np.zeros((3, DIM))
    extra, var_total, var_inc, _, _ = f.future(disc, np.array([0.0, 1.0, 3.0]))
    assert np.all(extra == 0)
    assert var_inc[0] == pytest.approx(0.0, abs=1e-12)
    assert var_total[0] == pytest.approx(f.P[ANGLE, ANGLE])
    assert np.all(np.diff(var_inc) > 0) and np.all(var_total >= var_inc)


def test_at_its_models_rest_the_roll_to_come_is_the_relaxation() -> None:
    # a particle at its model's rest rolls on by τ·(FAST + SLOW), whatever the horizon, with
    # no noise to come; one still moving with no time left rolls on by nothing
    tu = Tuning()
    f = Discrepancy(tu)
    f.predict(np.zeros((1, DIM)), 0.5, 1.0)
    disc = np.zeros((2, DIM))
    disc[:, FAST], disc[:, SLOW] = 0.4, 0.6
    extra, _, var_inc, _, _ = f.future(disc, np.zeros(2), np.array([True, False]))
    assert extra[0] == pytest.approx(tu.fast_tau_s * 1.0) and extra[1] == 0.0
    P = f.P
    spread = P[FAST, FAST] + 2 * P[FAST, SLOW] + P[SLOW, SLOW]
    assert var_inc[0] == pytest.approx(tu.fast_tau_s**2 * spread) and var_inc[1] == 0.0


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


def test_a_bound_is_a_new_observation_with_the_lower_tails_moments() -> None:
    # a roll rate clipped at the range limit: at least 5 rad/s. Each particle's roll rate
    # moves to its normal's truncated below at 5 (one well above it barely moves), the
    # covariance shrinks by the mean variance factor, the weight is the probability above;
    # told again, it is told again (a new sample), unlike the quarter-roll censoring
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 1.0)
    s = math.sqrt(f.innovation_var(RATE_H, 0.0))
    model = 5.0 + s * np.array([-2.0, 0.0, 6.0])
    disc = np.zeros((3, DIM))
    P_before = f.P.copy()
    logp = f.bound(disc, model, 5.0, math.inf, RATE_H, 0.0)
    a = (5.0 - model) / s
    assert logp == pytest.approx(norm.logsf(a), rel=1e-9)
    assert model + disc @ RATE_H == pytest.approx(model + s * truncnorm.mean(a, np.inf),
                                                  rel=1e-6)
    factor = truncnorm.var(a, np.inf).mean()
    assert pytest.approx(RATE_H @ P_before @ RATE_H * factor,
                                                  rel=1e-6) == RATE_H @ f.P @ RATE_H
    once = RATE_H @ f.P @ RATE_H
    f.bound(disc, model, 5.0, math.inf, RATE_H, 0.0)
    assert once > RATE_H @ f.P @ RATE_H  # a second sample says it again
    # the filter without the quarter-roll censoring, where kept, is bounded as well
    g = Discrepancy(Tuning())
    g.predict(np.zeros((1, DIM)), 1.0, 1.0)
    g.P_free = g.P.copy()
    disc, free = np.zeros((3, DIM)), np.zeros((3, DIM))
    g.bound(disc, model, 5.0, math.inf, RATE_H, 0.0, free)
    np.testing.assert_allclose(free, disc, rtol=1e-12)
    np.testing.assert_allclose(g.P_free, g.P, rtol=1e-12)


def test_a_censoring_replaces_the_last_instead_of_compounding() -> None:
    # that the next quarter-roll step has not come is the same fact at every update: told it
    # again with no time passed, the means and the covariance stay as told once, not
    # narrowed and pushed 20 times over
    f = Discrepancy(Tuning())
    f.predict(np.zeros((1, DIM)), 1.0, 1.0)
    free_var = f.innovation_var(ANGLE_H, 0.0)
    disc = np.zeros((2, DIM))
    free = disc.copy()
    model = np.array([9.9, 10.3])
    f.truncate(disc, free, model, 10.0, 10.5, ANGLE_H, 0.0)
    once, means = f.P.copy(), disc.copy()
    for _ in range(20):
        f.truncate(disc, free, model, 10.0, 10.5, ANGLE_H, 0.0)
    np.testing.assert_allclose(f.P, once, rtol=1e-12)
    np.testing.assert_allclose(disc, means, rtol=1e-12)
    assert np.all(free == 0.0) and 0.0 < f.innovation_var(ANGLE_H, 0.0) < free_var
    # an exact reading narrows both filters and moves both means
    f.update(disc, model, 10.25, ANGLE_H, 1e-4, free)
    assert f.P_free is not None
    assert f.innovation_var(ANGLE_H, 0.0) < 1e-4 and f.P_free[ANGLE, ANGLE] < 1e-4
    assert model + free[:, ANGLE] == pytest.approx(10.25, abs=1e-3)


def test_at_its_models_rest_the_roll_rate_discrepancy_relaxes() -> None:
    # a particle at its model's rest: FAST and SLOW relax as FAST does, the angle gains their
    # integral, SLOPE is 0; the one still moving keeps the random walks
    tu = Tuning()
    f = Discrepancy(tu)
    f.predict(np.zeros((1, DIM)), 2.0, 1.0)
    disc = np.zeros((2, DIM))
    disc[:, FAST], disc[:, SLOW], disc[:, SLOPE] = 0.4, 0.6, 0.2
    still = np.array([True, False])
    dt = tu.fast_tau_s
    f.predict(disc, dt, 1.0, still=still, weights=np.array([0.5, 0.5]))
    e = math.exp(-1.0)
    assert disc[0, FAST] == pytest.approx(0.4 * e) and disc[0, SLOW] == pytest.approx(0.6 * e)
    assert disc[0, SLOPE] == 0.0
    assert disc[0, ANGLE] == pytest.approx(tu.fast_tau_s * (1 - e) * 1.0)
    assert disc[1, SLOW] == pytest.approx(0.6 + 0.2 * dt) and disc[1, SLOPE] == 0.2
    # all at rest: the walks' variances die away, FAST stays the AR(1) it is (so a vehicle
    # that rolls on past every model's rest is still followed), the covariance stays PSD
    for _ in range(300):
        f.predict(disc, 0.01, 0.0, still=np.array([True, True]), weights=np.array([0.5, 0.5]))
        f.update(disc, np.zeros(2), 0.0, ANGLE_H, 0.01**2)
    assert f.P[SLOW, SLOW] < 1e-6 * tu.slow_walk_rad_s**2 and f.P[SLOPE, SLOPE] < 1e-12
    assert f.P[FAST, FAST] > 0.1 * tu.fast_sd_rad_s**2
    assert np.all(np.linalg.eigvalsh(f.P) > -1e-12)
    before = disc[:, FAST].copy()
    f.update(disc, np.zeros(2), 1.0, RATE_H, 0.01**2)
    assert np.all(disc[:, FAST] - before > 0.5)
    with pytest.raises(ValueError, match="weights"):
        f.predict(disc, 0.01, 0.0, still=np.array([True, True]))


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
        F, Q, _, _ = f._step(dt)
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
        f.predict(disc, 0.01, 1.0)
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
    f.predict(disc, 0.1, 1.0)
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
    f.predict(disc, 0.5, 0.0, rolled_rad=4.0)  # at the model's rest, rolling on
    assert disc[0, DIST] == pytest.approx(0.4)
    assert f.P[DIST, DIST] == pytest.approx(before + 16 * 0.1**2)
    assert f.P[DIST, RADIUS] == pytest.approx(4 * 0.1**2)
    # a position then says how far the vehicle goes per radian
    f.update(disc, np.zeros(1), 1.0, position_h(1.0), 0.01)
    assert disc[0, RADIUS] > 0.1 and f.P[RADIUS, RADIUS] < 0.1**2
