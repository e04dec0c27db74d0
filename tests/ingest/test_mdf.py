"""ASAM MDF4: a CAN bus log written by python-can's MF4Writer and decoded with a DBC, and a file
of decoded signals written by asammdf read through a channel map; round trips."""

from __future__ import annotations

from pathlib import Path

import can
import numpy as np
import pytest

from ingest.errors import IngestError
from ingest.readers import IngestOptions, read_inputs
from rollover_ros.cli import main
from tests.ingest.helpers import decoded_roll_rate, rr3k_messages, source_clock_s, write_log


def _bus_log(path: Path, messages: list[can.Message]) -> Path:
    with can.MF4Writer(path) as writer:
        for m in messages:
            writer.on_message_received(m)
    return path


def test_an_mf4_bus_log_decodes_as_the_same_frames_in_candump(tmp_path: Path) -> None:
    messages = rr3k_messages(1500)
    mf4 = _bus_log(tmp_path / "bus.mf4", messages)
    log = write_log(tmp_path / "bus.log", messages)
    from_mf4 = read_inputs([mf4], IngestOptions(dbc="rr3k"))
    from_log = read_inputs([log], IngestOptions(dbc="rr3k"))
    assert from_mf4.roll_rate is not None and from_log.roll_rate is not None
    assert from_mf4.roll_rate.t_s == pytest.approx(from_log.roll_rate.t_s, abs=1e-6)
    assert from_mf4.roll_rate.values == pytest.approx(from_log.roll_rate.values)
    expected = np.radians(decoded_roll_rate("rr3k", "RollRate", messages))
    assert from_mf4.roll_rate.values * from_mf4.roll_direction == pytest.approx(expected)


def test_an_mf4_bus_log_without_a_dbc_is_a_clear_error(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    mf4 = _bus_log(tmp_path / "bus.mf4", rr3k_messages(50))
    assert main(["inspect", str(mf4)]) == 1
    assert "an MDF4 CAN bus log needs a DBC" in capsys.readouterr().err


def _signals(path: Path) -> tuple[np.ndarray, np.ndarray]:
    from asammdf import MDF, Signal

    t = np.arange(0.0, 2.0, 0.001)
    rate = 300.0 * np.sin(2.0 * t)
    mdf = MDF(version="4.10")
    mdf.append([Signal(rate, t, name="AngRateX", unit="deg/s"),
                Signal(15.0 + 0.0 * t, t, name="VelForward", unit="km/h")])
    mdf.save(path, overwrite=True)
    mdf.close()
    return t, rate


def test_decoded_signals_through_a_channel_map(tmp_path: Path) -> None:
    from asammdf import MDF

    mf4 = tmp_path / "signals.mf4"
    _, rate = _signals(mf4)
    cmap = tmp_path / "map.yaml"
    cmap.write_text("roll_rate:\n  channel: AngRateX\n  sign: -1\n"
                    "speed:\n  channel: VelForward\n", encoding="utf-8")
    record = read_inputs([mf4], IngestOptions(signal_map=str(cmap)))
    assert record.roll_rate is not None and record.speed is not None
    with MDF(mf4) as mdf:
        start = mdf.start_time.timestamp()
        sig = mdf.get("AngRateX")
        assert source_clock_s(record.roll_rate.t_s, record.clock_origin_ns) == pytest.approx(
            start + sig.timestamps, abs=1e-6)
    # REP 103 in the record's roll direction: sign -1 in the map, then the roll's sign
    assert record.roll_rate.values * record.roll_direction == pytest.approx(
        -np.radians(rate))
    assert record.speed.values == pytest.approx(15.0 / 3.6)


def test_decoded_signals_need_a_map_naming_channels_it_has(tmp_path: Path) -> None:
    mf4 = tmp_path / "signals.mf4"
    _signals(mf4)
    with pytest.raises(IngestError, match=r"decoded signals \(AngRateX, VelForward\); name the"):
        read_inputs([mf4], IngestOptions())
    cmap = tmp_path / "map.yaml"
    cmap.write_text("roll_rate:\n  channel: GyroX\n", encoding="utf-8")
    with pytest.raises(IngestError, match=r"no channel 'GyroX'"):
        read_inputs([mf4], IngestOptions(signal_map=str(cmap)))


def test_bus_frames_are_the_frames_python_can_reads(tmp_path: Path) -> None:
    from ingest.mdf import bus_frames

    messages = [can.Message(timestamp=1.7e9 + 0.001 * i,
                            arbitration_id=0x1234567 if i % 3 == 0 else 0x100 + i % 2,
                            is_extended_id=i % 3 == 0, data=bytes(range(i % 7, i % 7 + 8))[
                                : 8 if i % 5 else 3]) for i in range(600)]
    mf4 = _bus_log(tmp_path / "bus.mf4", messages)
    frames = bus_frames(mf4)
    ref = [m for m in can.MF4Reader(mf4) if not (m.is_error_frame or m.is_remote_frame)]
    assert len(frames) == len(ref) == 600
    assert frames.t_s == pytest.approx([m.timestamp for m in ref], abs=1e-6)
    assert frames.arbitration_id.tolist() == [m.arbitration_id for m in ref]
    assert frames.is_extended.tolist() == [m.is_extended_id for m in ref]
    assert frames.dlc.tolist() == [len(m.data) for m in ref]
    assert [bytes(row[:n]) for row, n in zip(frames.data, frames.dlc, strict=True)] == [
        bytes(m.data) for m in ref]
