"""Inputs → one test record → MCAP → back; events; the ingest and inspect commands."""

from __future__ import annotations

import datetime as dt
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from fit.model.units import deg_to_rad, ft_to_m
from ingest import ros_types as rt
from ingest.errors import IngestError
from ingest.events import detect_events
from ingest.mcap_record import CHANNELS_KEY, RECORD_KEY, custom_data, read_record, write_record
from ingest.readers import IngestOptions, kind_of, read_inputs
from ingest.record import Channel, SampleFlag
from ingest.signal_map import load_dbc
from rollover_ros.cli import main
from tests.ingest.helpers import (
    T0,
    decoded,
    oxts_messages,
    rr3k_messages,
    source_clock_s,
    write_log,
)
from tests.ingest.test_gps_video_isomme import _rmc


def _test_folder(folder: Path, *, origin: float = T0, given_trip: bool = True) -> Path:
    folder.mkdir()
    trip = "roll_initiation: {t_s: 0.3, speed_mph: 40}\n" if given_trip else ""
    (folder / "test.yaml").write_text(
        f"test_id: E2E\nvehicle: {{name: car, r_ft: 3.5, k_ft: 2.2}}\nsurface: dirt\n"
        f"synthetic: true\nprovenance: {{generator: tests}}\nclock_origin_s: {origin}\n{trip}")
    (folder / "position.csv").write_text("t_s,distance_ft\n0.3,0\n2.0,60\n4.0,110\n5.5,120\n")
    return folder


def _gps(path: Path) -> Path:
    start = dt.datetime.fromtimestamp(T0 - 2.0, dt.UTC)
    path.write_text("\n".join(_rmc(start + dt.timedelta(seconds=0.1 * i), 35.0)
                              for i in range(60)) + "\n")
    return path


@pytest.fixture
def inputs(tmp_path: Path) -> list[Path]:
    can_log = write_log(tmp_path / "rr3k.blf", rr3k_messages(6000, fail_at=5000))
    return [can_log, _gps(tmp_path / "gps.nmea"), _test_folder(tmp_path / "video")]


def test_kinds(inputs: list[Path], tmp_path: Path) -> None:
    assert [kind_of(p) for p in inputs] == ["can", "nmea", "video"]
    with pytest.raises(IngestError, match="unknown kind of input"):
        kind_of(Path(__file__))
    with pytest.raises(IngestError, match="no such file or folder"):
        kind_of(tmp_path / "missing.blf")


def test_can_gps_and_video_make_one_record(inputs: list[Path]) -> None:
    rec = read_inputs(inputs, IngestOptions(dbc="rr3k"))
    assert rec.test_id == "E2E" and rec.synthetic and rec.surface == "dirt"
    assert set(rec.channels()) == {"roll_rate", "gps_speed", "distance"}
    assert rec.roll_direction == 1
    t0 = T0 - rec.clock_origin_ns / 1e9  # the logs' start on the record's clock
    ri = rec.roll_initiation
    assert ri is not None and ri.t_s == pytest.approx(t0 + 0.3, abs=1e-6)
    assert ri.roll_rate_rad_s == pytest.approx(deg_to_rad(120.0), abs=deg_to_rad(5))
    gps = rec.gps_speed
    assert gps is not None
    after = source_clock_s(gps.t_s, rec.clock_origin_ns) >= T0 + 0.3 - 1e-6  # at trip: after
    assert np.array_equal((gps.flags & SampleFlag.AFTER_TRIP) != 0, after)
    assert rec.rest_distance_m == pytest.approx(ft_to_m(120.0))
    assert rec.total_roll_rad is None  # the sensor died: no integral through bad samples
    assert any("total roll angle not known" in w for w in rec.warnings)
    assert rec.roll_rate is not None and not rec.roll_rate.usable[5000:].any()


def test_detected_trip_and_events(tmp_path: Path) -> None:
    log = write_log(tmp_path / "rr.log", rr3k_messages(6000))
    rec = read_inputs([log], IngestOptions(dbc="rr3k"))
    ri = rec.roll_initiation
    t0 = T0 - rec.clock_origin_ns / 1e9  # the log's start on the record's clock
    # the profile rises linearly: 45 deg is reached at t = sqrt(2·45·1.5/600) = 0.474 s
    assert ri is not None and ri.t_s - t0 == pytest.approx(0.474, abs=0.005)
    assert "detected" in ri.source
    ev = detect_events(rec)
    assert ev.peak_roll_rate_s is not None and ev.peak_roll_rate_rad_s is not None
    assert ev.peak_roll_rate_s - t0 == pytest.approx(1.5, abs=0.01)
    assert np.degrees(ev.peak_roll_rate_rad_s) == pytest.approx(600, rel=0.01)
    assert ev.rest_s is not None and ev.rest_s - t0 == pytest.approx(4.95, abs=0.05)
    expected_total = deg_to_rad(0.5 * 600 * 5.0)  # area under the triangle
    assert rec.total_roll_rad == pytest.approx(expected_total, rel=0.002)


def test_left_roll_is_positive_in_the_record(tmp_path: Path) -> None:
    log = tmp_path / "left.log"
    messages = rr3k_messages(3000)
    dbm = load_dbc("rr3k")[0].get_message_by_name("RollRate")
    for m in messages:
        vals = decoded(dbm, m.data)
        vals["RollRate"] = -vals["RollRate"]
        m.data = bytearray(dbm.encode(vals))
    write_log(log, messages)
    rec = read_inputs([log], IngestOptions(dbc="rr3k"))
    assert rec.roll_direction == -1
    assert rec.roll_rate is not None and rec.roll_rate.values.max() > deg_to_rad(500)


