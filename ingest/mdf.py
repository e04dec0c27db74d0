"""ASAM MDF4 files (``.mf4``), as CAN data loggers (CSS CANedge, Vector, ETAS, IPETRONIK) and
measurement systems write them.

Two kinds, told apart by their channels:

- **CAN bus logs** (ASAM bus logging: ``CAN_DataFrame`` channels): the frames are read as
  arrays, every data-frame group at once (`bus_frames`: the same frames python-can's
  MF4Reader yields one by one, 9× faster), and decoded with a DBC or signal map, as any CAN
  log (`ingest.can_decode`);
- **decoded signals** (channels with a unit): read by asammdf; a channel map (`MdfMap`, the
  ``--map`` YAML with ``channel:`` entries) names which channel is which record channel, the
  unit coming from the file (or the map's ``unit:`` where the file gives none).

Times: the file's start time plus each channel's time stamps (absolute POSIX time).
"""

from __future__ import annotations

import gc
import logging
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ingest.can_decode import decode
from ingest.can_frames import Frames
from ingest.errors import CorruptInputError, IngestError, MetadataError, reading
from ingest.part import Part
from ingest.quality import QualityOptions, assess, describe
from ingest.record import CHANNEL_UNITS, Channel, SampleFlag
from ingest.signal_map import MAPPABLE, SignalMap, map_sign
from ingest.unit_names import si_factor

BUS_CHANNEL = "CAN_DataFrame.ID"
"""A channel of ASAM's CAN bus logging: the file is a bus log."""


@dataclass(frozen=True)
class MdfChannel:
    """One record channel from an MDF channel: its name, sign (REP 103), unit override."""

    channel: str
    name: str
    sign: float = 1.0
    unit: str | None = None


@dataclass(frozen=True)
class MdfMap:
    """Which MDF channel is which record channel (a ``--map`` with ``channel:`` entries)."""

    source: str
    channels: tuple[MdfChannel, ...]


def is_mdf_map(spec: Any) -> bool:
    """Whether a parsed map YAML maps MDF channels (``channel:``) rather than DBC signals."""
    return isinstance(spec, dict) and any(
        isinstance(v, dict) and "channel" in v for k, v in spec.items() if k != "dbc")


def load_mdf_map(path: str | Path, spec: Any) -> MdfMap:
    """A channel map from its parsed YAML ``spec`` (read from ``path``):
    ``roll_rate: {channel: NAME, sign: 1, unit: deg/s}``.

    Raises:
        MetadataError: an unknown record channel, a missing channel name, a bad sign.
    """
    where = str(path)
    out = []
    for channel, entry in (spec or {}).items():
        if channel == "dbc":
            continue
        if channel not in MAPPABLE:
            raise MetadataError(f"{where}: unknown channel {channel!r}; mappable: "
                                f"{', '.join(MAPPABLE)}")
        if not isinstance(entry, dict) or not entry.get("channel"):
            raise MetadataError(f"{where}: {channel} needs 'channel' (the MDF channel name)")
        out.append(MdfChannel(channel, str(entry["channel"]), map_sign(entry, where, channel),
                              str(entry["unit"]) if entry.get("unit") else None))
    if not out:
        raise MetadataError(f"{where}: maps no channel")
    return MdfMap(where, tuple(out))


def _quiet_half_open(previous: Callable[[Any], object]) -> Callable[[Any], object]:
    """An unraisable-exception hook that drops the error asammdf's ``MDF4.__del__`` raises for
    an object whose constructor failed (it closes a file it never opened) and passes any other
    to ``previous``."""
    def hook(unraisable: Any) -> None:
        if getattr(unraisable.object, "__qualname__", "") != "MDF4.__del__":
            previous(unraisable)
    return hook


def open_mdf(path: Path) -> Any:
    """An open asammdf ``MDF`` of ``path`` (a context manager: close it).

    Raises:
        CorruptInputError: asammdf cannot read the file; the half-built object it leaves is
            disposed of here, quietly (its finaliser would print a traceback).
    """
    from asammdf import MDF

    # what asammdf logs of a corrupt file is said in the error raised here, on one line
    logging.getLogger("asammdf").setLevel(logging.CRITICAL)
    failure: CorruptInputError | None = None
    previous = sys.unraisablehook
    sys.unraisablehook = _quiet_half_open(previous)
    try:
        try:
            with reading(path, "an MDF4 file"):
                return MDF(path)
        except CorruptInputError as exc:
            exc.__context__ = exc.__cause__ = None
            failure = exc.with_traceback(None)
        gc.collect()  # the failed constructor's frames hold the half-built object
    finally:
        sys.unraisablehook = previous
    raise failure


