"""The record's clock: integer-ns stamps kept exactly from the bag to the record to the
estimates; float-second inputs on an absolute clock moved to a whole-second origin."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2.enums import StoragePlugin

from fit.online import UPDATE_S
from ingest import ros_types as rt
from ingest.clock import common_origin, given_time_s, on_us_grid, rebased
from ingest.mcap_record import read_record
from ingest.part import Part
from ingest.readers import IngestOptions, read_inputs
from ingest.record import Channel, RollInitiation
from rollover_ros.cli import main
from tests.ingest.helpers import T0, rr3k_messages, stamps_ns, write_log
from tests.ingest.test_bags import write_bag2

BAGS = Path(__file__).resolve().parents[2] / "bags"


def _stamps(path: Path, topic: str) -> tuple[list[int], list[int]]:
    """The header stamps and log times of a topic's messages, integer ns."""
    header: list[int] = []
    log: list[int] = []
    with AnyReader([path], default_typestore=rt.typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        for conn, log_ns, raw in reader.messages(conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            header.append(rt.stamp_ns(msg))
            log.append(log_ns)
    return header, log


def test_a_bags_integer_stamps_survive_ingest_exactly(tmp_path: Path) -> None:
    write_bag2(tmp_path / "bag", StoragePlugin.MCAP, gps=False)
    source, _ = _stamps(tmp_path / "bag", "/imu/data")
    assert any(s % 1000 for s in source)  # not on a µs grid: float seconds would move them
    out = tmp_path / "rec.mcap"
    assert main(["ingest", str(tmp_path / "bag"), "-o", str(out), "-q"]) == 0
    header, log = _stamps(out, "/roll_rate")
    assert header == source and log == source
    record = read_record(out)
    assert record.clock_origin_ns == source[0] // 10**9 * 10**9
    assert record.roll_rate is not None and float(record.roll_rate.t_s[-1]) < 1.0


def test_the_estimates_mcap_keeps_the_records_stamps(tmp_path: Path) -> None:
    out = tmp_path / "est.mcap"
    assert main(["estimate", str(BAGS / "S3.mcap"), "-o", str(out), "-q"]) == 0
    record = read_record(BAGS / "S3.mcap")
    assert record.clock_origin_ns > 10**18 and record.roll_initiation is not None
    assert _stamps(out, "/roll_rate") == _stamps(BAGS / "S3.mcap", "/roll_rate")
    est, _ = _stamps(out, "/rollover/estimate")
    trip_ns = record.clock_origin_ns + round(record.roll_initiation.t_s * 1e9)
    # every update after roll initiation on its grid (`UPDATE_S`), to the nanosecond
    after = [t for t in est if t >= trip_ns]
    grid_ns = round(UPDATE_S * 1e9)
    assert len(after) > 100 and all((t - trip_ns) % grid_ns == 0 for t in after)


def _part(t0: float, origin_ns: int = 0) -> Part:
    t = np.asarray(t0 + 0.001 * np.arange(5), dtype=np.float64)
    ch = Channel(t_s=t, values=np.zeros(5), unit="rad/s", source="x")
    return Part(source="x", channels={"roll_rate": ch}, first_contact_s=t0 + 0.2,
                roll_initiation=RollInitiation(t_s=t0 + 0.1), clock_origin_ns=origin_ns)


def test_an_absolute_float_clock_moves_to_a_whole_second() -> None:
    part = rebased(_part(1_700_000_000.25))
    assert part.clock_origin_ns == 1_700_000_000 * 10**9
    ch = part.channels["roll_rate"]
    np.testing.assert_allclose(ch.t_s, 0.25 + 0.001 * np.arange(5), atol=2.5e-7)
    assert part.first_contact_s == pytest.approx(0.45, abs=2.5e-7)
    assert part.roll_initiation is not None
    assert part.roll_initiation.t_s == pytest.approx(0.35, abs=2.5e-7)
    relative = _part(12.5)  # a test's own clock stays as it is
    assert rebased(relative) is relative


def test_parts_on_different_origins_meet_on_the_earliest() -> None:
    a, b = _part(0.5, origin_ns=7 * 10**9), _part(0.5, origin_ns=5 * 10**9)
    meta = Part(source="yaml")  # no times: no clock
    moved_a, moved_b, moved_meta = common_origin([a, b, meta])
    assert moved_a.clock_origin_ns == moved_b.clock_origin_ns == 5 * 10**9
    assert moved_a.channels["roll_rate"].t_s[0] == 2.5 and moved_b is b
    assert moved_meta is meta


def test_a_given_time_on_the_inputs_clock() -> None:
    origin = 1_700_000_000 * 10**9
    assert given_time_s(1_700_000_003.5, origin) == 3.5
    assert given_time_s(3.5, origin) == 3.5  # already on the record's clock
    assert given_time_s(1_700_000_003.5, 0) == 1_700_000_003.5


def test_a_candump_log_keeps_its_microseconds(tmp_path: Path) -> None:
    log = write_log(tmp_path / "rr.log", rr3k_messages(3000))
    written = [line.split(")")[0].lstrip("(") for line in log.read_text().splitlines()]
    want = [int(w.replace(".", "")) * 1000 for w in written]  # the log's µs, as integer ns
    rec = read_inputs([log], IngestOptions(dbc="rr3k"))
    assert rec.roll_rate is not None and rec.clock_origin_ns == int(T0) * 10**9
    assert stamps_ns(rec.roll_rate.t_s, rec.clock_origin_ns) == want


def test_only_times_on_the_us_grid_within_the_error_are_put_on_it() -> None:
    t = 0.25 + 0.001 * np.arange(100)
    parsed = t + np.random.default_rng(0).uniform(-1.2e-7, 1.2e-7, t.size)
    np.testing.assert_array_equal(on_us_grid(parsed, 2.4e-7), np.round(t * 1e6) / 1e6)
    ns = parsed + 3.7e-7  # a log to the ns: off the µs grid by more than the error
    assert on_us_grid(ns, 2.4e-7) is ns
    assert on_us_grid(parsed, 4.8e-7) is parsed  # past 2³¹ s the float cannot tell the µs
