"""NMEA GPS, video-analysis folders and ISO-MME: round trips and bad input."""

from __future__ import annotations

import datetime as dt
from dataclasses import replace
from pathlib import Path

import numpy as np
import pynmea2
import pytest

from fit.model.units import KMH_M_S, KNOT_M_S, deg_to_rad, ft_to_m, mph_to_m_s, rolls_to_rad
from ingest.errors import IngestError
from ingest.isomme import read_isomme
from ingest.nmea import read_nmea
from ingest.record import SampleFlag
from ingest.video import read_video_folder

START = dt.datetime(2024, 5, 6, 14, 30, 0, tzinfo=dt.UTC)


def _rmc(t: dt.datetime, knots: float, status: str = "A") -> str:
    return str(pynmea2.RMC("GP", "RMC", (t.strftime("%H%M%S.%f")[:9], status, "4807.038", "N",
                                         "01131.000", "E", f"{knots:.2f}", "084.4",
                                         t.strftime("%d%m%y"), "003.1", "W")))


def _vtg(kmh: float, mode: str = "A") -> str:
    return str(pynmea2.VTG("GP", "VTG", ("054.7", "T", "034.4", "M", f"{kmh / 1.852:.2f}", "N",
                                         f"{kmh:.2f}", "K", mode)))


def _gga(t: dt.datetime, quality: int) -> str:
    return str(pynmea2.GGA("GP", "GGA", (t.strftime("%H%M%S.%f")[:9], "4807.038", "N",
                                         "01131.000", "E", str(quality), "08", "0.9", "545.4",
                                         "M", "46.9", "M", "", "")))


def test_nmea_speeds_and_times_round_trip(tmp_path: Path) -> None:
    lines, expected = [], []
    for i in range(30):
        t = START + dt.timedelta(seconds=0.1 * i)
        kmh = 80.0 + i
        lines += [_rmc(t, kmh / 1.852), _vtg(kmh), _gga(t, 1)]
        expected.append((t.timestamp(), kmh * KMH_M_S))
    path = tmp_path / "gps.nmea"
    path.write_text("\n".join(lines) + "\n")
    part = read_nmea(path)
    ch = part.channels["gps_speed"]
    assert ch.t_s.tolist() == [e[0] for e in expected]
    np.testing.assert_allclose(ch.values, [e[1] for e in expected], rtol=1e-12)
    assert ch.usable.all() and not part.warnings


def test_nmea_rmc_only_knots_with_logger_prefix(tmp_path: Path) -> None:
    path = tmp_path / "gps.log"
    path.write_text("".join(f"{1700000000 + 0.1 * i:.3f} {_rmc(START, 30.0 + i)}\n"
                            for i in range(5)))
    ch = read_nmea(path).channels["gps_speed"]
    np.testing.assert_allclose(ch.t_s, 1700000000 + 0.1 * np.arange(5), rtol=0, atol=1e-6)
    np.testing.assert_allclose(ch.values, (30.0 + np.arange(5)) * KNOT_M_S, rtol=1e-12)


def test_nmea_fix_is_honoured_and_bad_lines_are_named(tmp_path: Path) -> None:
    lines = []
    for i in range(10):
        t = START + dt.timedelta(seconds=0.1 * i)
        lines += [_rmc(t, 40.0, "A" if i < 6 else "V"), _gga(t, 1 if i != 2 else 0)]
    lines.insert(3, lines[3][:-2] + "00")  # a checksum error
    path = tmp_path / "fix.nmea"
    path.write_text("\n".join(lines))
    part = read_nmea(path)
    ch = part.channels["gps_speed"]
    assert np.flatnonzero(ch.flags & SampleFlag.NO_FIX).tolist() == [2, 6, 7, 8, 9]
    assert any("skipped 1 line(s) that are not valid NMEA" in w and "line 4" in w
               for w in part.warnings)
    none = tmp_path / "nofix.nmea"
    none.write_text("\n".join(_rmc(START + dt.timedelta(seconds=i), 10.0, "V")
                              for i in range(3)))
    with pytest.raises(IngestError, match=r"nofix.nmea: no GPS fix: 3 speed sample\(s\)"):
        read_nmea(none)
    empty = tmp_path / "empty.nmea"
    empty.write_text("hello\n")
    with pytest.raises(IngestError, match=r"empty.nmea: no GPS speed"):
        read_nmea(empty)


