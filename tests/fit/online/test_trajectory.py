"""fit.online.trajectory: every particle's model state at one time, against fit.model."""

from __future__ import annotations

import numpy as np
import pytest

from fit.model import RolloverParams, history, solve
from fit.online.trajectory import Trajectories


def test_the_state_at_a_time_is_the_models_history() -> None:
    rng = np.random.default_rng(4)
    n = 400
    params = RolloverParams(r_m=1.05, k_m=0.66, v0_m_s=rng.uniform(13, 26, n),
                            omega0_rad_s=rng.uniform(1.3, 7, n),
                            theta0_rad=rng.uniform(0.8, 1.6, n), t1_s=rng.uniform(0, 0.45, n),
                            f_s=rng.uniform(0.4, 1.4, n), h1_m=rng.uniform(0.1, 0.8, n),
                            h2_m=rng.uniform(0.3, 0.6, n))
    sol = solve(params, invalid="mask")
    valid = np.asarray(sol.valid)
    def kept(x: object) -> np.ndarray:
        return np.asarray(x)[valid]

    sol = solve(RolloverParams(
        r_m=1.05, k_m=0.66, v0_m_s=kept(params.v0_m_s), omega0_rad_s=kept(params.omega0_rad_s),
        theta0_rad=kept(params.theta0_rad), t1_s=kept(params.t1_s), f_s=kept(params.f_s),
        h1_m=kept(params.h1_m), h2_m=kept(params.h2_m)))
    tr = Trajectories.of(sol)
    for t in (0.0, 0.2, 0.7, 1.5, 3.0, 6.0, 12.0):
        state = tr.at(t)
        h = history(sol, np.array([t]))
        assert state.theta_rad == pytest.approx(h.theta_rad[:, 0], abs=1e-9)
        assert state.omega_rad_s == pytest.approx(h.omega_rad_s[:, 0], abs=1e-9)
        assert state.d_m == pytest.approx(h.d_m[:, 0], abs=1e-9)
        assert state.v_m_s == pytest.approx(h.v_m_s[:, 0], abs=1e-9)
        assert np.array_equal(state.phase, h.phase[:, 0])


@pytest.mark.parametrize("q", [0.5, 0.8, 1.3])
def test_a_rolling_shape_q_falls_as_a_power_to_the_models_rest(q: float) -> None:
    one = np.ones(1)
    sol = solve(RolloverParams(r_m=1.05, k_m=0.66, v0_m_s=18.0 * one, omega0_rad_s=4.0 * one,
                               theta0_rad=1.0 * one, t1_s=0.25 * one, f_s=0.9 * one,
                               h1_m=0.4 * one, h2_m=0.45 * one))
    tr = Trajectories.of(sol, np.array([q]))
    paper = Trajectories.of(sol)
    t2, tf = float(sol.t2_s[0]), float(sol.tf_s[0])
    t = np.linspace(t2, tf, 20001)
    states = [tr.at(float(x)) for x in t]
    omega = np.array([s.omega_rad_s[0] for s in states])
    theta = np.array([s.theta_rad[0] for s in states])
    # the roll rate is ω2·(1 − τ/T)^q, the angle its integral, the distance r per radian
    w2 = float(sol.omega2_rad_s[0])
    np.testing.assert_allclose(omega[:-1], w2 * (1 - (t[:-1] - t2) / (tf - t2)) ** q,
                               rtol=1e-9)
    gained = np.concatenate([[0.0], np.cumsum(0.5 * (omega[1:] + omega[:-1]) * np.diff(t))])
    np.testing.assert_allclose(theta - theta[0], gained, atol=2e-4)
    d = np.array([s.d_m[0] for s in states])
    np.testing.assert_allclose(d - d[0], 1.05 * (theta - theta[0]), atol=1e-9)
    # the deceleration is the roll rate's slope (away from the end, where q < 1 steepens it)
    mid = len(t) // 2
    slope = (omega[mid + 1] - omega[mid - 1]) / (t[mid + 1] - t[mid - 1])
    assert states[mid].alpha_rad_s2[0] == pytest.approx(slope, rel=1e-4)
    # the phases and their times are the paper's; the roll to rest is ω2·T/(q + 1)
    assert tr.thf[0] == pytest.approx(float(sol.theta2_rad[0]) + w2 * (tf - t2) / (q + 1))
    assert tr.thf[0] - paper.th2[0] == pytest.approx((paper.thf[0] - paper.th2[0]) * 2 / (q + 1))
    assert tr.at(tf + 1.0).theta_rad[0] == pytest.approx(tr.thf[0])
    assert tr.df[0] - tr.d2[0] == pytest.approx(1.05 * (tr.thf[0] - tr.th2[0]))
    for x in (0.1, 0.5 * (0.25 + t2), t2 + 0.3 * (tf - t2), tf + 0.1):
        assert np.array_equal(tr.at(x).phase, paper.at(x).phase)


def test_a_particle_has_the_same_state_alone_as_among_others_in_other_phases() -> None:
    # a set of one particle is in one phase (all rolling, all at rest: the short ways);
    # among others in other phases its state is the same, bit for bit
    n = 60
    rng = np.random.default_rng(11)
    sol = solve(RolloverParams(r_m=1.05, k_m=0.66, v0_m_s=rng.uniform(15, 22, n),
                               omega0_rad_s=rng.uniform(2, 5, n), theta0_rad=np.full(n, 1.0),
                               t1_s=rng.uniform(0.05, 0.4, n), f_s=np.full(n, 0.9),
                               h1_m=np.full(n, 0.4), h2_m=np.full(n, 0.45)))
    q = rng.uniform(0.3, 1.2, n)
    together = Trajectories.of(sol, q)
    fields = ("theta_rad", "omega_rad_s", "d_m", "v_m_s", "alpha_rad_s2", "phase")
    seen: set[int] = set()
    for t in np.linspace(0.0, float(sol.tf_s.max()) + 0.5, 40):
        whole = together.at(float(t))
        seen.update(int(x) for x in whole.phase)
        for i in range(0, n, 7):
            one = solve(RolloverParams(
                r_m=1.05, k_m=0.66, v0_m_s=sol.v0_m_s[i:i + 1],
                omega0_rad_s=sol.omega0_rad_s[i:i + 1], theta0_rad=sol.theta0_rad[i:i + 1],
                t1_s=sol.t1_s[i:i + 1], f_s=np.full(1, 0.9), h1_m=np.full(1, 0.4),
                h2_m=np.full(1, 0.45)))
            alone = Trajectories.of(one, q[i:i + 1]).at(float(t))
            for name in fields:
                assert getattr(alone, name)[0] == getattr(whole, name)[i], (t, i, name)
    assert seen == {1, 2, 3, 4}
