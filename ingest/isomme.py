"""ISO-MME (ISO/TS 13499) crash-test data: the vehicle roll-rate channel, by a small reader.

``pyisomme`` was considered and not used: it pins numpy 1.26, scipy 1.12 and matplotlib 3.7
and pulls in plotly, kaleido and astropy; the part of the format needed here is small.

A data set is a folder with ``<test>.mme`` (``Name :value`` lines) and ``Channel/`` holding
``<test>.chn`` and one file per channel (``<test>.001`` ...): ``Name :value`` header lines,
then one value per line. The roll rate is the channel whose 16-character code is
``..VEHC......AVX.`` (vehicle, any position and fine location, angular velocity about x),
with ``Unit``, ``Time of first sample`` and ``Sampling interval`` from its header.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ingest.errors import IngestError
from ingest.part import Part
from ingest.quality import QualityOptions, assess, describe
from ingest.record import Channel, SampleFlag
from ingest.unit_names import to_si

ROLL_RATE_CODE = re.compile(r"^..VEHC.{6}AVX.$")


def is_isomme(path: Path) -> bool:
    """A folder holding an .mme file (or an .mme file)."""
    if path.is_file():
        return path.suffix.lower() == ".mme"
    return path.is_dir() and any(path.glob("*.mme"))


def parse_header(lines: list[str]) -> tuple[dict[str, str], int]:
    """``Name :value`` lines → mapping, and the index of the first line after them."""
    info: dict[str, str] = {}
    for i, line in enumerate(lines):
        if ":" not in line:
            return info, i
        name, _, value = line.partition(":")
        info[name.strip()] = value.strip()
    return info, len(lines)


def _read_lines(path: Path) -> list[str]:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise IngestError(f"{path}: cannot read: {exc}") from None
    return [ln for ln in raw.decode("iso-8859-1").splitlines() if ln.strip()]


def read_isomme(path: str | Path, options: QualityOptions = QualityOptions()) -> Part:
    """Read the vehicle roll-rate channel of an ISO-MME data set.

    Raises:
        IngestError: no .mme file, no channel folder, no roll-rate channel (or several), a
            header without unit, first-sample time or interval, or values that are not numbers.
    """
    path = Path(path)
    folder = path.parent if path.is_file() else path
    mme = sorted(folder.glob("*.mme"))
    if not mme:
        raise IngestError(f"{folder}: no .mme file (not an ISO-MME data set)")
    test_info, _ = parse_header(_read_lines(mme[0]))
    chan_dir = next((d for d in folder.iterdir() if d.is_dir() and d.name.lower() == "channel"),
                    None)
    if chan_dir is None:
        raise IngestError(f"{folder}: no Channel folder")
    candidates = []
    for f in sorted(chan_dir.iterdir()):
        if not re.fullmatch(r"\.\d{3}", f.suffix):
            continue
        lines = _read_lines(f)
        info, start = parse_header(lines)
        code = info.get("Channel code", "")
        if ROLL_RATE_CODE.match(code):
            candidates.append((f, info, lines[start:]))
    if not candidates:
        raise IngestError(f"{chan_dir}: no vehicle roll-rate channel (code ..VEHC......AVX.)")
    if len(candidates) > 1:
        names = ", ".join(f"{info.get('Channel code', '')} ({f.name})"
                          for f, info, _ in candidates)
        raise IngestError(f"{chan_dir}: several roll-rate channels: {names}")
    f, info, data_lines = candidates[0]
    where = f"{f}: {info.get('Channel code')}"
    try:
        t0 = float(info["Time of first sample"])
        dt = float(info["Sampling interval"])
    except (KeyError, ValueError):
        raise IngestError(f"{where}: the header needs numeric 'Time of first sample' and "
                          "'Sampling interval'") from None
    if not dt > 0:
        raise IngestError(f"{where}: sampling interval must be > 0, got {dt}")
    try:  # ISO-MME marks a sample it has no value for NOVALUE: flagged, not refused
        values = np.array([np.nan if x.strip().upper() == "NOVALUE" else float(x)
                           for x in data_lines], dtype=np.float64)
    except ValueError as exc:
        raise IngestError(f"{where}: a value is not a number: {exc}") from None
    stated = info.get("Number of samples")
    if stated is not None and stated.isdigit() and int(stated) != values.size:
        raise IngestError(f"{where}: {values.size} values, the header says {stated} (truncated?)")
    si, unit = to_si(values, info.get("Unit"), where)
    if unit != "rad/s":
        raise IngestError(f"{where}: unit {info.get('Unit')!r} is not an angular velocity")
    t = np.asarray(t0 + dt * np.arange(values.size), dtype=np.float64)
    flags = assess(t, si, is_rate=True, options=options)
    channel = Channel(t_s=t, values=si, unit=unit, source=where, flags=flags)
    warnings = describe(where, t, flags & ~np.uint8(SampleFlag.DROPOUT))
    test_id = test_info.get("Laboratory test ref. number") or test_info.get("Test number")
    return Part(source=str(folder), channels={"roll_rate": channel},
                test_id=test_id or None, warnings=tuple(warnings))