TEST_YAML = """\
test_id: V1
vehicle: {name: Test car, height_ft: 5.6, width_ft: 5.9, k_ft: 2.25}
surface: dirt
source: a made-up test
synthetic: true
provenance: {generator: tests}
roll_initiation: {t_s: 0.0, speed_mph: 40, roll_rate_deg_s: 200, roll_angle_rolls: 0.15}
first_contact_s: 0.25
rest_distance_ft: 150
total_roll_rolls: 4.5
"""


def test_video_folder_round_trip(tmp_path: Path) -> None:
    (tmp_path / "test.yaml").write_text(TEST_YAML)
    (tmp_path / "position.csv").write_text("t_s,distance_ft\n0,0\n1.5,60\n3.2,120\n5.0,150\n")
    (tmp_path / "roll_angle.csv").write_text(
        "t_s,roll_angle_deg\n" + "".join(f"{0.3 * i:.1f},{90 * i}\n" for i in range(19)))
    part = read_video_folder(tmp_path)
    assert part.test_id == "V1" and part.synthetic is True and part.surface == "dirt"
    assert part.vehicle is not None
    assert part.vehicle.r_m == pytest.approx(ft_to_m(11.5) / np.pi, rel=1e-12)
    assert part.provenance == {"generator": "tests", "test_source": "a made-up test"}
    assert part.roll_initiation is not None
    assert part.roll_initiation.speed_m_s == pytest.approx(mph_to_m_s(40.0), rel=1e-12)
    assert part.roll_initiation.roll_angle_rad == pytest.approx(rolls_to_rad(0.15), rel=1e-12)
    assert part.rest_distance_m == pytest.approx(ft_to_m(150.0), rel=1e-12)
    assert part.total_roll_rad == pytest.approx(rolls_to_rad(4.5), rel=1e-12)
    d = part.channels["distance"]
    assert d.t_s.tolist() == [0, 1.5, 3.2, 5.0]
    expected_ft = np.array([0, 60, 120, 150.0])
    np.testing.assert_allclose(d.values, ft_to_m(expected_ft), rtol=1e-15)
    expected_deg = 90.0 * np.arange(19, dtype=np.float64)
    np.testing.assert_allclose(part.channels["roll_angle"].values, deg_to_rad(expected_deg),
                               rtol=1e-15)


def test_a_folder_with_test_yaml_alone_gives_the_other_inputs_their_test(
        tmp_path: Path) -> None:
    # a CAN log or bag has no vehicle, surface or events: test.yaml alone gives them
    from ingest.bag_topics import BagTopics
    from ingest.readers import IngestOptions, read_inputs

    bags = Path(__file__).resolve().parents[2] / "bags"
    rr3k = IngestOptions(dbc="rr3k", topics=BagTopics(roll_rate="/from_can_bus"))
    (tmp_path / "test.yaml").write_bytes((bags / "S3" / "test.yaml").read_bytes())
    part = read_video_folder(tmp_path)
    assert part.channels == {} and part.vehicle is not None and part.surface == "dirt"
    record = read_inputs([bags / "S3" / "bag", tmp_path], rr3k)
    whole = read_inputs([bags / "S3" / "bag", bags / "S3"], rr3k)
    assert record.vehicle == whole.vehicle and record.surface == whole.surface
    assert record.roll_initiation is not None and whole.roll_initiation is not None
    assert replace(record.roll_initiation, source="") == replace(whole.roll_initiation,
                                                                 source="")
    assert record.roll_rate is not None and whole.roll_rate is not None and record.distance is None
    np.testing.assert_array_equal(record.roll_rate.values, whole.roll_rate.values)


def test_a_folders_instrument_files_not_given_are_named_in_a_warning() -> None:
    # a folder gives its test.yaml and CSVs: S2's CAN and NMEA logs beside them are read only
    # when given too, and the record says which were left out
    from ingest.readers import IngestOptions, read_inputs

    s2 = Path(__file__).resolve().parents[2] / "bags" / "S2"
    alone = read_inputs([s2])
    assert alone.roll_rate is None and alone.gps_speed is None
    assert (f"{s2}: not read: can.log, gps.nmea (a folder gives its test.yaml and CSVs; give "
            "the other files as inputs too)") in alone.warnings
    named = read_inputs([s2 / "can.log", s2, s2 / "gps.nmea"], IngestOptions(dbc="rr3k"))
    assert named.roll_rate is not None and named.gps_speed is not None
    assert not any("not read" in w for w in named.warnings)


