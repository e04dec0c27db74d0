"""Records written in bulk (`ingest.cdr_bulk`, `ingest.mcap_bulk`) read by other tools exactly
as messages written one at a time; read back from their columnar copy or their messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from ingest import mcap_record
from ingest import ros_types as rt
from ingest.errors import IngestError
from ingest.mcap_record import CHANNEL_TOPICS, read_record, template, write_record
from ingest.record import Channel, SampleFlag, TestRecord

FIELD = {"roll_rate": lambda m: m.angular_velocity.x, "roll_angle": lambda m: m.vector.x,
         "distance": lambda m: m.point.x, "speed": lambda m: m.twist.linear.x,
         "gps_speed": lambda m: m.twist.linear.x}


def _record(n: int = 5000) -> TestRecord:
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(-1.5, 9.0, n))
    flags = np.zeros(n, dtype=np.uint8)
    flags[100:130] = SampleFlag.CLIPPED
    flags[4000] = SampleFlag.IMPLAUSIBLE | SampleFlag.DROPOUT
    rec = TestRecord(test_id="BULK", synthetic=True, roll_direction=-1)
    return rec.with_channels({
        "roll_rate": Channel(t_s=t, values=rng.normal(0, 5, n), unit="rad/s", source="s",
                             flags=flags),
        "roll_angle": Channel(t_s=t[::10], values=np.cumsum(rng.uniform(0, 1, t[::10].size)),
                              unit="rad", source="v"),
        "distance": Channel(t_s=t[::50], values=np.linspace(0, 30, t[::50].size), unit="m",
                            source="v"),
        "gps_speed": Channel(t_s=t[::100], values=np.full(t[::100].size, 17.5), unit="m/s",
                             source="g"),
    })


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[TestRecord, Path]:
    rec = _record()
    path = tmp_path_factory.mktemp("bulk") / "rec.mcap"
    write_record(rec, path)
    return rec, path


def _expected(rec: TestRecord) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per topic the stamps (ns, as the file's clock offset puts them) and REP 103 values."""
    offset_ns = 2_000_000_000  # the earliest sample is at −1.5 s
    out = {}
    for name, ch in rec.channels().items():
        sign = rec.roll_direction if name in ("roll_rate", "roll_angle") else 1
        out[CHANNEL_TOPICS[name][0]] = (np.round(ch.t_s * 1e9).astype(np.int64) + offset_ns,
                                        ch.values * sign)
    return out


def test_every_message_decodes_with_rosbags(written: tuple[TestRecord, Path]) -> None:
    rec, path = written
    got: dict[str, tuple[list[int], list[float]]] = {}
    marks = 0
    with AnyReader([path], default_typestore=rt.typestore()) as reader:
        for conn, t_log, raw in reader.messages():
            msg: Any = reader.deserialize(raw, conn.msgtype)
            assert t_log == rt.stamp_ns(msg) and msg.header.frame_id == "base_link"
            if conn.topic.startswith("/rollover/"):  # flags, events: test_record_marks.py
                marks += 1
                continue
            name = next(n for n, (topic, _) in CHANNEL_TOPICS.items() if topic == conn.topic)
            got.setdefault(conn.topic, ([], []))[0].append(rt.stamp_ns(msg))
            got[conn.topic][1].append(float(FIELD[name](msg)))
            assert msg.header.frame_id == "base_link"
    for topic, (t_ns, values) in _expected(rec).items():
        np.testing.assert_array_equal(np.array(got[topic][0]), t_ns)
        np.testing.assert_array_equal(np.array(got[topic][1]), values)
    assert marks >= 1


def test_every_message_decodes_with_mcap_ros2_and_crcs_hold(
        written: tuple[TestRecord, Path]) -> None:
    rec, path = written
    got: dict[str, list[float]] = {}
    with path.open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()], validate_crcs=True)
        summary = reader.get_summary()
        marks = 0
        for _, channel, message, msg in reader.iter_decoded_messages():
            assert message.log_time == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            if channel.topic.startswith("/rollover/"):
                marks += 1
                continue
            name = next(n for n, (topic, _) in CHANNEL_TOPICS.items() if topic == channel.topic)
            got.setdefault(channel.topic, []).append(float(FIELD[name](msg)))
    assert summary is not None and summary.statistics is not None
    expected = _expected(rec)
    assert summary.statistics.message_count == sum(v.size for _, v in expected.values()) + marks
    for topic, (_, values) in expected.items():
        np.testing.assert_array_equal(np.array(got[topic]), values)


@pytest.mark.parametrize("name", sorted(CHANNEL_TOPICS))
def test_a_template_payload_is_rosbags_serialisation(name: str) -> None:
    store = rt.typestore()
    rng = np.random.default_rng(3)
    t_ns = rng.integers(0, 2**31 * 10**9, 50)
    values = rng.normal(0, 100, 50)
    bulk = template(name).payloads(t_ns, values)
    for row, t, v in zip(bulk, t_ns.tolist(), values.tolist(), strict=True):
        msg = mcap_record._message(name, t, v)
        assert row.tobytes() == bytes(store.serialize_cdr(msg, CHANNEL_TOPICS[name][1]))
    back_t, back_v = template(name).fields(bulk)
    np.testing.assert_array_equal(back_t, t_ns)
    np.testing.assert_array_equal(back_v, values)


def _same(a: TestRecord, b: TestRecord) -> None:
    for name, ch in a.channels().items():
        got = b.channels()[name]
        assert np.max(np.abs(got.t_s - ch.t_s)) < 1e-9 * (1 + np.abs(ch.t_s).max())
        np.testing.assert_array_equal(got.values, ch.values)
        np.testing.assert_array_equal(got.flags, ch.flags)


def test_read_back_from_the_columns_and_from_the_messages(
        written: tuple[TestRecord, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    rec, path = written
    _same(rec, read_record(path))
    # without the columnar copy (a file another tool rewrote): the messages, flags lost
    monkeypatch.setattr(mcap_record, "_read_columns", lambda *_: None)
    from_chunks = read_record(path)
    # and without a usable chunk index either: rosbags' raw iteration
    monkeypatch.setattr(mcap_record, "topic_block", lambda *_: None)
    for from_messages in (from_chunks, read_record(path)):
        for name, ch in rec.channels().items():
            got = from_messages.channels()[name]
            np.testing.assert_array_equal(got.values, ch.values)
            assert np.max(np.abs(got.t_s - ch.t_s)) < 1e-8


def test_flag_runs_round_trip() -> None:
    rng = np.random.default_rng(11)
    for n in (0, 1, 7, 1000):
        flags = (rng.integers(0, 4, n) * (rng.uniform(size=n) < 0.3)).astype(np.uint8)
        np.testing.assert_array_equal(mcap_record._unruns(mcap_record._runs(flags), n), flags)
    with pytest.raises(IngestError, match="beyond"):
        mcap_record._unruns([[5, 10, 1]], 8)
