"""A record's flags and events as messages (`ingest.record_marks`): on bags/A1.mcap the
/rollover/flags runs cover exactly the clipped roll-rate samples, /rollover/events holds the
events `detect_events` finds; both decode with rosbags and with mcap-ros2 (the schemas travel
in the file)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from ingest import ros_types as rt
from ingest.events import detect_events
from ingest.mcap_record import read_record, write_record
from ingest.record import Channel, SampleFlag
from ingest.record_marks import EVENTS_TOPIC, FLAGS_TOPIC

BAGS = Path(__file__).resolve().parents[2] / "bags"


def _ns(msg: Any, field: str = "header") -> int:
    stamp = msg.header.stamp if field == "header" else getattr(msg, field)
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _messages(path: Path, topic: str) -> list[Any]:
    with AnyReader([path], default_typestore=rt.typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(conns)]


def test_the_flags_topic_covers_a1s_clipped_samples() -> None:
    path = BAGS / "A1.mcap"
    record = read_record(path)
    rate = record.roll_rate
    assert rate is not None
    runs = [m for m in _messages(path, FLAGS_TOPIC) if m.flag == "clipped"]
    assert runs and all(m.channel == "roll_rate" and m.topic == "/roll_rate"
                        and m.flag_bit == SampleFlag.CLIPPED for m in runs)
    t_ns = record.clock_origin_ns + np.round(rate.t_s * 1e9).astype(np.int64)
    covered = np.zeros(t_ns.size, bool)
    for m in runs:
        inside = (t_ns >= _ns(m)) & (t_ns <= _ns(m, "end"))
        assert inside.sum() == m.samples  # the run's samples, consecutive
        covered |= inside
    clipped = (rate.flags & SampleFlag.CLIPPED) != 0
    assert clipped.sum() > 100 and np.array_equal(covered, clipped)
    # every flagged sample of every channel is in a run of its flag
    total = sum(m.samples for m in _messages(path, FLAGS_TOPIC))
    assert total == sum(int(np.count_nonzero((ch.flags & f) != 0))
                        for ch in record.channels().values() for f in SampleFlag)


def test_the_events_topic_holds_the_events_found() -> None:
    path = BAGS / "A1.mcap"
    record = read_record(path)
    ev = detect_events(record)
    got = {m.event: m for m in _messages(path, EVENTS_TOPIC)}
    assert list(got) == ["roll_initiation", "first_contact", "peak_roll_rate", "rest"]
    for name, t in (("roll_initiation", ev.roll_initiation_s),
                    ("first_contact", ev.first_contact_s), ("peak_roll_rate", ev.peak_roll_rate_s),
                    ("rest", ev.rest_s)):
        assert t is not None and _ns(got[name]) == record.clock_origin_ns + round(t * 1e9), name
    assert got["peak_roll_rate"].unit == "rad/s"
    assert abs(got["peak_roll_rate"].value) == ev.peak_roll_rate_rad_s
    assert "test.yaml" in got["roll_initiation"].source


def test_flags_and_events_decode_with_mcap_ros2() -> None:
    with (BAGS / "A1.mcap").open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        seen = {c.topic: 0 for c in reader.get_summary().channels.values()}  # type: ignore[union-attr]
        for _, channel, _, msg in reader.iter_decoded_messages(topics=[FLAGS_TOPIC,
                                                                        EVENTS_TOPIC]):
            seen[channel.topic] += 1
            assert msg.header.frame_id == "base_link"
    assert seen[FLAGS_TOPIC] >= 1 and seen[EVENTS_TOPIC] == 4


def test_a_record_without_flags_has_no_flags_topic(tmp_path: Path) -> None:
    record = read_record(BAGS / "O5.mcap")
    clean = record.with_channels({name: Channel(ch.t_s, ch.values, ch.unit, ch.source)
                                  for name, ch in record.channels().items()})
    write_record(clean, tmp_path / "clean.mcap")
    with AnyReader([tmp_path / "clean.mcap"], default_typestore=rt.typestore()) as reader:
        topics = {c.topic for c in reader.connections}
    assert FLAGS_TOPIC not in topics and EVENTS_TOPIC in topics
    assert read_record(tmp_path / "clean.mcap").channels().keys() == record.channels().keys()


def test_flag_runs_built_in_bulk_are_rosbags_bytes() -> None:
    from ingest.record_marks import _run_payloads

    store = rt.typestore()
    make = store.types[rt.FLAGGED_RUN]
    first = np.array([5, 1_700_000_000_123_456_789, 2**31 * 10**9 - 1], np.int64)
    last = first + np.array([0, 999_999_999, 0])
    counts = np.array([1, 70_000, 4_000_000_000])
    got = _run_payloads(store, "roll_rate", "/roll_rate", SampleFlag.CLIPPED, first, last,
                        counts)
    for row, a, b, n in zip(got, first, last, counts, strict=True):
        msg = make(header=rt.header(int(a), "base_link"), channel="roll_rate",
                   topic="/roll_rate", flag="clipped", flag_bit=int(SampleFlag.CLIPPED),
                   end=rt.stamp(int(b)), samples=int(n))
        assert row.tobytes() == bytes(store.serialize_cdr(msg, rt.FLAGGED_RUN))
