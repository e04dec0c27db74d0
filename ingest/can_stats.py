"""What a CAN log holds without a DBC: per identifier, as candump's statistics would list it.

`frame_stats` reads every frame through python-can's reader for the format (classic and
CAN FD); `describe_frames` prints a table; `FrameStats.as_json` the same as strict JSON.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ingest.can_frames import open_reader
from ingest.errors import IngestError, reading
from ingest.library_log import library_warnings


@dataclass(frozen=True)
class IdStats:
    """The frames of one identifier (times in s on the log's clock)."""

    frame_id: int
    extended: bool
    count: int
    first_s: float
    last_s: float
    dlcs: tuple[int, ...]
    fd: bool

    @property
    def rate_hz(self) -> float | None:
        """Frames per second over their span (None for a single frame)."""
        span = self.last_s - self.first_s
        return (self.count - 1) / span if self.count > 1 and span > 0 else None

    @property
    def label(self) -> str:
        """The identifier as candump writes it: 3 hex digits for 11 bits, 8 for 29."""
        return f"{self.frame_id:08X}" if self.extended else f"{self.frame_id:03X}"


@dataclass(frozen=True)
class FrameStats:
    """Every identifier of a log, and the frames kept apart."""

    source: str
    ids: tuple[IdStats, ...]
    error_frames: int
    remote_frames: int
    reader_warnings: tuple[str, ...] = ()
    """What python-can's reader logged while reading, one line per kind
    (`ingest.library_log`)."""

    @property
    def frames(self) -> int:
        """Data frames in all."""
        return sum(i.count for i in self.ids)

    def as_json(self) -> dict[str, Any]:
        """The statistics as JSON-ready values (no NaN: a missing rate is null)."""
        return {"source": self.source, "frames": self.frames,
                "error_frames": self.error_frames, "remote_frames": self.remote_frames,
                "reader_warnings": list(self.reader_warnings),
                "ids": [{"id": i.frame_id, "id_hex": i.label, "extended": i.extended,
                         "count": i.count, "first_s": i.first_s, "last_s": i.last_s,
                         "rate_hz": i.rate_hz, "dlc": list(i.dlcs), "fd": i.fd}
                        for i in self.ids]}


def frame_stats(path: str | Path) -> FrameStats:
    """Read a CAN log's frames and count them per identifier.

    Raises:
        IngestError: an unreadable log (`CorruptInputError` for what the reader raises), or
            one with no frame at all.
    """
    path = Path(path)
    if not path.is_file():
        raise IngestError(f"{path}: no such file")
    per: dict[tuple[int, bool], list[Any]] = {}
    errors = remotes = 0
    with (reading(path, "a CAN log"), library_warnings("can") as said,
          open_reader(path) as reader):
        for msg in reader:
            if msg.is_error_frame:
                errors += 1
                continue
            if msg.is_remote_frame:
                remotes += 1
                continue
            key = (int(msg.arbitration_id), bool(msg.is_extended_id))
            t = float(msg.timestamp)
            entry = per.get(key)
            if entry is None:
                per[key] = [1, t, t, {len(msg.data)}, bool(msg.is_fd)]
            else:
                entry[0] += 1
                entry[1], entry[2] = min(entry[1], t), max(entry[2], t)
                entry[3].add(len(msg.data))
                entry[4] |= bool(msg.is_fd)
    if not per and not errors and not remotes:
        raise IngestError(f"{path}: no CAN frames in the log")
    ids = tuple(IdStats(fid, ext, e[0], e[1], e[2], tuple(sorted(e[3])), e[4])
                for (fid, ext), e in sorted(per.items(), key=lambda kv: (kv[0][1], kv[0][0])))
    return FrameStats(str(path), ids, errors, remotes, said.summary())


def describe_frames(stats: FrameStats) -> str:
    """A table of the identifiers: count, rate, DLCs, FD, time span."""
    lines = [f"CAN log {stats.source}: {stats.frames} data frames, {len(stats.ids)} "
             f"identifiers (no DBC given: frames only; decode with --dbc or --map)"]
    lines.append(f"  {'id':>8}  {'bits':>4}  {'frames':>8}  {'rate Hz':>9}  {'DLC':<10} "
                 f"{'FD':<3} span s")
    for i in stats.ids:
        rate = f"{i.rate_hz:9.1f}" if i.rate_hz is not None else f"{'-':>9}"
        lines.append(f"  {i.label:>8}  {29 if i.extended else 11:>4}  {i.count:>8}  {rate}  "
                     f"{','.join(str(d) for d in i.dlcs):<10} {'yes' if i.fd else 'no':<3} "
                     f"{i.first_s:.3f} to {i.last_s:.3f}")
    if stats.error_frames or stats.remote_frames:
        lines.append(f"  also {stats.error_frames} error and {stats.remote_frames} remote "
                     "frame(s)")
    lines += [f"  ! {said}" for said in stats.reader_warnings]
    return "\n".join(lines)
