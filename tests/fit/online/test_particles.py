"""fit.online.particles: draws from the priors, resampling and the Liu–West jitter, the
filtered distance."""

from __future__ import annotations

import numpy as np
import pytest

from fit.model import Phase, solve
from fit.online.discrepancy import ANGLE, DIST, FAST, GAIN, SLOW
from fit.online.particles import (
    FS,
    H2,
    THETA0,
    V0,
    model_params,
    natural,
)
from tests.fit.online.helpers import G_M_S2, K_M, R_M, TRIP, draw


def test_draws_are_valid_model_sets_around_the_trip_state() -> None:
    p = draw()
    sol = solve(model_params(p.x, R_M, K_M, G_M_S2), invalid="mask")
    assert np.all(sol.valid) and np.all(sol.t2_s > sol.t1_s)
    nat = natural(p.x)
    assert np.mean(nat[:, V0]) == pytest.approx(18.0, abs=0.1)
    assert np.all(nat[:, FS] > 0) and np.all(nat[:, H2] > 0)
    assert p.ess() == pytest.approx(800)
    # the trip angle's spread is the discrepancy filter's (OFFSET), not the particles'
    assert np.all(p.x[:, THETA0] == TRIP.theta0_rad)


def test_resampling_keeps_the_weighted_spread_and_the_filtered_state() -> None:
    p = draw()
    rng = np.random.default_rng(3)
    p.disc[:, FAST] = rng.normal(0, 0.5, 800)
    p.disc[:, SLOW] = rng.normal(0, 0.2, 800)
    p.disc[:, ANGLE] = rng.normal(0, 0.3, 800)
    p.disc[:, GAIN] = rng.normal(0, 0.05, 800)
    p.angle0 = rng.normal(0, 0.1, 800)
    t, then = 1.2, 1.19
    p.theta_then = p.traj.at(then).theta_rad
    # weight toward high trip speeds, resample
    p.reweight(-0.5 * ((natural(p.x)[:, V0] - 18.3) / 0.2) ** 2)
    w = p.weights
    mean_before = float(np.dot(w, natural(p.x)[:, V0]))
    sd_before = float(np.sqrt(np.dot(w, (natural(p.x)[:, V0] - mean_before) ** 2)))
    state = p.traj.at(t)
    filtered = np.stack([state.theta_rad + p.disc[:, ANGLE],
                         state.omega_rad_s + p.disc[:, FAST] + p.disc[:, SLOW],
                         p.distance(state, R_M),
                         state.theta_rad - p.theta_then + p.disc[:, GAIN]], axis=1)
    idx_before = {tuple(np.round(row, 9)) for row in filtered}
    p.resample(np.random.default_rng(4), 0.97, t, then)
    v0 = natural(p.x)[:, V0]
    assert np.mean(v0) == pytest.approx(mean_before, abs=0.05)
    assert np.std(v0) == pytest.approx(sd_before, rel=0.2)
    after = p.traj.at(t)
    filtered_after = np.stack([after.theta_rad + p.disc[:, ANGLE],
                               after.omega_rad_s + p.disc[:, FAST] + p.disc[:, SLOW],
                               p.distance(after, R_M),
                               after.theta_rad - p.theta_then + p.disc[:, GAIN]], axis=1)
    np.testing.assert_allclose(p.theta_then, p.traj.at(then).theta_rad)
    # every jittered particle has the filtered state of the one it was drawn from
    assert {tuple(np.round(row, 9)) for row in filtered_after} <= idx_before
    assert np.all(p.logw == 0)


def test_one_update_may_not_take_the_ess_below_its_floor() -> None:
    # a likelihood that singles out a few particles (a 10-SD step that only the fastest
    # models come near): at full power it leaves the ESS near 1; capped, at half of what it
    # was, with the power lowered to the largest that does so
    p = draw()
    fs = natural(p.x)[:, FS]
    loglik = -0.5 * ((fs - np.quantile(fs, 0.99)) / 0.01) ** 2
    free = draw()
    free.reweight(loglik, 1.0)
    assert free.ess() < 20
    p.reweight(loglik, 1.0, 0.5)
    assert 400 <= p.ess() <= 410
    # a likelihood that keeps the ESS above the floor is taken at its power
    mild = draw()
    mild.reweight(-0.5 * ((fs - 1.0) / 2.0) ** 2, 0.5, 0.5)
    unc = draw()
    unc.reweight(-0.5 * ((fs - 1.0) / 2.0) ** 2, 0.5)
    np.testing.assert_allclose(mild.weights, unc.weights)
    # and the evidence is the untempered likelihood's, whatever the power
    assert p.log_evidence == pytest.approx(free.log_evidence)


