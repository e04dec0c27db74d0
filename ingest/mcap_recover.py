"""MCAP files cut off while being written (a logger that lost power, a recorder killed, a copy
interrupted): no footer, so no summary to read them by. `recover` reads the file from the
start with the mcap library's stream reader, record by record (chunks decompressed, their
CRCs checked), up to the first record that is not whole, and writes what it read as a valid
MCAP file that the usual readers open. What came after the cut is lost; `Recovered` says how
much was kept.
"""

from __future__ import annotations

import os
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

from mcap import records
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer

from ingest.errors import CorruptInputError


def cut_off(path: str | os.PathLike[str]) -> bool:
    """True for a file that starts as an MCAP file and does not end as one (no closing
    magic: the writer never finished it). False where it cannot be read at all."""
    try:
        with Path(path).open("rb") as fh:
            head = fh.read(len(MCAP0_MAGIC))
            size = fh.seek(0, os.SEEK_END)
            if head != MCAP0_MAGIC or size < 2 * len(MCAP0_MAGIC):
                return head == MCAP0_MAGIC
            fh.seek(size - len(MCAP0_MAGIC))
            return fh.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC
    except OSError:
        return False


@dataclass(frozen=True)
class Recovered:
    """What `recover` kept of a cut-off file."""

    messages: int
    """Whole messages read before the cut."""
    last_log_ns: int | None
    """The log time of the last of them, ns (None where there were none)."""
    size_bytes: int
    """The cut-off file's size."""
    read_bytes: int
    """How far into it the whole records reach."""
    library: str
    """The library its header names as its writer."""


def recover(path: str | os.PathLike[str], out: str | os.PathLike[str]) -> Recovered:
    """Copy the whole records of the cut-off MCAP file ``path`` (schemas, channels, messages,
    metadata, attachments) into a new, complete MCAP file ``out``.

    Raises:
        CorruptInputError: ``path`` holds no whole message before the cut, or cannot be
            read at all.
    """
    path = Path(path)
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    messages, last_log_ns, library = 0, None, ""
    try:
        size = path.stat().st_size
        with path.open("rb") as src, Path(out).open("wb") as dst:
            writer = Writer(dst, compression=CompressionType.ZSTD)
            stream = StreamReader(src, validate_crcs=True, record_size_limit=max(size, 1))
            read_bytes = 0
            started = False
            with suppress(Exception):  # the cut, or what it left of a record: stop there
                for record in stream.records:
                    if isinstance(record, records.Header):
                        writer.start(record.profile, record.library)
                        started, library = True, record.library
                    elif not started:
                        break
                    elif isinstance(record, records.Schema):
                        schemas.setdefault(record.id, writer.register_schema(
                            record.name, record.encoding, record.data))
                    elif isinstance(record, records.Channel):
                        if record.schema_id != 0 and record.schema_id not in schemas:
                            break
                        channels.setdefault(record.id, writer.register_channel(
                            record.topic, record.message_encoding,
                            schemas.get(record.schema_id, 0), dict(record.metadata)))
                    elif isinstance(record, records.Message):
                        if record.channel_id not in channels:
                            break
                        writer.add_message(channels[record.channel_id], record.log_time,
                                           record.data, record.publish_time, record.sequence)
                        messages += 1
                        last_log_ns = record.log_time
                    elif isinstance(record, records.Metadata):
                        writer.add_metadata(record.name, dict(record.metadata))
                    elif isinstance(record, records.Attachment):
                        writer.add_attachment(record.create_time, record.log_time,
                                              record.name, record.media_type, record.data)
                    elif isinstance(record, records.DataEnd):
                        break
                    read_bytes = src.tell()
            if started:
                writer.finish()  # type: ignore[no-untyped-call]
    except OSError as exc:
        raise CorruptInputError(f"{path}: cannot read the cut-off MCAP file: {exc}") from None
    if messages == 0:
        raise CorruptInputError(f"{path}: the MCAP file ends early (cut off while it was "
                                "written?) and holds no whole message before the cut")
    return Recovered(messages, last_log_ns, size, read_bytes, library)
