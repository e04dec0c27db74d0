"""CAN frames as numpy arrays, read from log files through python-can's readers.

One reader per log format, as python-can has them: candump ``.log`` (CanutilsLogReader),
Vector ``.asc`` (ASCReader, absolute timestamps) and ``.blf`` (BLFReader), PEAK ``.trc``
(TRCReader). The readers yield frames; decoding the signals is `ingest.can_decode`'s job. A
BLF of classic frames is read in bulk by `ingest.blf_bulk` (the same frames, as arrays),
python-can's reader taking over for what that does not read.
"""

from __future__ import annotations

import gzip
import struct
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ingest.errors import CorruptInputError, IngestError, UnknownFormatError
from ingest.library_log import library_warnings

if TYPE_CHECKING:  # python-can is imported where a log is opened (0.5 s: it loads asammdf)
    import can

CAN_LOG_SUFFIXES = (".log", ".asc", ".blf", ".trc")
GZIP_SUFFIXES = (".log.gz", ".asc.gz", ".trc.gz")
"""Text CAN logs compressed with gzip (read through a decompressing stream)."""


def log_suffix(path: Path) -> str:
    """The log format's suffix: ".asc" for ``x.asc`` and ``x.asc.gz``."""
    suffix = path.suffix.lower()
    return Path(path.stem).suffix.lower() if suffix == ".gz" else suffix


@dataclass(frozen=True)
class Frames:
    """CAN frames (classic, up to 8 data bytes, and CAN FD, up to 64) in arrival order.

    Attributes:
        t_s: timestamps, s (absolute POSIX time where the log has it).
        arbitration_id: CAN identifiers.
        is_extended: 29-bit identifiers.
        dlc: data length of each frame, bytes.
        data: the data bytes, zero-padded: shape (N, 8), or (N, 64) where CAN FD frames of
            more than 8 bytes are among them.
        source: the file (or topic) the frames came from.
        error_frames, remote_frames: frames skipped, by kind.
        fd_frames: CAN FD frames of more than 8 data bytes among them.
        reader_warnings: what python-can's reader logged while reading (lines it could not
            parse and skipped, ...), one line per kind (`ingest.library_log`).
    """

    t_s: npt.NDArray[np.float64]
    arbitration_id: npt.NDArray[np.uint32]
    is_extended: npt.NDArray[np.bool_]
    dlc: npt.NDArray[np.uint8]
    data: npt.NDArray[np.uint8]
    source: str
    error_frames: int = 0
    remote_frames: int = 0
    fd_frames: int = 0
    reader_warnings: tuple[str, ...] = ()

    def __len__(self) -> int:
        return int(self.t_s.size)

    def select(self, mask: npt.NDArray[np.bool_]) -> Frames:
        """The frames where ``mask`` is True."""
        return Frames(self.t_s[mask], self.arbitration_id[mask], self.is_extended[mask],
                      self.dlc[mask], self.data[mask], self.source)


