"""A video-analysis (or spreadsheet) export: a folder with ``test.yaml`` and CSV files.

Column names and keys carry their units (``t_s``, ``distance_ft``, ``roll_angle_deg``; SI
``_m``, ``_rad_s``, ``_m_s`` too). The files, each optional:

- ``roll_rate.csv``: ``t_s,roll_rate_deg_s``
- ``roll_angle.csv``: ``t_s,roll_angle_deg`` (often quarter-roll steps; also ``_rolls``)
- ``position.csv``: ``t_s,distance_ft`` (CG distance from the trip point; often 3-4 points)
- ``speed.csv``: ``t_s,speed_mph``
- ``gps_speed.csv``: ``t_s,speed_mph`` (pre-trip GPS speed)

``test.yaml`` holds the test: ``test_id``, ``vehicle`` (``name``, ``r_ft`` or ``height_ft`` +
``width_ft``, ``k_ft``), ``surface``, ``source``, ``synthetic``, ``provenance``,
``roll_initiation`` (``t_s``, ``speed_mph``, ``roll_rate_deg_s``, ``roll_angle_rolls``),
``first_contact_s``, ``rest_distance_ft``, ``total_roll_rolls``, ``clock_origin_s``: the
POSIX time of this folder's t = 0, so that its times line up with CAN logs, bags or GPS of the
same test (default 0: the folder's times as they are), ``errors``: the error (one SD) of
one value of a file, by its channel with a unit (``distance_ft``, ``roll_angle_deg``,
``roll_rate_deg_s``, ``speed_mph``, ``gps_speed_mph``; `ingest.record.Channel.error_sd`), and
``dbc``, ``map``: the DBC and signal map of the test's CAN logs and bags given with the
folder, where the command line gives none (`can_maps`). See the README for an example.
"""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fit.model.vehicle import Vehicle
from ingest import quantities as q
from ingest.errors import CorruptInputError, IngestError, MetadataError
from ingest.part import Part
from ingest.record import Channel, RollInitiation, SampleFlag
from ingest.signal_map import named_beside

CSV_FILES = {
    "roll_rate.csv": ("roll_rate", "roll_rate", "rate"),
    "roll_angle.csv": ("roll_angle", "roll_angle", "angle"),
    "position.csv": ("distance", "distance", "length"),
    "speed.csv": ("speed", "speed", "speed"),
    "gps_speed.csv": ("gps_speed", "speed", "speed"),
}
"""File → (record channel, column quantity, kind)."""


def is_video_folder(path: Path) -> bool:
    """A folder with a test.yaml."""
    return path.is_dir() and (path / "test.yaml").is_file()


