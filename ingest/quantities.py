"""Quantities whose unit is in their name (``rest_distance_ft``, ``t_s``, ``speed_mph``).

The spreadsheet exports and ``test.yaml`` of a video analysis name each column or key after
its quantity and unit; this module finds the one present and converts it to SI.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from ingest.errors import IngestError
from ingest.unit_names import si_factor

SUFFIX_UNITS = {
    "s": "s", "ms": "ms", "m": "m", "ft": "ft", "m_s": "m/s", "mph": "mph", "km_h": "km/h",
    "kmh": "km/h", "ft_s": "ft/s", "rad_s": "rad/s", "deg_s": "deg/s", "rad": "rad",
    "deg": "deg", "rolls": "rolls",
}
"""Name suffix → unit."""

KIND_SI = {"time": "s", "length": "m", "speed": "m/s", "rate": "rad/s", "angle": "rad"}
"""Kinds of quantity and their SI units."""


def split(name: object, base: str) -> str | None:
    """The unit named by ``name`` = ``base_<suffix>``, or None if it is not that quantity
    (or not a string: a YAML key may be a number)."""
    if not isinstance(name, str) or not name.startswith(base + "_"):
        return None
    return SUFFIX_UNITS.get(name[len(base) + 1:])


def find(names: Iterable[str], base: str, kind: str, where: str) -> tuple[str, float] | None:
    """The one name of quantity ``base`` among ``names`` and its factor to SI.

    Raises:
        IngestError: two names for the same quantity, a unit of the wrong kind, or the
            quantity named without a unit.
    """
    hits = []
    for name in names:
        unit = split(name, base)
        if unit is not None:
            factor, si = si_factor(unit, where)
            if si != KIND_SI[kind]:
                raise IngestError(f"{where}: {name!r}: {unit} is not a unit of {kind}")
            hits.append((name, factor))
        elif name == base:
            raise IngestError(f"{where}: {name!r} has no unit; name it {base}_<unit> "
                              f"(e.g. {base}_{_example(kind)})")
    if len(hits) > 1:
        raise IngestError(f"{where}: {base} is given twice: {', '.join(h[0] for h in hits)}")
    return hits[0] if hits else None


def _example(kind: str) -> str:
    return {"time": "s", "length": "ft", "speed": "mph", "rate": "deg_s", "angle": "deg"}[kind]


def value(mapping: Mapping[str, Any], base: str, kind: str, where: str) -> float | None:
    """The SI value of quantity ``base`` in a mapping (None if absent).

    Raises:
        IngestError: as `find`, or a value that is not a finite number.
    """
    hit = find(mapping.keys(), base, kind, where)
    if hit is None:
        return None
    name, factor = hit
    raw = mapping[name]
    try:
        number = float(raw)
    except (TypeError, ValueError):
        raise IngestError(f"{where}: {name} = {raw!r} is not a number") from None
    if number != number or number in (float("inf"), float("-inf")):
        raise IngestError(f"{where}: {name} = {raw!r} is not finite")
    return number * factor
