"""What a record says about its samples, as messages any MCAP viewer shows: the flagged runs
of each channel on ``/rollover/flags`` (``rollover_msgs/msg/FlaggedRun``, one per run of one
flag) and the test's events on ``/rollover/events`` (``rollover_msgs/msg/RolloverEvent``:
roll initiation, first contact, peak roll rate, rest, as `ingest.events.detect_events` finds
them). Stamps are the samples' own integer nanoseconds; `write_record` writes both topics in
every record. `read_record` does not read them back: the flags come from the record's
columns, the events are found again."""

from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np
import numpy.typing as npt

from ingest import ros_types as rt
from ingest.cdr_bulk import find_field, patched, stamp_columns
from ingest.errors import IngestError
from ingest.mcap_bulk import TopicMessages
from ingest.record import Channel, SampleFlag, TestRecord

FLAGS_TOPIC = "/rollover/flags"
EVENTS_TOPIC = "/rollover/events"


_RUN_SENTINELS = (1_234_567_891, 987_654_321, 1_122_334_455, 123_456_789, 3_456_789_012)
"""Header stamp (s, ns), end stamp (s, ns) and sample count of the template FlaggedRun."""


def _run_payloads(store: Any, channel: str, topic: str, flag: SampleFlag,
                  first_ns: npt.NDArray[np.int64], last_ns: npt.NDArray[np.int64],
                  counts: npt.NDArray[np.int64]) -> npt.NDArray[np.uint8]:
    """The FlaggedRun payloads of one channel's runs of one flag, shape (N, size): one message
    serialised by rosbags with sentinels, copied and patched (`ingest.cdr_bulk.patched`),
    checked against rosbags on the first run.

    Raises:
        IngestError: the bulk payload differs from rosbags' (a layout this does not know).
    """
    make = store.types[rt.FLAGGED_RUN]

    def message(first: int, last: int, samples: int) -> bytes:
        msg = make(header=rt.header(first, "base_link"), channel=channel, topic=topic,
                   flag=str(flag.name).lower(), flag_bit=int(flag), end=rt.stamp(last),
                   samples=samples)
        return bytes(store.serialize_cdr(msg, rt.FLAGGED_RUN))

    sa, na, sb, nb, count = _RUN_SENTINELS
    template = message(sa * 1_000_000_000 + na, sb * 1_000_000_000 + nb, count)
    at = [find_field(template, struct.pack(fmt, value), what) for fmt, value, what in (
        ("<i", sa, "run's first stamp"), ("<I", na, "its nanoseconds"),
        ("<i", sb, "run's last stamp"), ("<I", nb, "its nanoseconds"),
        ("<I", count, "sample count"))]
    sec_a, nsec_a = stamp_columns(first_ns, rt.FLAGGED_RUN)
    sec_b, nsec_b = stamp_columns(last_ns, rt.FLAGGED_RUN)
    out = patched(template, list(zip(at, (sec_a, nsec_a, sec_b, nsec_b,
                                          counts.astype("<u4")), strict=True)))
    if out[0].tobytes() != message(int(first_ns[0]), int(last_ns[0]), int(counts[0])):
        raise IngestError(f"{rt.FLAGGED_RUN}: the bulk payload differs from rosbags'")
    return out


def flag_messages(channels: dict[str, Channel], stamps: dict[str, npt.NDArray[np.int64]],
                  topics: dict[str, str], store: Any) -> TopicMessages | None:
    """One FlaggedRun per run of consecutive samples carrying one flag, per channel, in time
    order (built in bulk: `_run_payloads`); None where no sample is flagged."""
    times: list[npt.NDArray[np.int64]] = []
    blocks: list[npt.NDArray[np.uint8]] = []
    for name, ch in channels.items():
        t = stamps[name]
        for flag in SampleFlag:
            runs = np.array(ch.flag_runs(flag), dtype=np.int64).reshape(-1, 2)
            if runs.size:
                first, last = t[runs[:, 0]], t[runs[:, 1] - 1]
                times.append(first)
                blocks.append(_run_payloads(store, name, topics[name], flag, first, last,
                                            runs[:, 1] - runs[:, 0]))
    if not times:
        return None
    order = np.argsort(np.concatenate(times), kind="stable")
    rows = [row.tobytes() for block in blocks for row in block]
    return TopicMessages(FLAGS_TOPIC, rt.FLAGGED_RUN, np.concatenate(times)[order],
                         [rows[i] for i in order])


def event_messages(record: TestRecord, offset_ns: int, store: Any) -> TopicMessages | None:
    """The events found in the record (none before its clock's start), in time order."""
    from ingest.events import detect_events

    ev = detect_events(record)
    peak = (None if ev.peak_roll_rate_rad_s is None
            else ev.peak_roll_rate_rad_s * record.roll_direction)
    found = [("roll_initiation", ev.roll_initiation_s, ev.roll_initiation_source, None, ""),
             ("first_contact", ev.first_contact_s, "given with the record", None, ""),
             ("peak_roll_rate", ev.peak_roll_rate_s,
              "the largest smoothed roll rate" + (f" ({ev.peak_note})" if ev.peak_note else ""),
              peak, "rad/s"),
             ("rest", ev.rest_s, ev.rest_source, None, "")]
    make = store.types[rt.ROLLOVER_EVENT]
    out: list[tuple[int, bytes]] = []
    for name, t_s, source, value, unit in found:
        if t_s is None or not math.isfinite(t_s):
            continue
        t_ns = round(t_s * 1e9) + offset_ns
        if t_ns < 0:
            continue
        msg = make(header=rt.header(t_ns, "base_link"), event=name, source=source,
                   value=math.nan if value is None else float(value), unit=unit)
        out.append((t_ns, bytes(store.serialize_cdr(msg, rt.ROLLOVER_EVENT))))
    if not out:
        return None
    out.sort(key=lambda e: e[0])
    return TopicMessages(EVENTS_TOPIC, rt.ROLLOVER_EVENT, np.array([e[0] for e in out],
                                                                    np.int64),
                         [e[1] for e in out])


def marks(record: TestRecord, channels: dict[str, Channel],
          stamps: dict[str, npt.NDArray[np.int64]], offset_ns: int, store: Any
          ) -> list[TopicMessages]:
    """The flags and events topics of a record (each only where it has messages); ``channels``
    and ``stamps`` as `write_record` writes them."""
    from ingest.mcap_record import CHANNEL_TOPICS

    topics = {name: CHANNEL_TOPICS[name][0] for name in channels}
    got = [flag_messages(channels, stamps, topics, store),
           event_messages(record, offset_ns, store)]
    return [part for part in got if part is not None]
