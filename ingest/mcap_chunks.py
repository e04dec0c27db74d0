"""One topic's messages out of an indexed MCAP file as arrays, without a Python object per
message: each chunk is read and decompressed once, the topic's message offsets come from the
chunk's message index, and the Message records at those offsets are gathered with numpy.

For fixed-size messages (a topic whose payloads are all one size), as rosbag2's and Foxglove's
MCAP writers write them: chunked, with a summary holding the chunk index and message indexes.
Anything else (an unindexed file, payloads of different sizes, an unknown compression) gives
None and the caller reads message by message.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import numpy.typing as npt
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk

_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # a Message record before its data


def _decompressed(chunk: Chunk) -> bytes | None:
    if chunk.compression == "":
        return chunk.data
    if chunk.compression == "zstd":
        return zstandard.ZstdDecompressor().decompress(chunk.data,
                                                       max_output_size=chunk.uncompressed_size)
    if chunk.compression == "lz4":
        import lz4.frame  # mcap's own dependency for lz4 chunks

        return bytes(lz4.frame.decompress(chunk.data))
    return None


def topic_block(path: Path, topic: str
                ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.uint8]] | None:
    """Log times (int ns) and payloads, shape (N, size), of every message of ``topic`` in log
    time order; None where the file cannot be read this way (see module doc). Library errors
    (a corrupt file) pass to the caller."""
    with path.open("rb") as fh:
        summary = make_reader(fh).get_summary()
        if summary is None or not summary.chunk_indexes:
            return None
        ids = {cid for cid, ch in summary.channels.items() if ch.topic == topic}
        if len(ids) != 1:
            return None
        (cid,) = ids
        times: list[npt.NDArray[np.uint64]] = []
        blocks: list[npt.NDArray[np.uint8]] = []
        size = -1
        for index in summary.chunk_indexes:
            at = index.message_index_offsets.get(cid)
            if at is None:
                continue
            fh.seek(at)
            head = fh.read(15)
            if len(head) < 15 or head[0] != Opcode.MESSAGE_INDEX:
                return None
            entries = np.frombuffer(fh.read(int.from_bytes(head[11:15], "little")),
                                    dtype="<u8").reshape(-1, 2)
            fh.seek(index.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(io.BytesIO(fh.read(index.chunk_length - 9))))
            data = _decompressed(chunk)
            if data is None:
                return None
            raw = np.frombuffer(data, dtype=np.uint8)
            offsets = entries[:, 1].astype(np.int64)
            if offsets.size == 0:
                continue
            if offsets.max() + _HEAD > raw.size or (raw[offsets] != Opcode.MESSAGE).any():
                return None
            lengths = raw[offsets[:, None] + np.arange(1, 9)].copy().view("<u8").ravel()
            n = int(lengths[0]) - (_HEAD - 9)
            if n < 0 or (lengths != lengths[0]).any() or (size >= 0 and n != size):
                return None
            size = n
            if offsets.max() + _HEAD + size > raw.size:
                return None
            stride = _HEAD + size
            if (np.diff(offsets) == stride).all():  # back to back: a strided view, no gather
                start = int(offsets[0])
                rows = raw[start:start + offsets.size * stride].reshape(-1, stride)
                blocks.append(rows[:, _HEAD:])
            else:
                blocks.append(raw[offsets[:, None] + _HEAD + np.arange(size)])
            times.append(entries[:, 0])
    if not blocks:
        return None
    t = np.concatenate(times).astype(np.int64)
    order = np.argsort(t, kind="stable")
    return t[order], np.concatenate(blocks)[order]
