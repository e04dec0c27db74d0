"""The full model's posterior from roll angles and positions (fit.online_full)."""

from __future__ import annotations

import numpy as np
import pytest

from fit.model import RolloverParams, Solution, history, solve
from fit.online_full import H2_MIN_REL, FullModelSampler, FullPosterior, censored
from fit.paper import published_tests
from fit.speed import Priors
from fit.units import deg_to_rad

R, K = 1.1, 0.7
TRUE = RolloverParams(r_m=R, k_m=K, v0_m_s=15.0, omega0_rad_s=1.5, theta0_rad=0.8, t1_s=0.2,
                      f_s=0.8, h1_m=0.5, h2_m=0.4 * R)


def _sampler(seed: int = 0) -> FullModelSampler:
    # TRUE's vehicle and trip state; the sampler replaces its f_s, h1 and h2
    priors = Priors.from_tests(list(published_tests()), "pavement")
    return FullModelSampler(TRUE, priors, np.random.default_rng(seed))


def _digitised(sol: Solution, until_s: float, seed: int = 1
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Angles every 0.1 s with 2° of reading error, positions every 0.25 s with 0.1 m."""
    rng = np.random.default_rng(seed)
    ta = np.arange(0.0, until_s + 1e-9, 0.1)
    tp = np.arange(0.25, until_s + 1e-9, 0.25)
    th = np.asarray(history(sol, ta).theta_rad) + deg_to_rad(2.0) * rng.standard_normal(ta.size)
    d = np.asarray(history(sol, tp).d_m) + 0.1 * rng.standard_normal(tp.size)
    return ta, th, tp, d


def _stat(post: FullPosterior, x: np.ndarray) -> tuple[float, float]:
    mean = float(np.sum(post.weights * x))
    return mean, float(np.sqrt(np.sum(post.weights * (x - mean) ** 2)))


def test_half_way_through_the_roll_the_posterior_holds_the_rest() -> None:
    sol = solve(TRUE)
    tf, thf, df = float(sol.tf_s), float(sol.thetaf_rad), float(sol.df_m)
    ta, th, tp, d = _digitised(sol, tf / 2)
    post = _sampler().update(ta, th, tp, d, fixed_steps=False)
    assert post is not None and post.ess >= 50
    m_th, sd_th = _stat(post, post.solution.thetaf_rad)
    m_d, sd_d = _stat(post, post.solution.df_m)
    assert abs(m_th / thf - 1) <= 0.05 and abs(m_th - thf) <= 3 * sd_th
    assert abs(m_d / df - 1) <= 0.05 and abs(m_d - df) <= 3 * sd_d
    # the reading errors estimated from the residuals: 2° and 0.1 m were put in
    assert deg_to_rad(1.0) <= post.angle_sd_rad <= deg_to_rad(3.5)
    assert post.position_sd_m is not None and 0.1 <= post.position_sd_m <= 0.2


def test_the_next_step_not_come_drops_the_draws_past_it() -> None:
    sol = solve(TRUE)
    ta, th, tp, d = _digitised(sol, 0.6 * float(sol.tf_s))
    post = _sampler().update(ta, th, tp, d, fixed_steps=False)
    assert post is not None
    t = 0.7 * float(sol.tf_s)
    theta_then = history(post.solution, np.array([t])).theta_rad[:, 0]
    limit = float(np.median(theta_then))
    w = censored(post, t, limit)
    assert w is not None and w.sum() == pytest.approx(1.0)
    below = theta_then < limit
    assert np.all(w[~below] == 0)
    assert np.allclose(w[below], post.weights[below] / post.weights[below].sum())
    assert censored(post, t, float(theta_then.min()) - 1.0) is None  # none left


def test_no_draw_rolls_on_for_ever() -> None:
    # a draw near h2 = 0 barely decelerates: its θf would dominate the SD while few angles
    # after the peak bound it (O6's θf SD went to ±11879° just after the peak)
    sol = solve(TRUE)
    ta, th, tp, d = _digitised(sol, float(sol.t2_s) + 0.1)
    post = _sampler().update(ta, th, tp, d, fixed_steps=False)
    assert post is not None
    priors = Priors.from_tests(list(published_tests()), "pavement")
    h2_over_r = np.asarray(post.solution.params.h2_m) / R
    assert h2_over_r.min() >= H2_MIN_REL * priors.h2_over_r.mean
    assert _stat(post, post.solution.thetaf_rad)[1] <= 0.5 * float(sol.thetaf_rad)