class FrameCollector:
    """Accumulates frames one by one (from any source) into `Frames`."""

    def __init__(self, source: str) -> None:
        self.source = source
        self._t: list[float] = []
        self._id: list[int] = []
        self._ext: list[bool] = []
        self._dlc: list[int] = []
        self._data = bytearray()
        self.error_frames = 0
        self.remote_frames = 0
        self._fd: list[tuple[int, bytes]] = []
        self.seen = 0
        """Messages seen by `extend` (for error messages: where reading stopped)."""

    @property
    def fd_frames(self) -> int:
        """CAN FD frames of more than 8 bytes collected."""
        return len(self._fd)

    def add(self, t_s: float, arbitration_id: int, is_extended: bool, data: bytes | bytearray,
            *, is_error: bool = False, is_remote: bool = False) -> None:
        """Add one frame (up to 64 data bytes); error and remote frames are counted, not
        kept."""
        if is_error:
            self.error_frames += 1
            return
        if is_remote:
            self.remote_frames += 1
            return
        n = len(data)
        if n > 64:
            self.error_frames += 1
            return
        if n > 8:  # CAN FD: kept aside, the 8-byte rows stay compact
            self._fd.append((len(self._t), bytes(data)))
            data = b""
        self._t.append(t_s)
        self._id.append(arbitration_id)
        self._ext.append(is_extended)
        self._dlc.append(n)
        self._data += data
        if len(data) < 8:
            self._data += bytes(8 - len(data))

    def add_block(self, t_s: npt.NDArray[np.float64], arbitration_id: npt.NDArray[Any],
                  is_extended: npt.NDArray[np.bool_], dlc: npt.NDArray[Any],
                  data: npt.NDArray[np.uint8], *, is_error: npt.NDArray[np.bool_],
                  is_remote: npt.NDArray[np.bool_]) -> None:
        """Add classic frames as arrays (as `add` adds each): data rows of 8 bytes, zero past
        each frame's length (``dlc`` ≤ 8); error and remote frames counted, not kept."""
        keep = ~(is_error | is_remote)
        self.error_frames += int(np.count_nonzero(is_error))
        self.remote_frames += int(np.count_nonzero(is_remote & ~is_error))
        self._t += t_s[keep].tolist()
        self._id += arbitration_id[keep].astype(np.int64).tolist()
        self._ext += is_extended[keep].tolist()
        self._dlc += dlc[keep].astype(np.int64).tolist()
        self._data += np.ascontiguousarray(data[keep], dtype=np.uint8).tobytes()

    def extend(self, messages: Iterable[can.Message]) -> int:
        """Add python-can messages (as `add` does, one loop with the classic frames' fast
        path); returns how many were seen. A reader's exception passes through, with
        `seen` saying how many messages came before it."""
        t_add, id_add, ext_add, dlc_add = (self._t.append, self._id.append, self._ext.append,
                                           self._dlc.append)
        rows = self._data
        pad = [bytes(8 - n) for n in range(9)]
        self.seen = 0
        for msg in messages:
            self.seen += 1
            data = msg.data
            n = len(data)
            if n > 8 or msg.is_error_frame or msg.is_remote_frame:
                self.add(msg.timestamp, msg.arbitration_id, msg.is_extended_id, data,
                         is_error=msg.is_error_frame, is_remote=msg.is_remote_frame)
                continue
            t_add(msg.timestamp)
            id_add(msg.arbitration_id)
            ext_add(msg.is_extended_id)
            dlc_add(n)
            rows += data
            rows += pad[n]
        return self.seen

    def _rows(self) -> npt.NDArray[np.uint8]:
        rows = np.frombuffer(bytes(self._data), dtype=np.uint8).reshape(-1, 8).copy()
        if not self._fd:
            return rows
        wide = np.zeros((rows.shape[0], 64), dtype=np.uint8)
        wide[:, :8] = rows
        for i, data in self._fd:
            wide[i, : len(data)] = np.frombuffer(data, dtype=np.uint8)
        return wide

    def frames(self) -> Frames:
        """The frames collected so far."""
        return Frames(
            t_s=np.array(self._t, dtype=np.float64),
            arbitration_id=np.array(self._id, dtype=np.uint32),
            is_extended=np.array(self._ext, dtype=bool),
            dlc=np.array(self._dlc, dtype=np.uint8),
            data=self._rows(),
            source=self.source,
            error_frames=self.error_frames,
            remote_frames=self.remote_frames,
            fd_frames=self.fd_frames,
        )


def is_blf(path: Path) -> bool:
    """Whether a file begins as a BLF does (its LOGG signature), whatever its name."""
    if not path.is_file():
        return False
    try:
        with path.open("rb") as fh:
            return fh.read(4) == b"LOGG"
    except OSError:
        return False