def bus_frames(path: str | Path) -> Frames:
    """The CAN data frames (classic and CAN FD) of an MDF4 bus log, in time order.

    Raises:
        IngestError: not a bus log, or no data frame.
    """
    path = Path(path)
    parts: list[tuple[Any, ...]] = []
    with open_mdf(path) as mdf:
        if BUS_CHANNEL not in mdf.channels_db:
            raise IngestError(f"{path}: no CAN_DataFrame channels: not an MDF4 CAN bus log")
        start = mdf.start_time.timestamp()
        for group, _ in mdf.channels_db[BUS_CHANNEL]:
            def get(name: str, group: int = group) -> Any:
                return mdf.get(name, group=group)
            ids = get("CAN_DataFrame.ID")
            ide = get("CAN_DataFrame.IDE").samples
            data = get("CAN_DataFrame.DataBytes").samples
            length = get("CAN_DataFrame.DataLength").samples
            parts.append((start + ids.timestamps, ids.samples, ide, length, data))
        errors = sum(mdf.get("CAN_ErrorFrame.ID", group=g).samples.size
                     for g, _ in mdf.channels_db.get("CAN_ErrorFrame.ID", []))
        remotes = sum(mdf.get("CAN_RemoteFrame.ID", group=g).samples.size
                      for g, _ in mdf.channels_db.get("CAN_RemoteFrame.ID", []))
    t = np.concatenate([p[0] for p in parts]).astype(np.float64)
    ident = np.concatenate([p[1] for p in parts]).astype(np.uint32)
    ext = np.concatenate([p[2] for p in parts]).astype(bool)
    dlc = np.concatenate([p[3] for p in parts]).astype(np.int64)
    width = max(p[4].shape[1] for p in parts)
    data = np.concatenate([np.pad(p[4], ((0, 0), (0, width - p[4].shape[1])))
                           for p in parts]).astype(np.uint8)
    fd = dlc > 8
    order = np.argsort(t, kind="stable")
    frames = Frames(t_s=t[order], arbitration_id=ident[order], is_extended=ext[order],
                    dlc=dlc[order].astype(np.uint8),
                    data=np.ascontiguousarray(data[order][:, : 64 if fd.any() else 8]),
                    source=str(path), error_frames=int(errors), remote_frames=int(remotes),
                    fd_frames=int(np.count_nonzero(fd)))
    if len(frames) == 0:
        raise IngestError(f"{path}: no CAN data frames in the log")
    return frames


def read_mdf(path: str | Path, signal_map: SignalMap | None, mdf_map: MdfMap | None,
             options: QualityOptions = QualityOptions()) -> Part:
    """Read an MDF4 file: a CAN bus log (with ``signal_map``) or decoded signals (with
    ``mdf_map``).

    Raises:
        IngestError: a bus log without a DBC or map, decoded signals without a channel map, a
            mapped channel the file lacks, a unit that is not the channel's.
    """
    path = Path(path)
    with open_mdf(path) as mdf:
        if BUS_CHANNEL not in mdf.channels_db:
            return _decoded_signals(mdf, path, mdf_map, options)
    if signal_map is None:
        raise IngestError(f"{path}: an MDF4 CAN bus log needs a DBC (--dbc FILE, or rr3k / "
                          "oxts) or a signal map (--map FILE)")
    decoded, report = decode(bus_frames(path), signal_map, options)
    return Part(source=str(path), channels=decoded, warnings=report.warnings,
                provenance={f"dbc:{path.name}": Path(signal_map.dbc_path).name})


def _decoded_signals(mdf: Any, path: Path, mdf_map: MdfMap | None,
                     options: QualityOptions) -> Part:
    """The mapped channels of an open MDF4 file of decoded signals."""
    names = sorted(n for n in mdf.channels_db if n not in ("time", "t"))
    if mdf_map is None:
        shown = ", ".join(names[:8]) + (" ..." if len(names) > 8 else "")
        raise IngestError(f"{path}: an MDF4 file of decoded signals ({shown}); name the "
                          "channels with --map (roll_rate: {channel: NAME, sign: 1})")
    start = mdf.start_time.timestamp()
    channels: dict[str, Channel] = {}
    warnings: list[str] = []
    for spec in mdf_map.channels:
        if spec.name not in mdf.channels_db:
            raise IngestError(f"{path}: no channel {spec.name!r} ({mdf_map.source} maps "
                              f"{spec.channel} to it); the file has: "
                              f"{', '.join(names[:12])}")
        sig = mdf.get(spec.name)
        where = f"{path}: {spec.name}"
        unit = spec.unit or (sig.unit or None)
        factor, si = si_factor(unit, where)
        if si != CHANNEL_UNITS[spec.channel]:
            raise IngestError(f"{where}: unit {unit!r} is not a unit of {spec.channel}")
        t = start + np.asarray(sig.timestamps, dtype=np.float64)
        v = np.asarray(sig.samples, dtype=np.float64) * factor * spec.sign
        flags = assess(t, v, is_rate=spec.channel == "roll_rate", options=options)
        warnings += describe(where, t, flags & ~np.uint8(SampleFlag.DROPOUT))
        channels[spec.channel] = Channel(t_s=t, values=v, unit=si, source=where,
                                         flags=flags)
    return Part(source=str(path), channels=channels, warnings=tuple(warnings))