@pytest.mark.parametrize(("csv_text", "message"), [
    ("t_s,distance\n0,0\n", "'distance' has no unit; name it distance_<unit>"),
    ("t_s,distance_furlongs\n0,0\n", "no distance column with a unit"),
    ("time,distance_ft\n0,0\n", r"no time column \(t_s\)"),
    ("t_s,distance_ft\n0,0\n1,abc\n", "line 3: not two numbers"),
    ("t_s,distance_ft\n0,0\n0,1\n", "time is not strictly increasing at sample 1"),
    ("t_s,distance_s\n0,0\n", "'distance_s': s is not a unit of length"),
])
def test_video_folder_bad_csv(tmp_path: Path, csv_text: str, message: str) -> None:
    (tmp_path / "test.yaml").write_text("test_id: X\n")
    (tmp_path / "position.csv").write_text(csv_text)
    with pytest.raises(IngestError, match=message) as info:
        read_video_folder(tmp_path)
    assert "position.csv" in str(info.value)


def test_video_folder_bad_yaml(tmp_path: Path) -> None:
    (tmp_path / "position.csv").write_text("t_s,distance_ft\n0,0\n")
    (tmp_path / "test.yaml").write_text("vehicle: {}\n")
    with pytest.raises(IngestError, match=r"test.yaml: needs at least test_id"):
        read_video_folder(tmp_path)
    (tmp_path / "test.yaml").write_text("test_id: X\nvehicle: {r_ft: 3}\n")
    with pytest.raises(IngestError, match="vehicle needs k"):
        read_video_folder(tmp_path)
    (tmp_path / "test.yaml").write_text("test_id: X\nrest_distance: 12\n")
    with pytest.raises(IngestError, match="'rest_distance' has no unit"):
        read_video_folder(tmp_path)
    (tmp_path / "test.yaml").write_text("test_id: X\nroll_initiation: {1: 2}\n")
    with pytest.raises(IngestError, match="roll_initiation needs t_s"):
        read_video_folder(tmp_path)


def test_video_folder_stated_errors(tmp_path: Path) -> None:
    (tmp_path / "position.csv").write_text("t_s,distance_ft\n0,0\n1,30\n")
    (tmp_path / "roll_angle.csv").write_text("t_s,roll_angle_deg\n0,0\n1,90\n")
    (tmp_path / "test.yaml").write_text(
        "test_id: X\nerrors: {distance_ft: 1.0, roll_angle_deg: 2.5, speed_mph: 1}\n")
    part = read_video_folder(tmp_path)
    assert part.channels["distance"].error_sd == pytest.approx(ft_to_m(1.0), rel=1e-12)
    assert part.channels["roll_angle"].error_sd == pytest.approx(deg_to_rad(2.5), rel=1e-12)
    assert part.warnings == (f"{tmp_path / 'test.yaml'}: errors: speed given, but there is no "
                             "speed.csv",)
    (tmp_path / "test.yaml").write_text("test_id: X\n")
    assert read_video_folder(tmp_path).channels["distance"].error_sd is None


@pytest.mark.parametrize(("errors", "message"), [
    ("[1, 2]", "errors = \\[1, 2\\]: must be a mapping"),
    ("{distance_ft: 0}", "errors: distance = 0 m: an error .* must be above 0"),
    ("{distance_ft: -1}", "errors: distance = -0.3048 m"),
    ("{distance_ft: .nan}", "errors: distance_ft = nan is not finite"),
    ("{distance: 1}", "errors: 'distance' has no unit"),
    ("{position_ft: 1}", "errors: position_ft: not a channel with a unit"),
    ("{roll_angle_ft: 1}", "errors: 'roll_angle_ft': ft is not a unit of angle"),
    ("{1: 2}", "errors: 1: not a channel with a unit"),
])
def test_video_folder_bad_errors(tmp_path: Path, errors: str, message: str) -> None:
    (tmp_path / "position.csv").write_text("t_s,distance_ft\n0,0\n")
    (tmp_path / "test.yaml").write_text(f"test_id: X\nerrors: {errors}\n")
    with pytest.raises(IngestError, match=message) as info:
        read_video_folder(tmp_path)
    assert "test.yaml" in str(info.value)


def _write_isomme(folder: Path, code: str, values: list[float], unit: str = "deg/s",
                  stated: int | None = None) -> None:
    (folder / "Channel").mkdir(parents=True)
    (folder / "T42.mme").write_text("Data format edition number :1.6\n"
                                    "Laboratory test ref. number :T42\n")
    (folder / "Channel" / "T42.chn").write_text("Number of channels :1\n"
                                                f"Name of channel 001 :{code} / roll rate\n")
    head = (f"Name of the channel :roll rate\nChannel code :{code}\nUnit :{unit}\n"
            f"Time of first sample :-0.0100\nSampling interval :0.0001\n"
            f"Number of samples :{stated if stated is not None else len(values)}\n")
    (folder / "Channel" / "T42.001").write_text(head + "".join(f"{v}\n" for v in values))