def test_the_distance_follows_the_roll_the_data_are_ahead_by_once_rolling() -> None:
    # the data 0.3 rad ahead of every model while airborne: no distance for it; 0.2 rad more
    # by 3 s: a rolling particle is r·0.2 further, one still sliding is not
    p = draw()
    p.disc[:, DIST] = 0.4
    p.disc[:, ANGLE] = 0.3
    early = p.traj.at(0.1)
    assert np.all(early.phase == Phase.AIRBORNE)
    p.follow(early)
    assert p.distance(early, R_M) == pytest.approx(early.d_m + 0.4)
    p.disc[:, ANGLE] = 0.5
    late = p.traj.at(3.0)
    p.follow(late)
    rolling = late.phase >= Phase.ROLLING
    assert 0 < rolling.sum() < rolling.size
    d = p.distance(late, R_M)
    assert d[rolling] == pytest.approx(late.d_m[rolling] + 0.4 + R_M * 0.2)
    assert d[~rolling] == pytest.approx(late.d_m[~rolling] + 0.4)


def test_the_evidence_is_the_sum_of_the_likelihoods_weighted_means() -> None:
    # each step adds log Σ wᵢ·Lᵢ with the weights before it: 4 equal weights and likelihoods
    # 1, 2, 3, 6 add log 3; then the weights are 1, 2, 3, 6 over 12, and likelihoods 2, 2, 2,
    # 0.5 add log((2 + 4 + 6 + 3)/12); resampling adds nothing, and the next step is again
    # with equal weights
    p = draw(4)
    p.reweight(np.log([1.0, 2.0, 3.0, 6.0]))
    assert p.log_evidence == pytest.approx(np.log(3.0), rel=1e-12)
    assert p.weights == pytest.approx(np.array([1, 2, 3, 6]) / 12, rel=1e-12)
    p.reweight(np.log([2.0, 2.0, 2.0, 0.5]))
    total = np.log(3.0) + np.log(15.0 / 12.0)
    assert p.log_evidence == pytest.approx(total, rel=1e-12)
    p.resample(np.random.default_rng(5), 0.97, 1.0)
    assert p.log_evidence == pytest.approx(total, rel=1e-12)
    p.reweight(np.log([1.0, 1.0, 4.0, 2.0]))
    assert p.log_evidence == pytest.approx(total + np.log(2.0), rel=1e-12)
    p.reweight(np.array([0.0, np.nan, 0.0, 0.0]))  # not a likelihood: nothing changes
    assert p.log_evidence == pytest.approx(total + np.log(2.0), rel=1e-12)


def test_a_tempered_update_weighs_by_the_likelihood_to_its_power_and_counts_it_in_full() -> None:
    # at power ½ likelihoods 1, 4, 9, 16 weigh the (equal) particles 1, 2, 3, 4 over 10; the
    # evidence gains the untempered weighted mean, log((1 + 4 + 9 + 16)/4), and then with the
    # tempered weights log Σ wᵢ·Lᵢ of the next likelihoods 4, 1, 1, 1: (4 + 2 + 3 + 4)/10
    p = draw(4)
    p.reweight(np.log([1.0, 4.0, 9.0, 16.0]), 0.5)
    assert p.weights == pytest.approx(np.array([1, 2, 3, 4]) / 10, rel=1e-12)
    assert p.log_evidence == pytest.approx(np.log(30.0 / 4.0), rel=1e-12)
    p.reweight(np.log([4.0, 1.0, 1.0, 1.0]), 0.5)
    assert p.log_evidence == pytest.approx(np.log(30.0 / 4.0) + np.log(13.0 / 10.0), rel=1e-12)
    assert p.weights == pytest.approx(np.array([2, 2, 3, 4]) / 11, rel=1e-12)
