"""Unit conversions at the edges, and the two values of g.

Everything inside the project is SI (m, s, rad, m/s, m/s²). The paper (Funk et al., SAE
2012-01-0605) reports ft, s, mph, deg, rolls and g; convert explicitly with the functions here.

Gravity:
- `G_STANDARD_M_S2` (9.80665 m/s², standard gravity) is the default everywhere.
- `G_PAPER_M_S2` (32.2 ft/s² = 9.81456 m/s²) is the paper's value; use it only to reproduce the
  paper's numbers (``rollover table3 --from-paper`` does).

All functions accept floats or numpy arrays and return the same kind.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
import numpy.typing as npt

FT_M = 0.3048
"""One international foot in metres (exact)."""
MPH_M_S = 0.44704
"""One mile per hour in m/s (exact: 1609.344 m / 3600 s)."""
KNOT_M_S = 1852.0 / 3600.0
"""One knot in m/s (exact)."""
KMH_M_S = 1.0 / 3.6
"""One km/h in m/s."""
ROLL_RAD = 2.0 * math.pi
"""One roll (a full revolution) in radians."""
DEG_RAD = math.pi / 180.0
"""One degree in radians."""

G_STANDARD_M_S2 = 9.80665
"""Standard gravity in m/s² (the default)."""
G_PAPER_FT_S2 = 32.2
"""The paper's g in ft/s²."""
G_PAPER_M_S2 = G_PAPER_FT_S2 * FT_M
"""The paper's g in m/s² (9.81456): for reproducing its numbers."""

Value = TypeVar("Value", float, npt.NDArray[np.float64])


def ft_to_m(x_ft: Value) -> Value:
    """Feet to metres."""
    return x_ft * FT_M


def m_to_ft(x_m: Value) -> Value:
    """Metres to feet."""
    return x_m / FT_M


def mph_to_m_s(v_mph: Value) -> Value:
    """Miles per hour to m/s."""
    return v_mph * MPH_M_S


def m_s_to_mph(v_m_s: Value) -> Value:
    """m/s to miles per hour."""
    return v_m_s / MPH_M_S


def knots_to_m_s(v_kn: Value) -> Value:
    """Knots to m/s."""
    return v_kn * KNOT_M_S


def kmh_to_m_s(v_kmh: Value) -> Value:
    """km/h to m/s."""
    return v_kmh * KMH_M_S


def deg_to_rad(x_deg: Value) -> Value:
    """Degrees to radians (also deg/s to rad/s, deg/s² to rad/s²)."""
    return x_deg * DEG_RAD


def rad_to_deg(x_rad: Value) -> Value:
    """Radians to degrees (also rad/s to deg/s, rad/s² to deg/s²)."""
    return x_rad / DEG_RAD


def rolls_to_rad(x_rolls: Value) -> Value:
    """Rolls (full revolutions) to radians."""
    return x_rolls * ROLL_RAD


def rad_to_rolls(x_rad: Value) -> Value:
    """Radians to rolls (full revolutions)."""
    return x_rad / ROLL_RAD


def g_to_m_s2(a_g: Value, g_m_s2: float = G_STANDARD_M_S2) -> Value:
    """Acceleration in g to m/s², with standard gravity unless ``g_m_s2`` is given."""
    return a_g * g_m_s2


def m_s2_to_g(a_m_s2: Value, g_m_s2: float = G_STANDARD_M_S2) -> Value:
    """Acceleration in m/s² to g, with standard gravity unless ``g_m_s2`` is given."""
    return a_m_s2 / g_m_s2