def test_isomme_round_trip(tmp_path: Path) -> None:
    values = [float(v) for v in np.linspace(0, 500, 300)]
    _write_isomme(tmp_path, "10VEHC0000CGAVXP", values)
    part = read_isomme(tmp_path)
    ch = part.channels["roll_rate"]
    assert part.test_id == "T42"
    np.testing.assert_allclose(ch.values, deg_to_rad(np.array(values)), rtol=1e-15)
    np.testing.assert_allclose(ch.t_s, -0.01 + 1e-4 * np.arange(300), rtol=0, atol=1e-15)


def test_isomme_bad_input(tmp_path: Path) -> None:
    _write_isomme(tmp_path / "a", "10VEHC0000CGACXP", [1.0, 2.0, 3.0])
    with pytest.raises(IngestError, match=r"no vehicle roll-rate channel"):
        read_isomme(tmp_path / "a")
    _write_isomme(tmp_path / "b", "10VEHC0000CGAVXP", [1.0, 2.0, 3.0], stated=10)
    with pytest.raises(IngestError, match=r"T42.001: 10VEHC0000CGAVXP: 3 values, the header "
                                          r"says 10 \(truncated\?\)"):
        read_isomme(tmp_path / "b")
    _write_isomme(tmp_path / "c", "10VEHC0000CGAVXP", [1.0, 2.0, 3.0], unit="g")
    with pytest.raises(IngestError, match="unit 'g' is not one this reads"):
        read_isomme(tmp_path / "c")


def test_isomme_novalue_samples_are_flagged_not_refused(tmp_path: Path) -> None:
    values: list[object] = [float(v) for v in np.linspace(0, 500, 300)]
    values[40] = "NOVALUE"
    _write_isomme(tmp_path, "10VEHC0000CGAVXP", values)  # type: ignore[arg-type]
    ch = read_isomme(tmp_path).channels["roll_rate"]
    assert ch.t_s.size == 300
    assert np.flatnonzero(~ch.usable).tolist() == [40]
    assert ch.count(SampleFlag.NONFINITE) == 1


def test_a_test_yaml_names_the_dbc_of_its_can_logs(tmp_path: Path) -> None:
    # S2's test.yaml with dbc: rr3k decodes its CAN log given with it, no --dbc; a DBC file
    # is relative to the folder; two test.yaml naming different ones, or a dbc that is not
    # a name, are refused with one line
    from ingest.readers import IngestOptions, read_inputs

    s2 = Path(__file__).resolve().parents[2] / "bags" / "S2"
    folder = tmp_path / "S2"
    folder.mkdir()
    meta = (s2 / "test.yaml").read_text(encoding="utf-8")
    (folder / "test.yaml").write_text(meta + "dbc: rr3k\n", encoding="utf-8")
    told = read_inputs([s2 / "can.log", s2 / "gps.nmea", s2], IngestOptions(dbc="rr3k"))
    named = read_inputs([s2 / "can.log", s2 / "gps.nmea", folder])
    assert named.roll_rate is not None and told.roll_rate is not None
    np.testing.assert_array_equal(named.roll_rate.values, told.roll_rate.values)
    (folder / "test.yaml").write_text(meta + "dbc: vehicle.dbc\n", encoding="utf-8")
    with pytest.raises(IngestError, match=f"{folder / 'vehicle.dbc'}: no shipped signal map"):
        read_inputs([s2 / "can.log", folder])
    other = tmp_path / "other"
    other.mkdir()
    (other / "test.yaml").write_text(meta + "dbc: oxts\n", encoding="utf-8")
    (folder / "test.yaml").write_text(meta + "dbc: rr3k\n", encoding="utf-8")
    with pytest.raises(IngestError, match="name different DBCs or signal maps"):
        read_inputs([s2 / "can.log", folder, other])
    for bad, said in (("[rr3k]", r"\['rr3k'\]"), ('" "', "' '")):
        (folder / "test.yaml").write_text(meta + f"dbc: {bad}\n", encoding="utf-8")
        with pytest.raises(IngestError, match=f"dbc: give a file name or rr3k / oxts, not {said}"):
            read_inputs([s2 / "can.log", folder])
