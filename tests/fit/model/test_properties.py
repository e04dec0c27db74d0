"""Property-based checks of the model over random valid parameter sets (hypothesis)."""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import cumulative_trapezoid

from fit.model import Phase, RolloverParams, history, solve
from tests.strategies import solved, valid_params

EPS_S = 1e-9
params_any = st.one_of(valid_params(1), valid_params(2), valid_params(3))


@given(params_any)
def test_v_and_omega_are_continuous_at_phase_changes(params: RolloverParams) -> None:
    sol = solved(params)
    for t in (float(sol.t1_s), float(sol.t2_s), float(sol.tf_s),
              *np.ravel(sol.segment_start_s)[1:]):
        h = history(sol, np.array([t - EPS_S, t + EPS_S]))
        assert abs(h.v_m_s[1] - h.v_m_s[0]) < 1e-6
        assert abs(h.omega_rad_s[1] - h.omega_rad_s[0]) < 1e-6


@given(params_any)
def test_rolling_starts_with_v_equal_omega_r(params: RolloverParams) -> None:
    sol = solved(params)
    h = history(sol, sol.t2_s)
    assert abs(float(h.v_m_s) - float(h.omega_rad_s) * float(sol.r_m)) < 1e-9 * float(sol.v0_m_s)
    assert abs(float(sol.v2_m_s) - float(sol.omega2_rad_s) * float(sol.r_m)) < 1e-9 * float(
        sol.v0_m_s)
    # and in the rolling phase the constraint holds throughout
    t = np.linspace(float(sol.t2_s), float(sol.tf_s), 50)
    h = history(sol, t)
    np.testing.assert_allclose(h.v_m_s, h.omega_rad_s * sol.r_m, atol=1e-9 * float(sol.v0_m_s))


