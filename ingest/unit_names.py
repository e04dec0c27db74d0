"""Unit strings as instruments write them (DBC signals, CSV columns, ISO-MME) to SI."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fit.model.units import DEG_RAD, FT_M, KMH_M_S, KNOT_M_S, MPH_M_S, ROLL_RAD
from ingest.errors import DecodeError

_TO_SI: dict[str, tuple[float, str]] = {
    "rad/s": (1.0, "rad/s"), "deg/s": (DEG_RAD, "rad/s"), "°/s": (DEG_RAD, "rad/s"),
    "dps": (DEG_RAD, "rad/s"), "rolls/s": (ROLL_RAD, "rad/s"),
    "rad": (1.0, "rad"), "deg": (DEG_RAD, "rad"), "°": (DEG_RAD, "rad"),
    "rolls": (ROLL_RAD, "rad"),
    "m/s": (1.0, "m/s"), "km/h": (KMH_M_S, "m/s"), "kph": (KMH_M_S, "m/s"),
    "kmh": (KMH_M_S, "m/s"), "mph": (MPH_M_S, "m/s"), "ft/s": (FT_M, "m/s"),
    "kn": (KNOT_M_S, "m/s"), "knots": (KNOT_M_S, "m/s"), "knot": (KNOT_M_S, "m/s"),
    "m": (1.0, "m"), "ft": (FT_M, "m"), "s": (1.0, "s"), "ms": (1e-3, "s"),
    # as real DBCs and loggers spell them
    "degrees/s": (DEG_RAD, "rad/s"), "degree/s": (DEG_RAD, "rad/s"),
    "degrees per second": (DEG_RAD, "rad/s"), "radians/s": (1.0, "rad/s"),
    "degrees": (DEG_RAD, "rad"), "degree": (DEG_RAD, "rad"), "radians": (1.0, "rad"),
    "radian": (1.0, "rad"), "km/hr": (KMH_M_S, "m/s"), "kmph": (KMH_M_S, "m/s"),
    "meters": (1.0, "m"), "metres": (1.0, "m"), "meter": (1.0, "m"), "metre": (1.0, "m"),
    "feet": (FT_M, "m"), "meters/s": (1.0, "m/s"), "metres/s": (1.0, "m/s"),
}


def si_factor(unit: str | None, where: str) -> tuple[float, str]:
    """The factor that turns ``unit`` into SI, and the SI unit.

    Raises:
        IngestError: the unit is missing or unknown (``where`` names the file and signal).
    """
    key = (unit or "").strip().lower().replace("sec", "s")
    if key not in _TO_SI:
        known = ", ".join(sorted(_TO_SI))
        hint = (" (the DBC gives the signal no unit: add 'unit: ...' to its entry in the "
                "signal map)") if not key else ""
        raise DecodeError(f"{where}: unit {unit!r} is not one this reads ({known}){hint}")
    return _TO_SI[key]


def to_si(values: npt.ArrayLike, unit: str | None, where: str
          ) -> tuple[npt.NDArray[np.float64], str]:
    """Convert values in ``unit`` to SI. Raises IngestError as `si_factor`."""
    factor, si = si_factor(unit, where)
    return np.asarray(values, dtype=np.float64) * factor, si
