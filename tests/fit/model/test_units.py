"""Unit conversions: exact definitions and round trips."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import pytest

from fit.model import units as u

Convert = Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]]


def test_exact_definitions() -> None:
    assert u.ft_to_m(1.0) == 0.3048
    assert u.mph_to_m_s(60.0) == pytest.approx(26.8224, rel=1e-15)
    assert u.knots_to_m_s(1.0) == pytest.approx(0.514444444, rel=1e-9)
    assert u.kmh_to_m_s(36.0) == pytest.approx(10.0, rel=1e-15)
    assert u.rolls_to_rad(1.0) == 2 * math.pi
    assert u.deg_to_rad(180.0) == pytest.approx(math.pi, rel=1e-15)
    assert abs(u.G_PAPER_M_S2 - 9.81456) < 1e-12
    assert u.G_STANDARD_M_S2 == 9.80665


def test_g_units_use_standard_gravity_unless_told() -> None:
    assert u.g_to_m_s2(1.0) == u.G_STANDARD_M_S2
    assert u.m_s2_to_g(u.G_PAPER_M_S2, g_m_s2=u.G_PAPER_M_S2) == 1.0
    # O6's overall drag factor with the paper's g: −v0²/(2·g·df), v0 = 32 mph, df = 65 ft
    a = -(u.mph_to_m_s(32.0) ** 2) / (2 * u.ft_to_m(65.0))
    assert u.m_s2_to_g(a, g_m_s2=u.G_PAPER_M_S2) == pytest.approx(-0.53, abs=0.005)


@pytest.mark.parametrize(("there", "back"), [
    (u.ft_to_m, u.m_to_ft), (u.mph_to_m_s, u.m_s_to_mph), (u.deg_to_rad, u.rad_to_deg),
    (u.rolls_to_rad, u.rad_to_rolls),
])
def test_round_trips_on_arrays(there: Convert, back: Convert) -> None:
    x = np.linspace(-500.0, 500.0, 11)
    np.testing.assert_allclose(back(there(x)), x, rtol=1e-14, atol=1e-12)
