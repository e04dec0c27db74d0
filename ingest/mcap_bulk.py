"""An MCAP writer for many fixed-size messages at once: each chunk's Message records and its
MessageIndex are laid out with numpy (a few messages of other sizes are laid out one by one:
`BulkMcapWriter.add_message_list`), every other record (header, schemas, channels, chunks,
metadata, attachments, the summary and footer) is serialised by the mcap library's own record
classes. The file is what `mcap.writer.Writer` writes for the same messages: zstd chunks, a
message index per chunk and channel, a chunk index, statistics and summary offsets.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np
import numpy.typing as npt
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

CHUNK_BYTES = 1 << 20
"""Uncompressed bytes of messages per chunk (mcap's Writer default)."""

_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log, publish time


@dataclass(frozen=True)
class TopicMessages:
    """One topic's messages to write: log times (int ns ≥ 0) and CDR payloads, either of one
    size, shape (N, size), or a few of any size, a sequence of bytes."""

    topic: str
    msgtype: str
    log_ns: npt.NDArray[np.int64]
    payloads: npt.NDArray[np.uint8] | Sequence[bytes]


class BulkMcapWriter:
    """Write an MCAP file whose messages come in arrays (see module doc). Call `finish`."""

    def __init__(self, fh: BinaryIO, profile: str, library: str) -> None:
        self.fh = fh
        self.schemas: list[Schema] = []
        self.channels: list[Channel] = []
        self.chunk_indexes: list[ChunkIndex] = []
        self.metadata_indexes: list[MetadataIndex] = []
        self.attachment_indexes: list[AttachmentIndex] = []
        self.counts: dict[int, int] = {}
        self.start_ns, self.end_ns = 2**64 - 1, 0
        self.metadata_count = 0
        self.fh.write(MCAP0_MAGIC)
        self._record(Header(profile=profile, library=library))

    def _record(self, record: McapRecord) -> tuple[int, int]:
        """Write one record; returns its (offset, length)."""
        builder = RecordBuilder()
        record.write(builder)
        data = builder.end()  # type: ignore[no-untyped-call]
        offset = self.fh.tell()
        self.fh.write(data)
        return offset, len(data)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """A schema; returns its id."""
        schema = Schema(id=len(self.schemas) + 1, name=name, encoding=encoding, data=data)
        self.schemas.append(schema)
        self._record(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str]) -> int:
        """A channel; returns its id."""
        channel = Channel(id=len(self.channels) + 1, topic=topic, schema_id=schema_id,
                          message_encoding=message_encoding, metadata=metadata)
        self.channels.append(channel)
        self.counts[channel.id] = 0
        self._record(channel)
        return channel.id

    def add_messages(self, channel_id: int, log_time_ns: npt.NDArray[np.int64],
                     payloads: npt.NDArray[np.uint8]) -> None:
        """Messages of one channel: log (= publish) times, int ns ≥ 0, and payloads of one size,
        shape (N, size); sequence numbers continue the channel's count."""
        n, size = payloads.shape
        per_chunk = max(1, CHUNK_BYTES // (_MESSAGE_HEAD + size))
        dtype = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"),
                          ("sequence", "<u4"), ("log", "<u8"), ("publish", "<u8"),
                          ("data", "u1", (size,))])
        for lo in range(0, n, per_chunk):
            hi = min(n, lo + per_chunk)
            recs = np.empty(hi - lo, dtype=dtype)
            recs["op"] = Opcode.MESSAGE
            recs["length"] = _MESSAGE_HEAD - 9 + size
            recs["channel"] = channel_id
            recs["sequence"] = np.arange(lo, hi) + self.counts[channel_id]
            recs["log"] = recs["publish"] = log_time_ns[lo:hi]
            recs["data"] = payloads[lo:hi]
            self._chunk(channel_id, recs.tobytes(), recs["log"],
                        np.arange(hi - lo, dtype=np.uint64) * recs.dtype.itemsize)
        self.counts[channel_id] += n

    def add_message_list(self, channel_id: int, log_time_ns: Sequence[int],
                         payloads: Sequence[bytes]) -> None:
        """A few messages of one channel, of any sizes, in one chunk (one record at a time:
        for flags and events, not for sample streams)."""
        if not payloads:
            return
        parts, offsets, at = [], [], 0
        for i, (t, data) in enumerate(zip(log_time_ns, payloads, strict=True)):
            head = struct.pack("<BQHIQQ", Opcode.MESSAGE, _MESSAGE_HEAD - 9 + len(data),
                               channel_id, self.counts[channel_id] + i, int(t), int(t))
            parts.append(head + data)
            offsets.append(at)
            at += len(head) + len(data)
        self._chunk(channel_id, b"".join(parts), np.asarray(log_time_ns, dtype=np.uint64),
                    np.asarray(offsets, dtype=np.uint64))
        self.counts[channel_id] += len(payloads)

    def _chunk(self, channel_id: int, data: bytes, times: npt.NDArray[Any],
               offsets: npt.NDArray[np.uint64]) -> None:
        """One chunk of a channel's Message records (``data``), with their log times and
        offsets in it, and its message index."""
        start, end = int(times.min()), int(times.max())
        self.start_ns, self.end_ns = min(self.start_ns, start), max(self.end_ns, end)
        compressed = zstandard.compress(data)
        chunk_at, chunk_length = self._record(Chunk(
            compression="zstd", data=compressed, message_start_time=start,
            message_end_time=end, uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data)))
        entries = np.empty((times.size, 2), dtype="<u8")
        entries[:, 0] = times
        entries[:, 1] = offsets
        head = (np.array([Opcode.MESSAGE_INDEX], "u1").tobytes()
                + np.array([2 + 4 + entries.nbytes], "<u8").tobytes()
                + np.array([channel_id], "<u2").tobytes()
                + np.array([entries.nbytes], "<u4").tobytes())
        index_at = self.fh.tell()
        self.fh.write(head + entries.tobytes())
        self.chunk_indexes.append(ChunkIndex(
            message_start_time=start, message_end_time=end, chunk_start_offset=chunk_at,
            chunk_length=chunk_length, message_index_offsets={channel_id: index_at},
            message_index_length=len(head) + entries.nbytes, compression="zstd",
            compressed_size=len(compressed), uncompressed_size=len(data)))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record (indexed in the summary)."""
        offset, length = self._record(Metadata(name=name, metadata=data))
        self.metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))
        self.metadata_count += 1

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        """An attachment (indexed in the summary), logged and created at time 0."""
        offset, length = self._record(Attachment(create_time=0, log_time=0, name=name,
                                                 media_type=media_type, data=data))
        self.attachment_indexes.append(AttachmentIndex(
            offset=offset, length=length, log_time=0, create_time=0, data_size=len(data),
            name=name, media_type=media_type))

    def finish(self) -> None:
        """Write the data end, the summary (schemas, channels, statistics, chunk, attachment
        and metadata indexes), the summary offsets and the footer. Does not close the file."""
        self._record(DataEnd(data_section_crc=0))
        summary_start = self.fh.tell()
        builder = RecordBuilder()
        offsets: list[SummaryOffset] = []
        statistics = Statistics(
            message_count=sum(self.counts.values()), schema_count=len(self.schemas),
            channel_count=len(self.channels), attachment_count=len(self.attachment_indexes),
            metadata_count=self.metadata_count, chunk_count=len(self.chunk_indexes),
            message_start_time=self.start_ns if self.counts and self.end_ns else 0,
            message_end_time=self.end_ns, channel_message_counts=dict(self.counts))
        groups: list[tuple[Opcode, list[Any]]] = [
            (Opcode.SCHEMA, list(self.schemas)), (Opcode.CHANNEL, list(self.channels)),
            (Opcode.STATISTICS, [statistics]), (Opcode.CHUNK_INDEX, self.chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, self.attachment_indexes),
            (Opcode.METADATA_INDEX, self.metadata_indexes)]
        for opcode, records in groups:
            at = builder.count
            for record in records:
                record.write(builder)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + at,
                                         group_length=builder.count - at))
        offset_start = summary_start + builder.count
        for offset in offsets:
            offset.write(builder)
        summary = builder.end()  # type: ignore[no-untyped-call]
        self.fh.write(summary)
        # the footer's CRC covers the summary and the footer's fields before the CRC
        footer = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=offset_start,
               summary_crc=0).write(footer)
        head = footer.end()[:-4]  # type: ignore[no-untyped-call]
        crc = zlib.crc32(head, zlib.crc32(summary))
        self.fh.write(head + crc.to_bytes(4, "little"))
        self.fh.write(MCAP0_MAGIC)
