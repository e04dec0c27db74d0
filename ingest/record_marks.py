"""What a record says about its samples, as messages any MCAP viewer shows: the flagged runs
of each channel on ``/rollover/flags`` (``rollover_msgs/msg/FlaggedRun``, one per run of one
flag) and the test's events on ``/rollover/events`` (``rollover_msgs/msg/RolloverEvent``:
roll initiation, first contact, peak roll rate, rest, as `ingest.events.detect_events` finds
them). Stamps are the samples' own integer nanoseconds; `write_record` writes both topics in
every record. `read_record` does not read them back: the flags come from the record's
columns, the events are found again."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from ingest import ros_types as rt
from ingest.mcap_bulk import TopicMessages
from ingest.record import Channel, SampleFlag, TestRecord

FLAGS_TOPIC = "/rollover/flags"
EVENTS_TOPIC = "/rollover/events"


def flag_messages(channels: dict[str, Channel], stamps: dict[str, npt.NDArray[np.int64]],
                  topics: dict[str, str], store: Any) -> TopicMessages | None:
    """One FlaggedRun per run of consecutive samples carrying one flag, per channel, in time
    order; None where no sample is flagged."""
    runs: list[tuple[int, bytes]] = []
    make = store.types[rt.FLAGGED_RUN]
    for name, ch in channels.items():
        t = stamps[name]
        for flag in SampleFlag:
            for a, b in ch.flag_runs(flag):
                msg = make(header=rt.header(int(t[a]), "base_link"), channel=name,
                           topic=topics[name], flag=str(flag.name).lower(),
                           flag_bit=int(flag), end=rt.stamp(int(t[b - 1])), samples=b - a)
                runs.append((int(t[a]), bytes(store.serialize_cdr(msg, rt.FLAGGED_RUN))))
    if not runs:
        return None
    runs.sort(key=lambda run: run[0])
    return TopicMessages(FLAGS_TOPIC, rt.FLAGGED_RUN, np.array([r[0] for r in runs], np.int64),
                         [r[1] for r in runs])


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
