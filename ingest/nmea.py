"""GPS speed from NMEA 0183 logs (RMC, VTG, GGA), parsed with pynmea2.

A line is a sentence, optionally after a logger's POSIX timestamp (``1700000000.125 $GPRMC,...``
or with a comma). Without one, times come from the sentences (RMC date and time, GGA time; VTG
takes its epoch's time). One speed per epoch: VTG's km/h where present, else RMC's knots.
The fix is honoured: RMC status V, GGA quality 0 or VTG mode N mark the epoch ``NO_FIX``.
The antenna rotates during a roll, so speeds after roll initiation are flagged later, when the
record is assembled.
"""

from __future__ import annotations

import datetime as dt
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pynmea2

from fit.model.units import KMH_M_S, KNOT_M_S
from ingest.errors import IngestError
from ingest.part import Part
from ingest.record import Channel, SampleFlag

_PREFIX = re.compile(r"^\s*(?P<t>\d+(?:\.\d+)?)[\s,;]+(?P<s>[$!].*)$")


_SENTENCE = re.compile(r"\$[A-Z]{2}(RMC|VTG|GGA|GSA|GSV|GLL|ZDA|GNS)\b")
SNIFF_LINES = 200
"""How many lines of a text file are looked at for an NMEA sentence (captures may begin with
comments, receiver banners and proprietary sentences)."""


def looks_like_nmea(path: Path) -> bool:
    """True if one of a text file's first `SNIFF_LINES` lines holds a standard NMEA sentence
    (any talker: GP, GN, GL, GA, BD, ...)."""
    try:
        with path.open("r", encoding="ascii", errors="replace") as fh:
            for _, line in zip(range(SNIFF_LINES), fh, strict=False):
                if _SENTENCE.search(line):
                    return True
    except OSError:
        return False
    return False


def _other_line(text: str) -> str | None:
    """What a line that is no standard NMEA sentence is (comment, proprietary, AIS, text,
    binary), or None for a standard sentence (or one that may be, to be parsed)."""
    if text.startswith("#"):
        return "comment"
    if not text.isascii() or any(ord(c) < 32 for c in text):
        return "binary"
    if text.startswith("!"):
        return "AIS"
    if text.startswith("$P"):
        return "proprietary"
    if len(text) > 6 and text[0] == "$" and text[3:6] == "TXT":
        return "text"
    return None


@dataclass
class _Epoch:
    t_s: float
    speed_kmh: float | None = None
    speed_kn: float | None = None
    fix: bool = True
    sources: set[str] = field(default_factory=set)


def read_nmea(path: str | Path) -> Part:
    """Read GPS speed from an NMEA log.

    Raises:
        IngestError: no readable sentence, no speed, or no sample with a valid fix.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="ascii", errors="replace").splitlines()
    except OSError as exc:
        raise IngestError(f"{path}: cannot read: {exc}") from None
    epochs: dict[float, _Epoch] = {}
    bad: list[int] = []
    date: dt.date | None = None
    last_t: float | None = None
    skipped: dict[str, int] = {}
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text:
            continue
        prefix_t: float | None = None
        if m := _PREFIX.match(text):
            prefix_t, text = float(m["t"]), m["s"]
        other = _other_line(text)
        if other is not None:
            skipped[other] = skipped.get(other, 0) + 1
            continue
        try:
            msg = pynmea2.parse(text)
        except (pynmea2.ParseError, ValueError, AttributeError):
            bad.append(number)
            continue
        kind = getattr(msg, "sentence_type", "")
        if kind not in ("RMC", "VTG", "GGA"):
            continue
        t = prefix_t
        try:  # pynmea2 leaves a malformed date or time field as the string it read
            datestamp = getattr(msg, "datestamp", None) if kind == "RMC" else None
            timestamp = getattr(msg, "timestamp", None)
        except (TypeError, ValueError):
            bad.append(number)
            continue
        if (datestamp is not None and not isinstance(datestamp, dt.date)) or (
                timestamp is not None and not isinstance(timestamp, dt.time)):
            bad.append(number)
            continue
        if datestamp:
            date = datestamp
        if t is None and kind in ("RMC", "GGA") and timestamp:
            if date is None:
                continue  # a GGA before the first RMC: no date yet
            stamp = dt.datetime.combine(date, timestamp)
            if stamp.tzinfo is None:
                stamp = stamp.replace(tzinfo=dt.UTC)
            t = stamp.timestamp()
        if t is None:
            t = last_t  # VTG: the epoch of the sentence before it
        if t is None:
            continue
        last_t = t
        ep = epochs.setdefault(t, _Epoch(t))
        ep.sources.add(kind)
        try:
            if kind == "RMC":
                ep.fix &= msg.status == "A"
                if msg.spd_over_grnd not in (None, ""):
                    ep.speed_kn = float(msg.spd_over_grnd)
            elif kind == "VTG":
                if getattr(msg, "faa_mode", "") == "N":
                    ep.fix = False
                if msg.spd_over_grnd_kmph not in (None, ""):
                    ep.speed_kmh = float(msg.spd_over_grnd_kmph)
                elif msg.spd_over_grnd_kts not in (None, ""):
                    ep.speed_kn = float(msg.spd_over_grnd_kts)
            else:
                ep.fix &= int(msg.gps_qual or 0) > 0
        except (TypeError, ValueError):
            bad.append(number)
    warnings = []
    if skipped:
        warnings.append(f"{path}: skipped " + ", ".join(
            f"{n} {kind} line(s)" for kind, n in sorted(skipped.items())))
    if bad:
        shown = ", ".join(str(n) for n in bad[:5]) + (" ..." if len(bad) > 5 else "")
        warnings.append(f"{path}: skipped {len(bad)} line(s) that are not valid NMEA "
                        f"(checksum or syntax): line {shown}")
    speeds = [(ep.t_s, ep.speed_kmh * KMH_M_S if ep.speed_kmh is not None
               else ep.speed_kn * KNOT_M_S if ep.speed_kn is not None else None, ep.fix)
              for ep in sorted(epochs.values(), key=lambda e: e.t_s)]
    speeds = [(t, v, fix) for t, v, fix in speeds if v is not None]
    if not speeds:
        raise IngestError(f"{path}: no GPS speed (no RMC or VTG sentence with a speed)")
    times = np.array([s[0] for s in speeds], dtype=np.float64)
    v = np.array([s[1] for s in speeds], dtype=np.float64)
    fix = np.array([s[2] for s in speeds], dtype=bool)
    if not fix.any():
        raise IngestError(f"{path}: no GPS fix: {fix.size} speed sample(s), none with a valid "
                          "fix (RMC status A, GGA quality > 0)")
    flags = np.where(fix, 0, SampleFlag.NO_FIX).astype(np.uint8)
    if not fix.all():
        warnings.append(f"{path}: {int((~fix).sum())} of {fix.size} GPS epochs without a fix")
    channel = Channel(t_s=times, values=v, unit="m/s", source=f"{path}: NMEA speed over ground",
                      flags=flags)
    return Part(source=str(path), channels={"gps_speed": channel}, warnings=tuple(warnings))