def _test_yaml(path: Path) -> dict[str, Any]:
    """The folder's test.yaml. Raises IngestError: missing, not UTF-8 or YAML, no test_id."""
    meta_path = path / "test.yaml"
    where = str(meta_path)
    try:
        meta = yaml.safe_load(meta_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise IngestError(f"{path}: no test.yaml") from None
    except UnicodeDecodeError as exc:
        raise CorruptInputError(f"{where}: not UTF-8 text: {exc.reason} at byte "
                                f"{exc.start}") from None
    except yaml.YAMLError as exc:
        raise IngestError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(meta, dict) or "test_id" not in meta:
        raise IngestError(f"{where}: needs at least test_id")
    return meta


def can_maps(path: Path) -> tuple[str | None, str | None]:
    """The folder's test.yaml ``dbc`` and ``map``: the DBC and the signal map of the test's
    CAN logs and bags (a file, relative to the folder, or a shipped DBC's short name, rr3k
    or oxts), None where not given.

    Raises:
        IngestError: as `read_video_folder` for the test.yaml; a value that is not a string.
    """
    meta = _test_yaml(Path(path))
    out: list[str | None] = []
    for key in ("dbc", "map"):
        value = meta.get(key)
        if value is not None and not (isinstance(value, str) and value.strip()):
            raise MetadataError(f"{path / 'test.yaml'}: {key}: give a file name or rr3k / oxts, "
                                f"not {value!r}")
        out.append(None if value is None else named_beside(Path(path), value.strip()))
    return out[0], out[1]


SURFACES = ("pavement", "asphalt", "concrete", "dirt", "soil", "gravel", "grass", "sand")
"""The surfaces a test.yaml may name (one, or several slid on in turn: "pavement/dirt")."""
MAX_DISTANCE_M = 10_000.0
MIN_POSITION_M = -1.0
"""A position read off video or a graph may fall just behind the trip point by its reading
error; further behind is not a distance from it."""
MAX_ROLL_RAD = 1000.0


def _ranged(mapping: Any, base: str, kind: str, where: str, low: float, high: float,
            rule: str) -> float | None:
    """The SI value of ``base`` (as `quantities.value`), refused outside [low, high] SI with
    the key and its value as written.

    Raises:
        MetadataError: a value out of range (``rule`` says what it must be).
    """
    value = q.value(mapping, base, kind, where)
    if value is not None and not (low <= value <= high):
        hit = q.find(mapping.keys(), base, kind, where)
        assert hit is not None
        raise MetadataError(f"{where}: {hit[0]} = {mapping[hit[0]]!r}: {rule}")
    return value


def _errors(spec: Any, where: str) -> dict[str, float]:
    """The ``errors`` mapping: the SI error of one value by channel.

    Raises:
        MetadataError: not a mapping, a key that names no channel with a unit, or an error
            that is not a positive number.
    """
    if spec is None:
        return {}
    if not isinstance(spec, dict):
        raise MetadataError(f"{where}: errors = {spec!r}: must be a mapping (distance_ft, "
                            "roll_angle_deg, ...)")
    at = f"{where}: errors"
    out: dict[str, float] = {}
    for channel, _base, kind in CSV_FILES.values():
        sd = q.value(spec, channel, kind, at)
        if sd is not None:
            if sd <= 0:
                raise MetadataError(f"{at}: {channel} = {sd:g} {q.KIND_SI[kind]}: an error "
                                    "(one standard deviation) must be above 0")
            out[channel] = sd
    known = [k for k in spec if any(q.split(str(k), ch) for ch, _b, _k in CSV_FILES.values())]
    if unknown := sorted(set(map(str, spec)) - set(map(str, known))):
        raise MetadataError(f"{at}: {', '.join(unknown)}: not a channel with a unit "
                            "(distance_ft, roll_angle_deg, roll_rate_deg_s, speed_mph, "
                            "gps_speed_mph)")
    return out


def _surface(value: Any, where: str) -> str | None:
    if value is None or value == "":
        return None
    parts = [p.strip().lower() for p in str(value).split("/")]
    unknown = [p for p in parts if p not in SURFACES]
    if unknown:
        raise MetadataError(f"{where}: surface = {value!r}: {', '.join(unknown)} is not a "
                            f"known surface ({', '.join(SURFACES)}, or several as a/b)")
    return str(value)


def _vehicle(spec: Any, where: str) -> Vehicle | None:
    if spec is None:
        return None
    if not isinstance(spec, dict):
        raise IngestError(f"{where}: vehicle must be a mapping (name, r_ft or height_ft + "
                          "width_ft, k_ft)")
    k = q.value(spec, "k", "length", where)
    r = q.value(spec, "r", "length", where)
    h = q.value(spec, "height", "length", where)
    w = q.value(spec, "width", "length", where)
    if r is None and h is not None and w is not None:
        r = (h + w) / math.pi
    if r is None or k is None:
        raise IngestError(f"{where}: vehicle needs k (k_ft or k_m) and r (r_ft, r_m, or "
                          "height and width)")
    if not 0.3 <= r <= 3.0:
        raise MetadataError(f"{where}: vehicle r = {r:.4g} m: the effective radius "
                            "(H + W)/π must be 0.3–3 m")
    if not 0 < k < r:
        raise MetadataError(f"{where}: vehicle k = {k:.4g} m: the roll radius of gyration must "
                            f"be > 0 and below r ({r:.4g} m)")
    return Vehicle(name=str(spec.get("name", "")), r_m=r, k_m=k, height_m=h, width_m=w)


def _read_csv(path: Path, base: str, kind: str, origin_s: float
              ) -> tuple[Channel, list[str]]:
    where = str(path)
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise IngestError(f"{where}: cannot read: {exc}") from None
    rows = [r for r in rows if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise IngestError(f"{where}: empty file")
    header = [h.strip() for h in rows[0]]
    t_col = q.find(header, "t", "time", where)
    v_col = q.find(header, base, kind, where)
    if t_col is None:
        raise IngestError(f"{where}: no time column (t_s); columns: {', '.join(header)}")
    if v_col is None:
        raise IngestError(f"{where}: no {base} column with a unit (e.g. {base}_"
                          f"{q._example(kind)}); columns: {', '.join(header)}")
    ti, vi = header.index(t_col[0]), header.index(v_col[0])
    t_list, v_list = [], []
    for number, row in enumerate(rows[1:], start=2):
        try:
            t_list.append(float(row[ti]))
            v_list.append(float(row[vi]))
        except (IndexError, ValueError):
            raise IngestError(f"{where}: line {number}: not two numbers in columns "
                              f"{t_col[0]}, {v_col[0]}: {row}") from None
    if not t_list:
        raise IngestError(f"{where}: no data rows")
    t = np.array(t_list) * t_col[1] + origin_s
    v = np.array(v_list) * v_col[1]
    if not np.all(np.isfinite(t)):
        raise IngestError(f"{where}: a time is NaN or infinite (line "
                          f"{int(np.flatnonzero(~np.isfinite(t))[0]) + 2})")
    out = np.isfinite(v) & ((v < MIN_POSITION_M) | (v > MAX_DISTANCE_M))
    if kind == "length" and out.any():
        i = int(np.flatnonzero(out)[0])
        raise MetadataError(f"{where}: line {i + 2}: {v_col[0]} = {v_list[i]!r}: a distance "
                            "from the trip point must be 0–10 km (down to −1 m: a reading "
                            "error near the trip point)")
    warnings = []
    flags = np.zeros(t.size, np.uint8)
    bad = ~np.isfinite(v)
    if bad.any():
        flags[bad] |= np.uint8(SampleFlag.NONFINITE)
        warnings.append(f"{where}: {int(bad.sum())} value(s) NaN or infinite, marked invalid")
    return Channel(t_s=t, values=v, unit=q.KIND_SI[kind], source=f"{where}: {v_col[0]}",
                   flags=flags), warnings


def _shifted(t_s: float | None, origin_s: float) -> float | None:
    return None if t_s is None else t_s + origin_s


def read_video_folder(path: str | Path) -> Part:
    """Read a video-analysis folder: test.yaml and the CSVs it has (none: the test's metadata
    alone, for the other inputs of a test).

    Raises:
        IngestError: missing or invalid test.yaml, CSV files with missing or unit-less columns,
            non-numeric values, times not increasing.
    """
    path = Path(path)
    where = str(path / "test.yaml")
    meta = _test_yaml(path)
    origin = q.value(meta, "clock_origin", "time", where) or 0.0
    channels: dict[str, Channel] = {}
    warnings: list[str] = []
    for name, (channel, base, kind) in CSV_FILES.items():
        if (path / name).is_file():
            ch, found = _read_csv(path / name, base, kind, origin)
            channels[channel] = ch
            warnings += found
    for channel, sd in _errors(meta.get("errors"), where).items():
        if channel in channels:
            channels[channel] = replace(channels[channel], error_sd=sd)
        else:
            warnings.append(f"{where}: errors: {channel} given, but there is no "
                            f"{next(f for f, c in CSV_FILES.items() if c[0] == channel)}")
    ri_spec = meta.get("roll_initiation")
    roll_initiation = None
    if ri_spec is not None:
        if not isinstance(ri_spec, dict):
            raise IngestError(f"{where}: roll_initiation must be a mapping (t_s, speed_mph, ...)")
        t0 = q.value(ri_spec, "t", "time", where)
        if t0 is None:
            raise IngestError(f"{where}: roll_initiation needs t_s")
        roll_initiation = RollInitiation(
            t_s=t0 + origin,
            speed_m_s=_ranged(ri_spec, "speed", "speed", where, 0.0, 100.0,
                              "a trip speed must be 0–100 m/s (0–224 mph)"),
            roll_rate_rad_s=_ranged(ri_spec, "roll_rate", "rate", where, -100.0, 100.0,
                                    "a roll rate must be within ±100 rad/s (±5730 deg/s)"),
            roll_angle_rad=_ranged(ri_spec, "roll_angle", "angle", where, -MAX_ROLL_RAD,
                                   MAX_ROLL_RAD, "a roll angle must be within ±160 rolls"),
            source=where)
    synthetic = meta.get("synthetic", False)
    if not isinstance(synthetic, bool):
        raise IngestError(f"{where}: synthetic must be true or false, got {synthetic!r}")
    raw_provenance = meta.get("provenance") or {}
    if not isinstance(raw_provenance, dict):
        raise MetadataError(f"{where}: provenance = {raw_provenance!r}: must be a mapping "
                            "(note, generator, ...)")
    provenance = {str(k): str(v) for k, v in raw_provenance.items()}
    if meta.get("source"):
        provenance["test_source"] = str(meta["source"])
    return Part(
        source=str(path), channels=channels, test_id=str(meta["test_id"]),
        vehicle=_vehicle(meta.get("vehicle"), where),
        surface=_surface(meta.get("surface"), where),
        synthetic=synthetic, provenance=provenance, roll_initiation=roll_initiation,
        first_contact_s=_shifted(q.value(meta, "first_contact", "time", where), origin),
        rest_distance_m=_ranged(meta, "rest_distance", "length", where, 0.0, MAX_DISTANCE_M,
                                "a rest distance must be 0–10 km"),
        total_roll_rad=_ranged(meta, "total_roll", "angle", where, 0.0, MAX_ROLL_RAD,
                               "a total roll angle must be 0–160 rolls"),
        warnings=tuple(warnings),
    )
