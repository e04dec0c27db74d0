"""Vector BLF logs read in bulk: classic CAN frames as numpy arrays, no object per frame.

python-can's `BLFReader` builds a `can.Message` for every frame (a few µs each); a
10⁶-frame log then spends most of its ingest in the reader. This module reads the same
objects the same way into arrays: the log containers are decompressed (zlib) and joined into
one stream, as the reader does; the stream is walked in runs of objects with identical headers
(a log of one message type at a fixed size is one run), each run checked and gathered with
numpy. Frames, timestamps, error and remote counts come out exactly as `BLFReader` gives them
to `ingest.can_frames.FrameCollector` (tests compare the two on real and synthetic logs).

It reads CAN_MESSAGE and CAN_MESSAGE2 objects, counts CAN_ERROR_EXT, and skips the types
python-can skips. Anything else — CAN FD objects, an unknown compression method or header
version, a signature out of place — makes `read_blf_frames` return
None, and the caller reads the file with python-can, whose errors it already maps.
"""

from __future__ import annotations

import datetime
import struct
import zlib
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ingest.can_frames import Frames

FILE_HEADER = struct.Struct("<4sLBBBBBBBBQQLL8H8H")
"""The file header as python-can reads it: signature LOGG, header size, …, start time."""
OBJ_HEADER = struct.Struct("<4sHHLL")
"""Signature LOBJ, header size, header version, object size, object type."""
CONTAINER = struct.Struct("<H6xL4x")
"""A log container's compression method and uncompressed size."""
LOG_CONTAINER, CAN_MESSAGE, CAN_ERROR_EXT, CAN_MESSAGE2 = 10, 1, 73, 86
CAN_FD_MESSAGE, CAN_FD_MESSAGE_64 = 100, 101
NO_COMPRESSION, ZLIB_DEFLATE = 0, 2
DATA_OFFSET = {1: 32, 2: 40}
"""Where an object's data start, by header version (base 16 bytes + v1 16 / v2 24)."""
CAN_MSG_SIZE = 16
"""channel u16, flags u8, dlc u8, id u32, 8 data bytes."""
BATCH_BYTES = 64 << 20
"""Decompressed stream parsed at a time, bytes (an object cut by a batch end is carried)."""


class _UnsupportedError(Exception):
    """The log holds something this reader leaves to python-can."""


def _start_time(header: tuple[int, ...]) -> float:
    """The header's start SYSTEMTIME as POSIX time (0 when it is not a date), as python-can."""
    st = header[14:22]
    try:
        t = datetime.datetime(st[0], st[1], st[3], st[4], st[5], st[6], st[7] * 1000,
                              tzinfo=datetime.UTC)
    except ValueError:
        return 0.0
    return t.timestamp()


