"""CAN logs decoded with a real-world DBC (cantools' vehicle.dbc, OxTS RT layout: 29-bit
identifiers, units such as degrees/s), against cantools' own decode; the 11/29-bit flag;
frames longer than the DBC says."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import can
import numpy as np
import pytest

from ingest.errors import IngestError
from ingest.readers import IngestOptions, read_inputs
from ingest.signal_map import load_dbc
from rollover_ros.cli import main

VEHICLE_DBC = Path(__file__).resolve().parents[2].parent / "shared" / "realdata" / "can" / (
    "vehicle.dbc")


def _db() -> Any:
    """vehicle.dbc through cantools (as the signal map loads it)."""
    return load_dbc(VEHICLE_DBC)[0]


def _log(path: Path, frames: list[can.Message]) -> Path:
    with can.CanutilsLogWriter(path) as writer:
        for m in frames:
            writer.on_message_received(m)
    return path


def _gyro_frames(n: int, *, extended: bool = True, extra: int = 0) -> tuple[
        list[can.Message], np.ndarray]:
    db = _db()
    msg = db.get_message_by_name("RT_SB_Gyro_Rates")
    roll = 100.0 * np.sin(np.linspace(0, 3, n))  # deg/s
    out = []
    for i, r in enumerate(roll):
        data = msg.encode({"Validity_Gyro_Rate_Yaw": 1, "Validity_Gyro_Rate_Pitch": 1,
                           "Validity_Gyro_Rate_Roll": 1, "Accuracy_Gyro_Rates": 0,
                           "Gyro_Rate_Yaw": 0.0, "Gyro_Rate_Pitch": 0.0,
                           "Gyro_Rate_Roll": round(float(r), 2)})
        out.append(can.Message(timestamp=1000.0 + 0.01 * i, arbitration_id=msg.frame_id,
                               is_extended_id=extended, data=bytes(data) + bytes(extra),
                               is_fd=len(data) + extra > 8))
    return out, roll


def _map(tmp_path: Path) -> Path:
    path = tmp_path / "map.yaml"
    path.write_text(f"dbc: {VEHICLE_DBC}\nroll_rate:\n  message: RT_SB_Gyro_Rates\n"
                    "  signal: Gyro_Rate_Roll\n  sign: 1\n", encoding="utf-8")
    return path


def test_a_real_dbc_with_29_bit_ids_and_degrees_per_second(tmp_path: Path) -> None:
    frames, _ = _gyro_frames(300)
    log = _log(tmp_path / "gyro.log", frames)
    record = read_inputs([log], IngestOptions(signal_map=str(_map(tmp_path))))
    assert record.roll_rate is not None
    db = _db()
    expected = [db.decode_message(f.arbitration_id, bytes(f.data))["Gyro_Rate_Roll"]
                for f in frames]
    assert np.degrees(record.roll_rate.values * record.roll_direction) == pytest.approx(
        expected, abs=1e-9)


def test_the_11_or_29_bit_flag_must_match_the_dbc(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    # the same identifier as an 11-bit frame is another message
    frames, _ = _gyro_frames(50, extended=False)
    for f in frames:
        f.arbitration_id &= 0x7FF
    log = _log(tmp_path / "gyro11.log", frames)
    with pytest.raises(IngestError, match=r"no frames of any mapped message"):
        read_inputs([log], IngestOptions(signal_map=str(_map(tmp_path))))
    assert main(["inspect", str(log), "--map", str(_map(tmp_path))]) == 1
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_frames_longer_than_the_dbc_and_a_unit_from_the_map(tmp_path: Path) -> None:
    # RT_DL1MK3_Angle_1 is 2 bytes in the DBC, with no unit; a logger sends 8-byte frames.
    # Decoded from their first bytes (as cantools decodes with allow_excess), with a
    # warning; the unit comes from the map's 'unit:'
    db = _db()
    msg = db.get_message_by_name("RT_DL1MK3_Angle_1")
    angles = np.round(np.linspace(40.0, 400.0, 100), 1)
    frames = [can.Message(timestamp=50.0 + 0.01 * i, arbitration_id=msg.frame_id,
                          is_extended_id=True,
                          data=bytes(msg.encode({"Angle_1": float(a)})) + bytes(6))
              for i, a in enumerate(angles)]
    log = _log(tmp_path / "angle.log", frames)
    smap = tmp_path / "angle.yaml"
    smap.write_text(f"dbc: {VEHICLE_DBC}\nroll_angle:\n  message: RT_DL1MK3_Angle_1\n"
                    "  signal: Angle_1\n  unit: degrees\n", encoding="utf-8")
    record = read_inputs([log], IngestOptions(signal_map=str(smap)))
    assert record.roll_angle is not None
    expected = [msg.decode(bytes(f.data), allow_excess=True)["Angle_1"]
                for f in frames]
    assert np.degrees(record.roll_angle.values * record.roll_direction) == pytest.approx(
        expected, abs=1e-9)
    assert any("longer than the DBC's 2 bytes" in w for w in record.warnings)
    # without the map's unit the missing one is named, with what to do
    smap.write_text(smap.read_text().replace("  unit: degrees\n", ""), encoding="utf-8")
    with pytest.raises(IngestError, match=r"add 'unit: \.\.\.'"):
        read_inputs([log], IngestOptions(signal_map=str(smap)))


@pytest.mark.parametrize("suffix", [".asc", ".blf", ".mf4"])
def test_can_fd_frames_decode_as_cantools_decodes_them(tmp_path: Path, suffix: str) -> None:
    # a 64-byte CAN FD message with a little-endian roll rate at byte 50 and a big-endian
    # roll angle at bytes 60-61 (beyond the first 8 bytes), among classic frames
    from cantools.database import Database
    from cantools.database.can import Message, Signal
    from cantools.database.conversion import BaseConversion

    tenth = BaseConversion.factory(scale=0.1)
    rate = Signal("RollRate", start=400, length=16, is_signed=True, conversion=tenth,
                  unit="deg/s")
    angle = Signal("RollAngle", start=487, length=16, byte_order="big_endian",
                   is_signed=True, conversion=tenth, unit="deg")
    fd = Message(frame_id=0x1F0, name="FdGyro", length=64, signals=[rate, angle], is_fd=True)
    db = Database(messages=[fd])
    dbc = tmp_path / "fd.dbc"
    dbc.write_text(db.as_dbc_string(), encoding="utf-8")
    (tmp_path / "fd.yaml").write_text(
        f"dbc: {dbc}\nroll_rate:\n  message: FdGyro\n  signal: RollRate\n"
        "roll_angle:\n  message: FdGyro\n  signal: RollAngle\n", encoding="utf-8")
    t = np.arange(400) * 1e-3
    frames = []
    for i, ti in enumerate(t):
        data = fd.encode({"RollRate": round(250 * np.sin(3 * ti), 1),
                          "RollAngle": round(90 * ti, 1)})
        frames.append(can.Message(timestamp=1.7e9 + ti, arbitration_id=0x1F0,
                                  is_extended_id=False, is_fd=True, data=bytes(data)))
        if i % 4 == 0:  # a classic frame of another id in between
            frames.append(can.Message(timestamp=1.7e9 + ti + 1e-4, arbitration_id=0x55,
                                      is_extended_id=False, data=bytes(8)))
    writers = {".asc": can.ASCWriter, ".blf": can.BLFWriter, ".mf4": can.MF4Writer}
    log = tmp_path / f"fd{suffix}"
    with writers[suffix](log) as writer:
        for m in frames:
            writer.on_message_received(m)
    record = read_inputs([log], IngestOptions(signal_map=str(tmp_path / "fd.yaml")))
    assert record.roll_rate is not None and record.roll_angle is not None
    expected: list[Any] = [fd.decode(bytes(m.data)) for m in frames if m.arbitration_id == 0x1F0]
    assert np.degrees(record.roll_rate.values * record.roll_direction) == pytest.approx(
        [e["RollRate"] for e in expected], abs=1e-9)
    assert np.degrees(record.roll_angle.values * record.roll_direction) == pytest.approx(
        [e["RollAngle"] for e in expected], abs=1e-9)
