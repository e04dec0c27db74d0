"""What one input file contributes to a test record, and how the contributions are merged."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from fit.model.vehicle import Vehicle
from ingest.errors import IngestError
from ingest.record import Channel, RollInitiation

META_FIELDS = ("test_id", "vehicle", "surface", "synthetic", "roll_initiation",
               "first_contact_s", "rest_distance_m", "total_roll_rad")


@dataclass(frozen=True)
class Part:
    """One input's contribution: channels, whatever metadata it holds, and its warnings."""

    source: str
    channels: Mapping[str, Channel] = field(default_factory=dict)
    test_id: str | None = None
    vehicle: Vehicle | None = None
    surface: str | None = None
    synthetic: bool | None = None
    provenance: Mapping[str, str] = field(default_factory=dict)
    roll_initiation: RollInitiation | None = None
    first_contact_s: float | None = None
    rest_distance_m: float | None = None
    total_roll_rad: float | None = None
    warnings: tuple[str, ...] = ()
    clock_origin_ns: int = 0
    """The stamp of t = 0 on the input's clock, integer ns (`ingest.clock`)."""


def merge(parts: Sequence[Part]) -> Part:
    """Merge contributions: each channel and each metadata item from exactly one input.

    The parts must be on one clock origin (`ingest.clock.common_origin`).

    Raises:
        IngestError: two inputs give the same channel, or different values of one item
            (names both inputs).
    """
    origins = {p.clock_origin_ns for p in parts} - {0}
    if len(origins) > 1:
        raise IngestError("internal error: inputs merged on different clock origins "
                          f"({sorted(origins)} ns)")
    channels: dict[str, Channel] = {}
    owner: dict[str, str] = {}
    meta: dict[str, Any] = {}
    provenance: dict[str, str] = {}
    warnings: list[str] = []
    for part in parts:
        for name, ch in part.channels.items():
            if name in channels:
                raise IngestError(f"two inputs give the {name} channel: {owner[name]} and "
                                  f"{part.source}; give only one")
            channels[name] = ch
            owner[name] = part.source
        for key in META_FIELDS:
            value = getattr(part, key)
            if value is None:
                continue
            if key in meta and meta[key] != value:
                raise IngestError(f"inputs disagree on {key}: {meta[key]!r} ({owner[key]}) vs "
                                  f"{value!r} ({part.source})")
            meta[key] = value
            owner[key] = part.source
        provenance.update(part.provenance)
        warnings += part.warnings
    names = {f.name for f in fields(Part)}
    assert set(META_FIELDS) <= names
    return Part(source=" + ".join(p.source for p in parts), channels=channels,
                provenance=provenance, warnings=tuple(warnings),
                clock_origin_ns=origins.pop() if origins else 0, **meta)