class _Stream:
    """The objects of the decompressed stream, gathered batch by batch."""

    def __init__(self) -> None:
        self.positions: list[npt.NDArray[np.int64]] = []
        self.batches: list[npt.NDArray[np.uint8]] = []
        self.error_frames = 0

    def parse(self, buf: bytes) -> int:
        """Gather the complete objects of ``buf``; returns where the first incomplete one
        starts (its bytes go before the next batch)."""
        arr = np.frombuffer(buf, dtype=np.uint8)
        n, pos = len(buf), 0
        found: list[npt.NDArray[np.int64]] = []
        while True:
            p = buf.find(b"LOBJ", pos, pos + 8)
            if p < 0:
                if pos + 8 > n:
                    break
                raise _UnsupportedError("no object where one should start")
            if p + OBJ_HEADER.size > n:
                pos = p
                break
            _, _, version, size, kind = OBJ_HEADER.unpack_from(buf, p)
            if size < OBJ_HEADER.size:
                raise _UnsupportedError("an object shorter than its header")
            if p + size > n:
                pos = p
                break
            q = buf.find(b"LOBJ", p + size, p + size + 8)
            stride = q - p if q >= 0 else size
            count = self._run(arr, p, stride, size)
            if kind in (CAN_MESSAGE, CAN_MESSAGE2):
                if version not in DATA_OFFSET or size < DATA_OFFSET[version] + CAN_MSG_SIZE:
                    raise _UnsupportedError("a CAN message object of an unknown layout")
                found.append(p + stride * np.arange(count, dtype=np.int64))
            elif kind == CAN_ERROR_EXT:
                self.error_frames += count
            elif kind in (CAN_FD_MESSAGE, CAN_FD_MESSAGE_64):
                raise _UnsupportedError("CAN FD objects")
            pos = p + stride * (count - 1) + size
        if found:
            self.positions.append(np.concatenate(found))
            self.batches.append(arr)
        return pos

    @staticmethod
    def _run(arr: npt.NDArray[np.uint8], p: int, stride: int, size: int) -> int:
        """How many objects from ``p`` on, ``stride`` apart, have the header of the one at
        ``p`` (and lie wholly in the buffer)."""
        fits = (arr.size - p - size) // stride + 1
        if fits < 2 or stride < OBJ_HEADER.size:
            return 1
        head = arr[p:p + OBJ_HEADER.size]
        if not np.array_equal(arr[p + stride:p + stride + OBJ_HEADER.size], head):
            return 1
        heads = np.lib.stride_tricks.as_strided(arr[p:], shape=(fits, OBJ_HEADER.size),
                                                strides=(stride, 1), writeable=False)
        differs = np.flatnonzero((heads != head).any(axis=1))
        return int(differs[0]) if differs.size else fits

    def frames(self, start_s: float, source: str) -> Frames:
        """The CAN messages gathered, as `Frames` (error frames counted; remote frames
        counted and dropped, as `FrameCollector` keeps them)."""
        fields = [self._fields(arr, pos) for arr, pos in
                  zip(self.batches, self.positions, strict=True)]
        if not fields:
            empty = np.zeros(0)
            return Frames(empty, empty.astype(np.uint32), empty.astype(bool),
                          empty.astype(np.uint8), np.zeros((0, 8), np.uint8), source,
                          error_frames=self.error_frames)
        t, ident, flags, dlc, data = (np.concatenate(col) for col in zip(*fields, strict=True))
        remote = (flags & 0x80) != 0
        keep = ~remote
        n = np.minimum(dlc, 8)
        data = np.where(np.arange(8) < n[:, np.newaxis], data, 0).astype(np.uint8)
        return Frames(t_s=t[keep] + start_s, arbitration_id=(ident & 0x1FFFFFFF)[keep],
                      is_extended=((ident & 0x80000000) != 0)[keep], dlc=n[keep],
                      data=data[keep], source=source, error_frames=self.error_frames,
                      remote_frames=int(remote.sum()))

    @staticmethod
    def _fields(arr: npt.NDArray[np.uint8], pos: npt.NDArray[np.int64]) -> tuple[
            npt.NDArray[np.float64], npt.NDArray[np.uint32], npt.NDArray[np.uint8],
            npt.NDArray[np.uint8], npt.NDArray[np.uint8]]:
        """Relative time (s), raw id, message flags, dlc and the 8 data bytes of the CAN
        message objects at ``pos``."""
        def take(offset: npt.NDArray[np.int64], width: int, dtype: str) -> npt.NDArray[Any]:
            idx = offset[:, np.newaxis] + np.arange(width)
            out: npt.NDArray[Any] = arr[idx].copy().view(dtype).reshape(offset.size, -1)
            return out

        version = take(pos + 6, 2, "<u2")[:, 0]
        data_at = pos + np.where(version == 1, DATA_OFFSET[1], DATA_OFFSET[2])
        time_flags = take(pos + 16, 4, "<u4")[:, 0]
        stamp: npt.NDArray[np.uint64] = take(pos + 24, 8, "<u8")[:, 0]
        # ticks / 10⁵ (10 µs) or / 10⁹ (ns), correctly rounded as python-can's Decimal
        # product is: exact in float64 below 2⁵³ ticks, by Decimal above
        ticks = stamp.astype(np.float64)
        t: npt.NDArray[np.float64] = np.where(time_flags == 1, ticks / 1e5, ticks / 1e9)
        for i in np.flatnonzero(stamp >= np.uint64(1 << 53)):
            factor = Decimal("1e-5") if time_flags[i] == 1 else Decimal("1e-9")
            t[i] = float(Decimal(int(stamp[i])) * factor)
        msg: npt.NDArray[np.uint8] = take(data_at, CAN_MSG_SIZE, "u1")
        ident: npt.NDArray[np.uint32] = msg[:, 4:8].copy().view("<u4")[:, 0]
        return t, ident, msg[:, 2], msg[:, 3], msg[:, 8:16]


def read_blf_frames(path: Path) -> Frames | None:
    """The classic CAN frames of a BLF log, read in bulk; None where the log holds what
    only python-can's reader reads (see the module's docstring), or is not well formed.

    Raises:
        OSError: the file cannot be read.
    """
    with open(path, "rb") as f:
        raw = f.read()
    try:
        header = FILE_HEADER.unpack_from(raw, 0)
        if header[0] != b"LOGG":
            return None
        start_s = _start_time(header)
        stream = _Stream()
        pos, tail, pending_bytes = header[1], b"", 0
        pending: list[bytes] = []

        def flush() -> None:
            nonlocal tail, pending, pending_bytes
            buf = b"".join([tail, *pending])
            tail, pending, pending_bytes = buf[stream.parse(buf):], [], 0

        while pos < len(raw):
            sig, _, _, size, kind = OBJ_HEADER.unpack_from(raw, pos)
            if sig != b"LOBJ" or size < OBJ_HEADER.size or pos + size > len(raw):
                return None
            body = raw[pos + OBJ_HEADER.size:pos + size]
            pos += size + size % 4
            if kind != LOG_CONTAINER:
                continue
            method, _ = CONTAINER.unpack_from(body)
            chunk = body[CONTAINER.size:]
            if method == ZLIB_DEFLATE:
                chunk = zlib.decompressobj().decompress(chunk)
            elif method != NO_COMPRESSION:
                return None
            pending.append(chunk)
            pending_bytes += len(chunk)
            if pending_bytes >= BATCH_BYTES:
                flush()
        flush()
        return stream.frames(start_s, str(path))
    except (_UnsupportedError, struct.error, zlib.error, ValueError, IndexError, MemoryError):
        return None