def test_record_round_trip_through_mcap(inputs: list[Path], tmp_path: Path) -> None:
    rec = read_inputs(inputs, IngestOptions(dbc="rr3k"))
    assert rec.distance is not None
    rec = rec.with_channels({"distance": replace(rec.distance, error_sd=0.25)})
    out = tmp_path / "rec.mcap"
    write_record(rec, out)
    back = read_record(out)
    for name, ch in rec.channels().items():
        got = back.channels()[name]
        assert np.max(np.abs(got.t_s - ch.t_s)) < 1e-6  # ns in the file
        np.testing.assert_array_equal(got.values, ch.values)
        np.testing.assert_array_equal(got.flags, ch.flags)
        assert got.source == ch.source
        assert got.error_sd == (0.25 if name == "distance" else None)
    assert (back.test_id, back.vehicle, back.surface, back.synthetic) == (
        rec.test_id, rec.vehicle, rec.surface, rec.synthetic)
    assert back.roll_initiation == rec.roll_initiation
    assert back.warnings == rec.warnings
    meta = json.loads(custom_data(out)[RECORD_KEY])
    assert meta["synthetic"] is True and meta["provenance"]["generator"] == "tests"
    assert "roll_rate" in json.loads(custom_data(out)[CHANNELS_KEY])
    with AnyReader([out], default_typestore=rt.typestore()) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
    assert topics == {"/roll_rate": rt.IMU, "/gps/speed": rt.TWIST_STAMPED,
                      "/distance": rt.POINT_STAMPED, "/rollover/flags": rt.FLAGGED_RUN,
                      "/rollover/events": rt.ROLLOVER_EVENT}
    # a record is an input too
    again = read_inputs([out])
    assert again.channels().keys() == rec.channels().keys()


@pytest.mark.parametrize("error_sd", [0.0, -0.1, math.nan, math.inf])
def test_a_channel_error_must_be_a_positive_number(error_sd: float) -> None:
    with pytest.raises(IngestError, match="video: the error of a sample must be a positive"):
        Channel(np.arange(2.0), np.arange(2.0), "m", "video", error_sd=error_sd)


def test_truncated_record_and_atomic_write(inputs: list[Path], tmp_path: Path) -> None:
    rec = read_inputs(inputs, IngestOptions(dbc="rr3k"))
    out = tmp_path / "rec.mcap"
    write_record(rec, out)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(out.read_bytes()[: out.stat().st_size // 3])
    with pytest.raises(IngestError, match=r"cut.mcap: a test record cut off after \d+ of "
                                          r"its bytes \(its metadata is at the end\): copy it "
                                          "again, or write it again with 'rollover ingest'"):
        read_inputs([cut])
    with pytest.raises(IngestError, match="cannot write"):
        write_record(rec, tmp_path / "no" / "such" / "dir.mcap")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.mcap", "gps.nmea", "rec.mcap",
                                                          "rr3k.blf", "video"]


def test_conflicting_inputs_are_named(tmp_path: Path) -> None:
    a = write_log(tmp_path / "a.log", rr3k_messages(100))
    b = write_log(tmp_path / "b.asc", rr3k_messages(100))
    with pytest.raises(IngestError, match=r"two inputs give the roll_rate channel: .*a.log and "
                                          r".*b.asc"):
        read_inputs([a, b], IngestOptions(dbc="rr3k"))
    with pytest.raises(IngestError, match="a CAN log needs a DBC"):
        read_inputs([a])


def test_ingest_and_inspect_commands(inputs: list[Path], tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.mcap"
    args = [str(p) for p in inputs]
    assert main(["ingest", *args, "--dbc", "rr3k", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "test E2E  [SYNTHETIC data]" in text
    assert "fault sample(s)" in text and "stuck sample(s)" in text
    assert main(["inspect", str(out)]) == 0
    text = capsys.readouterr().out
    assert "roll_rate" in text and "after_trip" in text and "rest distance     120.0 ft" in text
    assert main(["ingest", *args, "-o", str(tmp_path / "x.mcap")]) == 1
    err = capsys.readouterr().err
    assert "a CAN log needs a DBC" in err and "Traceback" not in err
    assert not (tmp_path / "x.mcap").exists()


def test_inspect_raw_oxts_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = write_log(tmp_path / "oxts.trc", oxts_messages())
    assert main(["inspect", str(log), "--dbc", "oxts", "--trip-time", str(T0 + 0.5)]) == 0
    text = capsys.readouterr().out
    assert "clipped sample(s)" in text and "CLIPPED: the true peak is higher" in text


def test_inputs_are_recognised_by_content_first_then_by_name(tmp_path: Path) -> None:
    import shutil

    bags = Path(__file__).resolve().parents[2] / "bags"
    expected = {"AN": "video", "S3.mcap": "record", "S3/bag": "bag", "A2/bag": "bag",
                "S0/can.blf": "can", "S1/can.asc": "can", "S2/can.log": "can",
                "S4/can.trc": "can", "S0/gps.nmea": "nmea"}
    assert {name: kind_of(bags / name) for name in expected} == expected
    # by content where the name says nothing: a BLF as .bin, NMEA as .log, a record as .mcap
    blf = tmp_path / "log.bin"
    shutil.copy(bags / "S0" / "can.blf", blf)
    nmea = tmp_path / "gps.log"
    shutil.copy(bags / "S0" / "gps.nmea", nmea)
    assert (kind_of(blf), kind_of(nmea)) == ("can", "nmea")
    record = read_inputs([blf], IngestOptions(dbc="rr3k"))
    assert record.roll_rate is not None and record.roll_rate.t_s.size > 1000
    with pytest.raises(IngestError, match=r"unknown kind of input \(suffix '\.xyz'\)"):
        (tmp_path / "x.xyz").write_text("hello")
        kind_of(tmp_path / "x.xyz")
