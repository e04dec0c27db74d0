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
