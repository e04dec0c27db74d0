"""Real public instrument files (../shared/realdata/, README there): every one gives a
description or a one-line error naming the file; where one holds a quantity we read, our
values equal the owning library's reader."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ingest.readers import IngestOptions, read_inputs
from rollover_ros.cli import main
from tests.ingest.helpers import stamps_ns

REALDATA = Path(__file__).resolve().parents[2].parent / "shared" / "realdata"


def _inputs() -> list[Path]:
    """The inputs in the folder: bag folders (metadata.yaml), and files that are not part of
    one, not a DBC and not a sqlite side file."""
    found: list[Path] = []
    for p in sorted(REALDATA.rglob("*")):
        if p.is_dir():
            if (p / "metadata.yaml").is_file():
                found.append(p)
        elif (p.name != "README.md" and p.suffix not in (".dbc", ".db3-shm", ".db3-wal")
              and not (p.parent / "metadata.yaml").is_file()):
            found.append(p)
    return found


def test_the_real_files_are_there() -> None:
    assert len(_inputs()) >= 40


@pytest.mark.parametrize("path", _inputs(), ids=lambda p: str(p.relative_to(REALDATA)))
def test_every_real_file_is_described_or_refused_in_one_line(
        path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["inspect", str(path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert status in (0, 1)
    if status == 1:
        last = err[-1]
        assert last.startswith("rollover inspect: error: ") and str(path) in last
        assert "Traceback" not in "\n".join(err)


def test_a_real_imu_bag_reads_as_rosbags_reads_it() -> None:
    from rosbags.highlevel import AnyReader

    from ingest import ros_types as rt

    bag = REALDATA / "bags" / "plotjuggler_rosbag2_test"
    record = read_inputs([bag], IngestOptions())
    assert record.roll_rate is not None
    stamps, rates = [], []
    with AnyReader([bag], default_typestore=rt.typestore()) as reader:
        conns = [c for c in reader.connections if c.msgtype == rt.IMU]
        for conn, _, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            stamps.append(rt.stamp_ns(msg))
            rates.append(msg.angular_velocity.x)
    order = np.argsort(stamps)
    # the bag's integer stamps exactly, as seconds from the whole second before the first
    assert record.clock_origin_ns == min(stamps) // 10**9 * 10**9
    assert stamps_ns(record.roll_rate.t_s, record.clock_origin_ns) == np.asarray(
        stamps)[order].tolist()
    assert record.roll_rate.values * record.roll_direction == pytest.approx(
        np.asarray(rates)[order])


def test_a_real_gps_capture_gives_the_speeds_pynmea2_reads() -> None:
    import pynmea2

    from fit.model.units import KNOT_M_S

    log = REALDATA / "nmea" / "garmin38.log"
    record = read_inputs([log], IngestOptions())
    gps = record.gps_speed
    assert gps is not None
    knots = []
    for line in log.read_text(encoding="ascii", errors="replace").splitlines():
        if line.startswith("$GPRMC"):
            try:
                msg = pynmea2.parse(line)
            except pynmea2.ParseError:
                continue
            if msg.spd_over_grnd not in (None, ""):
                knots.append(float(msg.spd_over_grnd))
    assert knots and gps.values.size >= len(knots) * 0.9
    assert np.sort(gps.values)[-1] == pytest.approx(max(knots) * KNOT_M_S, rel=0.05)


def test_a_gpsd_capture_with_a_malformed_date_is_a_clear_error(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]
                                                               ) -> None:
    # gpsd's test capture line: a date field of "2208-1" (pynmea2 leaves it a string)
    log = tmp_path / "gpsd.log"
    log.write_text("$GPRMC,000231.099,A,4829.0005,N,00022.0015,E,0.15,212.28,2208-1,,,A*73\n")
    assert main(["inspect", str(log)]) == 1
    assert "no GPS speed" in capsys.readouterr().err


def test_nmea_is_recognised_by_content_after_a_banner(tmp_path: Path) -> None:
    # 30 lines of comments and proprietary banners, then another talker (IN): still NMEA,
    # by content; a .nmea file is NMEA by its name
    import pynmea2

    banner = ([f"# capture comment {i}" for i in range(25)] + ["$PMTK010,001*2E"] * 5
              + ["$GNTXT,01,01,02,u-blox AG*4C", "!AIVDM,1,1,,A,13aG?P0P00PD;88MD5MTDww@2<0L,0*7B",
                 "\x00\x01\xb5b binary"])
    epochs = []
    for i in range(5):
        hms = f"1200{i:02d}.00"
        epochs.append(str(pynmea2.RMC("IN", "RMC", (hms, "A", "4829.0005", "N", "00022.0015",
                                                    "E", f"{20 + i:.2f}", "212.28", "220819",
                                                    "", ""))))
    for name in ("capture.log", "capture.nmea"):
        log = tmp_path / name
        log.write_text("\n".join(banner + epochs) + "\n", encoding="latin-1")
        record = read_inputs([log], IngestOptions())
        assert record.gps_speed is not None
        assert record.gps_speed.values == pytest.approx(
            [(20 + i) * 1852 / 3600 for i in range(5)])
        assert any("skipped 1 AIS line(s), 1 binary line(s), 25 comment line(s), "
                   "5 proprietary line(s), 1 text line(s)" in w for w in record.warnings)


@pytest.mark.parametrize("name", ["logfile.asc", "test_CanMessage.blf", "test_CanFdMessage.asc",
                                  "test_CanMessage_V2_1.trc", "test_CanMessage.asc.gz"])
def test_inspect_without_a_dbc_counts_the_frames_as_python_can_reads_them(
        name: str, capsys: pytest.CaptureFixture[str]) -> None:
    import gzip
    import json
    from collections import Counter

    import can

    log = REALDATA / "can" / name
    assert main(["inspect", str(log), "--json"]) == 0
    out = json.loads(capsys.readouterr().out,
                     parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    (stats,) = out["can_logs"]
    readers = {".asc": can.ASCReader, ".blf": can.BLFReader, ".trc": can.TRCReader}
    if name.endswith(".gz"):
        with gzip.open(log, "rt") as fh:
            messages = list(can.ASCReader(fh))
    else:
        messages = list(readers[log.suffix](log))
    data = [m for m in messages if not (m.is_error_frame or m.is_remote_frame)]
    expected = Counter((m.arbitration_id, m.is_extended_id) for m in data)
    assert {(i["id"], i["extended"]): i["count"] for i in stats["ids"]} == dict(expected)
    assert stats["error_frames"] == sum(m.is_error_frame for m in messages)
    assert any(i["fd"] for i in stats["ids"]) == any(m.is_fd for m in data)
    assert main(["inspect", str(log)]) == 0
    assert "no DBC given: frames only" in capsys.readouterr().out


def test_a_bag_with_service_events_is_read_past_them(capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    # service-event topics' definitions are not parsed: the bag is read for the topics we
    # read (here none), not refused with the definitions' text
    bag = (REALDATA / "bags" / "rosbag2_test_resources" / "rosbag2_cpp" / "test" /
           "rosbag2_cpp" / "bags" / "topics_and_services.mcap")
    assert main(["inspect", str(bag)]) == 1
    err = capsys.readouterr().err
    assert "no topic of a type this reads" in err and "Could not parse" not in err
