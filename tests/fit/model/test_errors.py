"""Every condition under which the model does not apply raises its own named error."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fit import (
    Condition,
    InsufficientFrictionError,
    InvalidParameterError,
    ModelError,
    NeverStopsRollingError,
    NoSlidingPhaseError,
    RolloverError,
    RolloverParams,
    SlidingNeverEndsError,
    StopsWhileSlidingError,
    Vehicle,
    history,
    solve,
)
from fit.model.params import flatten, take, take_solution

BASE = RolloverParams(r_m=1.05, k_m=0.68, v0_m_s=18.0, omega0_rad_s=4.0, theta0_rad=1.0,
                      t1_s=0.25, f_s=0.8, h1_m=0.55, h2_m=0.4)


def test_base_is_valid() -> None:
    sol = solve(BASE)
    assert bool(sol.valid)
    assert float(sol.tf_s) > float(sol.t2_s) > float(sol.t1_s)


@pytest.mark.parametrize(("change", "error", "words"), [
    ({"v0_m_s": 4.0}, NoSlidingPhaseError, ["v0 <= ω0·r", "v0 = 4 m/s", "ω0·r = 4.2 m/s"]),
    ({"h1_m": 2.5}, SlidingNeverEndsError, ["α1·r + f_s·g <= 0", "sliding never ends",
                                            "f_s = 0.8"]),
    ({"h2_m": 0.0}, NeverStopsRollingError, ["h2 <= 0", "h2 = 0 m"]),
    ({"h2_m": -0.2}, NeverStopsRollingError, ["h2 <= 0", "h2 = -0.2 m"]),
    ({"f_s": 0.25, "h1_m": 0.1}, InsufficientFrictionError, ["f2 > f_s", "f_s = 0.25",
                                                             "f2 = r·h2/(r² + k²) = 0.2684"]),
    ({"r_m": -1.0}, InvalidParameterError, ["effective radius r must be > 0", "got -1 m"]),
    ({"k_m": 0.0}, InvalidParameterError, ["radius of gyration k must be > 0", "got 0 m"]),
    ({"v0_m_s": -3.0}, InvalidParameterError, ["trip speed v0 must be > 0", "got -3 m/s"]),
    ({"t1_s": -0.1}, InvalidParameterError, ["t1 must be >= 0", "got -0.1 s"]),
    ({"f_s": 0.0}, InvalidParameterError, ["f_s must be > 0", "got 0"]),
    ({"omega0_rad_s": -1.0}, InvalidParameterError, ["ω0 at roll initiation must be >= 0"]),
    ({"v0_m_s": math.nan}, InvalidParameterError, ["not finite", "v0"]),
    ({"h1_m": math.inf}, InvalidParameterError, ["not finite", "h1"]),
])
def test_each_condition_raises_its_error(change: dict[str, float], error: type[ModelError],
                                         words: list[str]) -> None:
    params = dataclasses.replace(BASE, **change)
    with pytest.raises(error) as info:
        solve(params)
    message = str(info.value)
    for word in words:
        assert word in message, message
    assert isinstance(info.value, RolloverError)
    assert info.value.condition == error.condition
    sol = solve(params, invalid="mask")
    assert not bool(sol.valid)
    assert int(sol.failure) == error.condition
    assert math.isnan(float(sol.df_m))


def test_stops_while_sliding() -> None:
    # a ground force far forward while sliding: the roll stops before the perimeter catches up
    params = dataclasses.replace(BASE, h1_m=[2.5, 0.2], split_s=[1.5], omega0_rad_s=1.0)
    with pytest.raises(StopsWhileSlidingError, match=r"ω2 <= 0.*ω2 = -\d"):
        solve(params)


def test_split_times_must_increase_after_t1() -> None:
    for split in ([0.1], [0.25]):  # before and at t1
        with pytest.raises(InvalidParameterError, match="split times must increase strictly"):
            solve(dataclasses.replace(BASE, h1_m=[0.5, 0.6], split_s=split))
    with pytest.raises(InvalidParameterError, match="split times must increase strictly"):
        solve(dataclasses.replace(BASE, h1_m=[0.5, 0.6, 0.7], split_s=[0.9, 0.6]))


def test_h1_needs_one_value_per_segment() -> None:
    with pytest.raises(ModelError, match="trailing axis of 3 values"):
        solve(dataclasses.replace(BASE, h1_m=[0.5, 0.6], split_s=[0.5, 0.9]))


def test_bad_g() -> None:
    with pytest.raises(InvalidParameterError, match="g must be finite and > 0"):
        solve(dataclasses.replace(BASE, g_m_s2=0.0))


def test_vectorised_raise_names_the_first_bad_set_and_the_count() -> None:
    v0 = np.array([18.0, 19.0, 3.0, 20.0, 2.0])
    with pytest.raises(NoSlidingPhaseError) as info:
        solve(dataclasses.replace(BASE, v0_m_s=v0))
    assert info.value.index == (2,)
    assert info.value.count == 2
    assert "[parameter set (2,); 2 of 5 sets fail this condition]" in str(info.value)


def test_mask_mode_marks_each_set_and_leaves_no_unmarked_nan() -> None:
    params = dataclasses.replace(BASE, v0_m_s=np.array([18.0, 3.0, 18.0, 18.0]),
                                 h2_m=np.array([0.4, 0.4, -0.1, 0.4]),
                                 r_m=np.array([1.05, 1.05, 1.05, math.nan]))
    sol = solve(params, invalid="mask")
    assert sol.valid.tolist() == [True, False, False, False]
    assert sol.failure.tolist() == [Condition.OK, Condition.NO_SLIDING,
                                    Condition.NEVER_STOPS_ROLLING, Condition.INVALID_PARAMETER]
    one = solve(take(flatten(params, sol.shape), np.array([0])))
    for name in RESULTS:
        x = getattr(sol, name)
        assert np.all(np.isfinite(x[sol.valid])), name
        assert np.all(np.isnan(x[~sol.valid])), name
        np.testing.assert_allclose(x[0], getattr(one, name)[0], rtol=1e-15, err_msg=name)


RESULTS = ("t1_s", "t2_s", "tf_s", "v0_m_s", "v2_m_s", "omega0_rad_s", "omega2_rad_s", "d1_m",
           "d2_m", "df_m", "theta0_rad", "theta1_rad", "theta2_rad", "thetaf_rad", "a1_m_s2",
           "a2_m_s2", "alpha1_rad_s2", "alpha2_rad_s2", "f2", "a_overall_m_s2",
           "segment_start_s", "segment_sliding_s")
"""Every result a `Solution` gives, stored or computed when read."""


def test_results_read_later_come_from_the_solved_sets() -> None:
    split = dataclasses.replace(BASE, h1_m=np.array([[0.5, 0.6], [0.4, 0.7]]),
                                split_s=np.array([[0.6], [0.7]]))
    sol = solve(split)
    picked = take_solution(sol, np.array([1]))
    alone = solve(take(flatten(split, sol.shape), np.array([1])))
    for name in RESULTS:
        np.testing.assert_array_equal(getattr(picked, name), getattr(alone, name), name)
    assert sol.segment_start_s.shape == sol.alpha1_rad_s2.shape == (2, 2)
    np.testing.assert_allclose(sol.segment_sliding_s.sum(axis=-1), sol.t2_s - sol.t1_s,
                               rtol=1e-12)
    np.testing.assert_allclose(sol.alpha2_rad_s2 * sol.r_m, sol.a2_m_s2, rtol=1e-15)


def test_history_rejects_bad_times_and_invalid_sets() -> None:
    sol = solve(BASE)
    with pytest.raises(ModelError, match="times must be finite"):
        history(sol, np.array([0.0, math.nan]))
    masked = solve(dataclasses.replace(BASE, v0_m_s=np.array([18.0, 3.0])), invalid="mask")
    with pytest.raises(ModelError, match="1 parameter set"):
        history(masked, np.array([0.0, 1.0]))
    many = solve(dataclasses.replace(BASE, v0_m_s=np.array([18.0, 19.0])))
    with pytest.raises(ModelError, match="do not broadcast"):
        history(many, np.zeros((3, 4)))


def test_vehicle_checks() -> None:
    with pytest.raises(InvalidParameterError, match="height H must be finite and > 0"):
        Vehicle.from_dimensions_m(0.0, 1.8, 0.7)
    with pytest.raises(InvalidParameterError, match="radius of gyration k"):
        Vehicle(r_m=1.0, k_m=math.nan)
    v = Vehicle.from_dimensions_ft(5.5, 6.0, 2.2)
    assert v.r_ft == pytest.approx(11.5 / math.pi, rel=1e-12)
    assert v.k_ft == pytest.approx(2.2, rel=1e-12)