def open_reader(path: Path) -> can.io.generic.MessageReader:
    """python-can's reader for the log's format (a context manager that closes the file).

    Raises:
        UnknownFormatError: not a CAN log format this reads.
    """
    import can

    suffix = log_suffix(path)
    source: Any = path
    if path.suffix.lower() == ".gz":
        if suffix == ".blf":
            raise UnknownFormatError(f"{path}: a compressed BLF; BLF compresses itself, "
                                     "give it uncompressed")
        # closed with the reader (python-can's readers close the file they are given)
        source = gzip.open(path, "rt", encoding="utf-8", errors="replace")  # noqa: SIM115
    if suffix == ".asc":
        return can.ASCReader(source, relative_timestamp=False)
    if suffix == ".blf" or is_blf(path):
        return can.BLFReader(source)
    if suffix == ".log":
        return can.CanutilsLogReader(source)
    if suffix == ".trc":
        return can.TRCReader(source)
    if suffix == ".mf4":  # an ASAM MDF4 bus log, through asammdf
        return can.MF4Reader(source)
    raise UnknownFormatError(f"{path}: not a CAN log this reads (suffixes: "
                             f"{', '.join(CAN_LOG_SUFFIXES + GZIP_SUFFIXES)})")


def _candump_line(path: Path, frames_read: int) -> str:
    """For a candump log, where its reader stopped: ", line N: 'text'" (every non-blank line
    of a candump log is one frame, so the bad line is the one after ``frames_read`` of them);
    "" for the other formats or an unreadable file."""
    if path.suffix.lower() != ".log":  # not for .log.gz either
        return ""
    try:
        with path.open(encoding="utf-8", errors="replace") as fh:
            seen = 0
            for number, line in enumerate(fh, start=1):
                if line.strip():
                    if seen == frames_read:
                        text = line.strip()
                        return f", line {number}: {text[:80]!r}"
                    seen += 1
    except OSError:
        pass
    return ""


def _check_blf_complete(path: Path) -> None:
    """A BLF header states the file size; a shorter file was cut off while being written."""
    with path.open("rb") as fh:
        head = fh.read(48)
    if len(head) < 48 or head[:4] != b"LOGG":
        raise IngestError(f"{path}: not a BLF file (no LOGG header)")
    (stated_size,) = struct.unpack_from("<Q", head, 16)
    actual = path.stat().st_size
    if stated_size and actual < stated_size:
        raise IngestError(f"{path}: truncated BLF: the header says {stated_size} bytes, the file "
                          f"has {actual}")


def read_can_log(path: str | Path) -> Frames:
    """Read every classic CAN frame of a log file; what python-can's reader logs while it
    reads (lines it skipped) is in `Frames.reader_warnings`, not on stderr.

    Raises:
        IngestError: unknown suffix, unreadable or truncated file, or no frames at all.
    """
    path = Path(path)
    if not path.is_file():
        raise IngestError(f"{path}: no such file")
    if path.suffix.lower() == ".mf4":  # read as arrays, not frame by frame
        from ingest.mdf import bus_frames

        return bus_frames(path)
    with library_warnings("can") as said:
        frames = _read_frames(path)
    return replace(frames, reader_warnings=said.summary()) if said.counts else frames


def _read_frames(path: Path) -> Frames:
    """`read_can_log` of a log python-can's readers read (BLF of classic frames in bulk)."""
    if path.suffix.lower() == ".blf" or is_blf(path):
        _check_blf_complete(path)
        from ingest.blf_bulk import read_blf_frames

        bulk = read_blf_frames(path)
        if bulk is not None and len(bulk):
            return bulk
    collector = FrameCollector(str(path))
    try:
        with open_reader(path) as reader:
            collector.extend(reader)
    except IngestError:
        raise
    except MemoryError:
        count = collector.seen
        raise CorruptInputError(f"{path}: cannot read CAN log after frame {count}: a length "
                                "in it is corrupt") from None
    except Exception as exc:  # the reader boundary: zlib, BLF, struct, unicode, ...
        count = collector.seen
        raise CorruptInputError(f"{path}: cannot read CAN log after frame {count}"
                                f"{_candump_line(path, count)}: {type(exc).__name__}: "
                                f"{' '.join(str(exc).split())[:200]}") from None
    frames = collector.frames()
    if len(frames) == 0:
        raise IngestError(f"{path}: no CAN data frames in the log")
    return frames