@given(params_any)
def test_theta_and_d_are_the_integrals_of_omega_and_v(params: RolloverParams) -> None:
    sol = solved(params)
    t = np.linspace(0.0, 1.2 * float(sol.tf_s), 20001)
    h = history(sol, t)
    theta = float(sol.theta0_rad) + cumulative_trapezoid(h.omega_rad_s, t, initial=0)
    d = cumulative_trapezoid(h.v_m_s, t, initial=0)
    scale = float(np.abs(h.theta_rad).max())  # θ may go negative: ω may dip below zero
    np.testing.assert_allclose(h.theta_rad, theta, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(h.d_m, d, rtol=0, atol=1e-5 * float(sol.df_m))
    # the closed-form endpoints agree with the histories
    assert abs(h.theta_rad[-1] - float(sol.thetaf_rad)) < 1e-9 * scale
    assert abs(h.d_m[-1] - float(sol.df_m)) < 1e-9 * float(sol.df_m)


@given(params_any)
def test_distance_never_decreases_and_rest_holds(params: RolloverParams) -> None:
    sol = solved(params)
    t = np.linspace(-0.5, 2.0 * float(sol.tf_s), 4001)
    h = history(sol, t)
    assert np.all(np.diff(h.d_m) >= -1e-12)
    assert np.all(h.v_m_s >= 0.0)
    rest = t >= float(sol.tf_s)
    assert np.all(h.phase[rest] == Phase.REST)
    assert np.all(h.v_m_s[rest] == 0.0)
    assert np.all(h.omega_rad_s[rest] == 0.0)
    np.testing.assert_allclose(h.d_m[rest], float(sol.df_m), rtol=1e-12)
    np.testing.assert_allclose(h.theta_rad[rest], float(sol.thetaf_rad), rtol=1e-12)
    assert np.all(h.phase[t < 0] == Phase.PRE_TRIP)


@given(st.one_of(valid_params(1, h_min_m=0.0), valid_params(2, h_min_m=0.0)))
def test_kinetic_energy_never_increases_with_h1_h2_non_negative(params: RolloverParams) -> None:
    sol = solved(params)
    t = np.linspace(0.0, float(sol.tf_s) * 1.05, 3001)
    h = history(sol, t)
    # dKE/dt = m·g·(−f_s·(v − ω·r) − ω·h1) while sliding: it can only rise where ω < 0, which a
    # split sliding phase allows (S0's printed fit dips to −8 deg/s); the claim holds for ω >= 0.
    assume(bool(np.all(h.omega_rad_s >= 0.0)))
    k = float(np.asarray(params.k_m))
    energy_per_mass = 0.5 * (h.v_m_s**2 + k**2 * h.omega_rad_s**2)
    assert np.all(np.diff(energy_per_mass) <= 1e-9 * energy_per_mass[0])


@settings(max_examples=30)
@given(st.lists(valid_params(1), min_size=1, max_size=6))
def test_vectorised_equals_scalar(sets: list[RolloverParams]) -> None:
    def stack(name: str) -> npt.NDArray[np.float64]:
        return np.array([getattr(p, name) for p in sets], dtype=np.float64)

    stacked = RolloverParams(
        r_m=stack("r_m"), k_m=stack("k_m"), v0_m_s=stack("v0_m_s"),
        omega0_rad_s=stack("omega0_rad_s"), theta0_rad=stack("theta0_rad"), t1_s=stack("t1_s"),
        f_s=stack("f_s"), h1_m=stack("h1_m"), h2_m=stack("h2_m"))
    vec = solved(stacked)
    t = np.linspace(-0.2, 12.0, 301)
    vec_hist = history(vec, t)
    for i, p in enumerate(sets):
        one = solved(p)
        for field in dataclasses.fields(one):
            a, b = getattr(vec, field.name), getattr(one, field.name)
            if isinstance(b, np.ndarray):
                np.testing.assert_allclose(a[i], b, rtol=1e-13, atol=0, err_msg=field.name)
        h = history(one, t)
        for name in ("v_m_s", "d_m", "omega_rad_s", "theta_rad", "sliding_velocity_m_s", "phase"):
            np.testing.assert_allclose(getattr(vec_hist, name)[i], getattr(h, name),
                                       rtol=1e-13, atol=1e-12, err_msg=name)


@given(valid_params(2))
def test_split_sliding_with_equal_h1_equals_one_segment(params: RolloverParams) -> None:
    h1 = np.asarray(params.h1_m)
    two = dataclasses.replace(params, h1_m=[h1[0], h1[0]])
    one = dataclasses.replace(params, h1_m=float(h1[0]), split_s=None)
    sol_one = solve(one, invalid="mask")
    assume(bool(sol_one.valid))
    sol_two = solved(two)
    for name in ("t2_s", "tf_s", "v2_m_s", "omega2_rad_s", "d2_m", "df_m", "thetaf_rad"):
        np.testing.assert_allclose(getattr(sol_two, name), getattr(sol_one, name), rtol=1e-12)


def _population(shape: tuple[int, ...], n_seg: int, seed: int) -> RolloverParams:
    """Parameter sets around Table 3's, about a tenth of them outside the model."""
    rng = np.random.default_rng(seed)
    t1 = rng.uniform(-0.02, 0.3, shape)
    splits = None if n_seg == 1 else np.sort(
        t1[..., np.newaxis] + rng.uniform(0.0, 1.5, (*shape, n_seg - 1)), axis=-1)
    h1 = rng.uniform(-0.2, 1.0, (*shape, n_seg)) if n_seg > 1 else rng.uniform(-0.2, 1.0, shape)
    return RolloverParams(
        r_m=1.05, k_m=rng.uniform(0.6, 0.7, shape), v0_m_s=rng.uniform(3.0, 26.0, shape),
        omega0_rad_s=rng.uniform(-0.1, 7.0, shape), theta0_rad=rng.uniform(0.8, 1.6, shape),
        t1_s=t1, f_s=rng.uniform(0.2, 1.4, shape), h1_m=h1, h2_m=rng.uniform(-0.05, 0.9, shape),
        split_s=splits)


def test_solving_in_chunks_equals_one_pass(monkeypatch: pytest.MonkeyPatch) -> None:
    solve_module = importlib.import_module("fit.model.solve")  # the module, not the function
    for shape, n_seg in (((1000,), 1), ((1000,), 3), ((70, 9), 1), ((70, 9), 2)):
        params = _population(shape, n_seg, seed=n_seg)
        whole = solve(params, invalid="mask")
        assert 0.02 < 1 - whole.valid.mean() < 0.6, "the population must mix valid and invalid"
        monkeypatch.setattr(solve_module, "CHUNK_SETS", 64)
        parts = solve(params, invalid="mask")
        monkeypatch.undo()
        for field in dataclasses.fields(whole):
            a = getattr(whole, field.name)
            if isinstance(a, np.ndarray):
                np.testing.assert_array_equal(getattr(parts, field.name), a,
                                              err_msg=f"{shape} {field.name}")
