"""CAN: vectorised decode equals cantools; every log format round-trips; bad input is named."""

from __future__ import annotations

from pathlib import Path

import can
import cantools
import numpy as np
import pytest
from cantools.database.can import Database

from ingest.can_decode import decode, raw_reader, raw_values
from ingest.can_frames import FrameCollector, read_can_log
from ingest.errors import IngestError
from ingest.record import SampleFlag
from ingest.signal_map import load_dbc, load_signal_map
from tests.ingest.helpers import (
    T0,
    decoded,
    decoded_roll_rate,
    oxts_messages,
    rr3k_messages,
    write_log,
)

BIG_ENDIAN_DBC = """VERSION ""
BS_:
BU_: X
BO_ 100 M: 8 X
 SG_ A : 0|16@1- (0.1,0) [-3276.8|3276.7] "deg/s" X
 SG_ B : 23|12@0- (0.5,-3) [0|0] "m" X
 SG_ C : 40|5@1+ (1,0) [0|31] "" X
 SG_ D : 55|10@0+ (2,1) [0|0] "" X
"""


@pytest.mark.parametrize("dbc", ["rr3k", "oxts", "big-endian"])
def test_vectorised_decode_equals_cantools_per_frame(dbc: str) -> None:
    db = (cantools.database.load_string(BIG_ENDIAN_DBC, "dbc") if dbc == "big-endian"
          else load_dbc(dbc)[0])
    assert isinstance(db, Database)
    data = np.random.default_rng(0).integers(0, 256, (5000, 8), dtype=np.uint8)
    for msg in db.messages:
        reference = [decoded(msg, bytes(row), scaling=False) for row in data]
        for sig in msg.signals:
            assert np.array_equal(raw_values(data, sig), [r[sig.name] for r in reference]), \
                (msg.name, sig.name)
            # the one-frame path of live decoding (the node) gives the same integers
            read = raw_reader(sig)
            assert [read(bytes(row)) for row in data[:500]] == [
                r[sig.name] for r in reference[:500]], (msg.name, sig.name)
        scaled = [decoded(msg, bytes(row)) for row in data[:200]]
        for sig in msg.signals:
            phys = raw_values(data[:200], sig) * sig.scale + sig.offset
            np.testing.assert_allclose(phys, [r[sig.name] for r in scaled], rtol=1e-12)


@pytest.mark.parametrize("suffix", [".log", ".asc", ".blf", ".trc"])
def test_every_log_format_round_trips(tmp_path: Path, suffix: str) -> None:
    messages = rr3k_messages(500)
    frames = read_can_log(write_log(tmp_path / f"x{suffix}", messages))
    assert len(frames) == len(messages)
    assert frames.arbitration_id.tolist() == [m.arbitration_id for m in messages]
    assert np.array_equal(frames.data, np.array([list(m.data) for m in messages], np.uint8))
    expected_t = np.array([m.timestamp for m in messages])
    # the exact resolution each format stores: candump and BLF 1 µs/1 ns, ASC 1 µs, TRC 0.1 µs
    resolution = {".log": 1e-6, ".asc": 1e-6, ".blf": 1e-8, ".trc": 1e-6}[suffix]
    assert np.max(np.abs(frames.t_s - expected_t)) <= resolution
    assert frames.t_s[0] > T0 - 1  # absolute timestamps, also from ASC


def test_rr3k_channel_values_and_counter_gap(tmp_path: Path) -> None:
    messages = rr3k_messages(1000, drop=(400, 401, 402))
    frames = read_can_log(write_log(tmp_path / "rr.blf", messages))
    channels, report = decode(frames, load_signal_map(None, "rr3k"))
    rate = channels["roll_rate"]
    expected = decoded_roll_rate("rr3k", "RollRate", messages)
    np.testing.assert_allclose(np.degrees(rate.values), expected, rtol=1e-12, atol=1e-9)
    assert rate.unit == "rad/s"
    assert np.flatnonzero(rate.flags & SampleFlag.DROPOUT).tolist() == [400]
    assert any("shows 3 missing frame(s)" in w for w in report.warnings)
    assert rate.usable.all()


def test_clipped_oxts_log_is_flagged_with_the_right_ranges(tmp_path: Path) -> None:
    messages = oxts_messages()
    frames = read_can_log(write_log(tmp_path / "oxts.asc", messages))
    channels, report = decode(frames, load_signal_map(None, "oxts"))
    rate = channels["roll_rate"]
    truth = np.array(decoded_roll_rate("oxts", "AngRateX", messages))
    at_limit = np.abs(truth) >= 327.67
    assert at_limit.sum() > 100  # the profile reaches 600 deg/s: it clips for a while
    clipped = (rate.flags & SampleFlag.CLIPPED) != 0
    assert np.array_equal(clipped, at_limit)
    (start, end, count), = rate.flag_ranges(SampleFlag.CLIPPED)
    assert count == at_limit.sum()
    assert start == pytest.approx(T0 + np.flatnonzero(at_limit)[0] / 100.0, abs=1e-6)
    assert end == pytest.approx(T0 + np.flatnonzero(at_limit)[-1] / 100.0, abs=1e-6)
    assert not rate.usable[at_limit].any()
    assert any("clipped" in w for w in report.warnings)


def test_dead_sensor_is_flagged_from_its_failure_on(tmp_path: Path) -> None:
    frames = read_can_log(write_log(tmp_path / "dead.log", rr3k_messages(1500, fail_at=900)))
    rate = decode(frames, load_signal_map(None, "rr3k"))[0]["roll_rate"]
    status = np.flatnonzero(rate.flags & SampleFlag.FAULT)
    stuck = np.flatnonzero(rate.flags & SampleFlag.STUCK)
    assert status.tolist() == list(range(900, 1500))
    assert stuck.tolist() == list(range(900, 1500))
    assert rate.usable[:900].all() and not rate.usable[900:].any()


def test_stuck_sensor_without_status_and_garbage(tmp_path: Path) -> None:
    db, _ = load_dbc("rr3k")
    msg = db.get_message_by_name("RollRate")
    rng = np.random.default_rng(3)
    col = FrameCollector("mem")
    for i in range(600):
        value = (rng.normal(100, 2) if i < 200 else 55.5 if i < 400
                 else rng.uniform(-3000, 3000))
        col.add(T0 + i / 1000, msg.frame_id, False,
                msg.encode({"RollRate": round(value, 1), "PitchRate": 0, "YawRate": 0,
                            "Status": 0, "Counter": i % 256}))
    rate = decode(col.frames(), load_signal_map(None, "rr3k"))[0]["roll_rate"]
    stuck = np.flatnonzero(rate.flags & SampleFlag.STUCK)
    assert stuck.tolist() == list(range(200, 400))
    garbage = (rate.flags[400:] & SampleFlag.IMPLAUSIBLE) != 0
    assert garbage.mean() > 0.9
    assert not (rate.flags[:200] & ~np.uint8(SampleFlag.DROPOUT)).any()


def test_wrong_dlc_unknown_ids_and_missing_signal(tmp_path: Path) -> None:
    messages = rr3k_messages(300)
    messages[10] = can.Message(timestamp=messages[10].timestamp, arbitration_id=0x100,
                               data=messages[10].data[:6], is_extended_id=False)
    messages.append(can.Message(timestamp=T0 + 1.0, arbitration_id=0x7FF, data=b"\x01",
                                is_extended_id=False))
    frames = read_can_log(write_log(tmp_path / "x.log", messages))
    channels, report = decode(frames, load_signal_map(None, "rr3k"))
    assert channels["roll_rate"].t_s.size == 299
    assert any("skipped 1 frame(s) with DLC [6]" in w and "0x100" in w for w in report.warnings)
    assert report.skipped_unmapped == {0x7FF: 1}
    assert any("identifiers not in the signal map: 0x7FF (1)" in w for w in report.warnings)

    bad_map = tmp_path / "map.yaml"
    bad_map.write_text("roll_rate: {message: RollRate, signal: RollRateX}\n")
    with pytest.raises(IngestError, match=r"map.yaml: message RollRate \(0x100\) has no signal "
                                          "'RollRateX'"):
        load_signal_map(bad_map, "rr3k")
    with pytest.raises(IngestError, match=r"x.log: no frames of any mapped message: "
                                          r"RateVehicle \(0x608\) for roll_rate"):
        decode(frames, load_signal_map(None, "oxts"))


def test_every_frame_of_the_wrong_length_is_an_error() -> None:
    col = FrameCollector("short.log")
    for i in range(20):
        col.add(T0 + i / 1000, 0x100, False, b"\x00\x01\x02\x03")
    with pytest.raises(IngestError, match=r"short.log: 0x100 RollRate.RollRate: every frame "
                                          r"has DLC \[4\], the DBC says 8"):
        decode(col.frames(), load_signal_map(None, "rr3k"))


def test_time_backwards_and_duplicates() -> None:
    messages = rr3k_messages(50)
    col = FrameCollector("back.log")
    for m in messages[:30] + messages[20:21] + messages[30:]:
        col.add(m.timestamp, m.arbitration_id, False, m.data)
    with pytest.raises(IngestError, match=r"back.log: 0x100 RollRate.RollRate: time goes "
                                          "backwards at frame 30"):
        decode(col.frames(), load_signal_map(None, "rr3k"))
    col = FrameCollector("dup.log")
    for m in messages[:30] + messages[29:]:
        col.add(m.timestamp, m.arbitration_id, False, m.data)
    channels, report = decode(col.frames(), load_signal_map(None, "rr3k"))
    assert channels["roll_rate"].t_s.size == 50
    assert any("dropped 1 duplicated frame(s)" in w for w in report.warnings)


def test_truncated_and_corrupt_logs(tmp_path: Path) -> None:
    blf = write_log(tmp_path / "t.blf", rr3k_messages(3000))
    cut = tmp_path / "cut.blf"
    cut.write_bytes(blf.read_bytes()[: blf.stat().st_size // 2])
    with pytest.raises(IngestError, match=r"cut.blf: truncated BLF: the header says \d+ bytes"):
        read_can_log(cut)
    junk = tmp_path / "junk.blf"
    junk.write_bytes(b"not a blf file at all" * 10)
    with pytest.raises(IngestError, match=r"junk.blf: not a BLF file"):
        read_can_log(junk)
    asc = tmp_path / "bad.asc"
    asc.write_text("date Mon Jan 1 00:00:00.000 am 2024\nbase hex  timestamps absolute\n"
                   "   0.000100 1  100  Rx   d 8 zz 00 00 00 00 00 00 00\n")
    with pytest.raises(IngestError, match=r"bad.asc: cannot read CAN log after frame 0"):
        read_can_log(asc)
    # candump: the bad line is named by number and quoted (every non-blank line is a frame)
    dump = tmp_path / "bad.log"
    dump.write_text("(0.000000) can0 123#0102\n\n(0.001000) can0 12G#00\n")
    with pytest.raises(IngestError, match=r"bad.log: cannot read CAN log after frame 1, line 3: "
                                          r"'\(0.001000\) can0 12G#00': ValueError"):
        read_can_log(dump)
    empty = tmp_path / "empty.log"
    empty.write_text("")
    with pytest.raises(IngestError, match=r"empty.log: no CAN data frames"):
        read_can_log(empty)


def test_a_rolling_counter_repeat_is_not_a_wrap_of_missing_frames() -> None:
    from ingest.can_decode import counter_gaps

    # 4-bit counter: 14, 15, 0 (wrap), 0 (repeat), 1, 4 (2 missing), 5
    counter = np.array([14, 15, 0, 0, 1, 4, 5], dtype=np.int64)
    gap, missing, repeated = counter_gaps(counter, 4)
    assert gap.tolist() == [False, False, False, False, False, True, False]
    assert (missing, repeated) == (2, 1)


def test_the_live_decoder_gives_the_vectorised_values_frame_by_frame() -> None:
    from ingest.can_decode import frame_decoder

    collector = FrameCollector("test")
    for m in rr3k_messages(400, fail_at=300):
        collector.add(m.timestamp, m.arbitration_id, m.is_extended_id, bytes(m.data))
    frames = collector.frames()
    rr3k = load_signal_map(None, "rr3k")
    channels, _ = decode(frames, rr3k)
    live = frame_decoder(rr3k.for_frame_id(int(frames.arbitration_id[0]))[0])
    got = [live(bytes(row[:n])) for row, n in zip(frames.data, frames.dlc, strict=True)]
    assert all(v is None for v in got[300:])  # the status reports the fault
    values = [v for v in got[:300] if v is not None]
    np.testing.assert_allclose(np.array([v for v, _ in values]),
                               channels["roll_rate"].values[:300], rtol=1e-12)
    assert not any(clipped for _, clipped in values)
    assert live(bytes(frames.data[0][:7])) is None  # a frame of the wrong length


def test_the_live_decoder_finds_the_clipped_frames_the_vectorised_decode_flags() -> None:
    # OxTS's AngRateX saturates at ±327.67 deg/s: frame by frame, the node's decoder says
    # which values are at the range limit exactly where the channel's CLIPPED flags are
    from ingest.can_decode import frame_decoder

    collector = FrameCollector("test")
    for m in oxts_messages(2000):
        collector.add(m.timestamp, m.arbitration_id, m.is_extended_id, bytes(m.data))
    frames = collector.frames()
    oxts = load_signal_map(None, "oxts")
    channel = decode(frames, oxts)[0]["roll_rate"]
    spec = next(s for s in oxts.for_frame_id(int(frames.arbitration_id[0]))
                if s.channel == "roll_rate")
    live = frame_decoder(spec)
    got = [live(bytes(row[:n])) for row, n in zip(frames.data, frames.dlc, strict=True)]
    assert all(v is not None for v in got)
    clipped = np.array([v is not None and v[1] for v in got])
    flagged = (channel.flags & SampleFlag.CLIPPED) != 0
    assert 0 < flagged.sum() < flagged.size
    np.testing.assert_array_equal(clipped, flagged)
    np.testing.assert_allclose([v[0] for v in got if v is not None], channel.values, rtol=1e-12)


@pytest.mark.parametrize(("name", "raws"), [
    ("A", [-32768, -1001, -1000, -999, 0, 999, 1000, 1001, 32767]),  # DBC range ±100 deg/s
    ("C", [0, 1, 30, 31]),  # unsigned, DBC range [0|31]: both ends are limits
    ("D", [0, 1, 1022, 1023]),  # unsigned, [0|0]: no range, raw 0 and 1023 its extremes
])
def test_the_live_decoder_judges_the_range_limit_as_the_channel_does(
        name: str, raws: list[int]) -> None:
    from cantools.database.can import Message, Signal

    from ingest.can_decode import at_range_limit, frame_decoder
    from ingest.signal_map import SignalSpec

    db = cantools.database.load_string(BIG_ENDIAN_DBC.replace("[-3276.8|3276.7]", "[-100|100]"),
                                       "dbc")
    assert isinstance(db, Database)
    msg = db.get_message_by_name("M")
    sig = msg.get_signal_by_name(name)
    assert isinstance(msg, Message) and isinstance(sig, Signal)
    live = frame_decoder(SignalSpec("roll_rate", msg, sig, unit="deg/s"))
    frames = [msg.encode({s.name: 0 for s in msg.signals} | {name: r * sig.scale + sig.offset},
                         scaling=True, strict=False) for r in raws]
    got = [live(f) for f in frames]
    assert all(g is not None for g in got)
    expected = at_range_limit(np.array(raws, dtype=np.int64), sig)
    assert [g[1] for g in got if g is not None] == expected.tolist()
    assert expected.any() and not expected.all()


SPEED_DBC = """VERSION ""
BS_:
BU_: X
BO_ 200 S: 4 X
 SG_ V : 0|16@1+ (0.01,0) [0|250] "km/h" X
 SG_ R : 16|16@1+ (0.01,-327.68) [0|0] "deg/s" X
"""


def test_a_magnitude_at_0_is_at_its_floor_and_an_offset_raw_0_at_its_limit() -> None:
    # an unsigned speed signal [0|250] km/h reads 0 at rest: the floor of a speed, which
    # cannot be below it, not a saturation; 250 is one. Read as a roll rate, which can be
    # below 0, the same range is a limit at both ends. An unsigned signal (no DBC range)
    # saturates at raw 0, the lowest it can encode (here −327.68 deg/s), as at its maximum
    from cantools.database.can import Message, Signal

    from ingest.can_decode import at_range_limit, frame_decoder
    from ingest.signal_map import SignalSpec

    db = cantools.database.load_string(SPEED_DBC, "dbc")
    assert isinstance(db, Database)
    msg = db.get_message_by_name("S")
    v, r = msg.get_signal_by_name("V"), msg.get_signal_by_name("R")
    assert isinstance(msg, Message) and isinstance(v, Signal) and isinstance(r, Signal)
    raws = np.array([0, 1, 12500, 25000, 65535], dtype=np.int64)
    assert at_range_limit(raws, v, magnitude=True).tolist() == [False, False, False, True,
                                                                  True]
    assert at_range_limit(raws, v).tolist() == [True, False, False, True, True]
    assert at_range_limit(raws, r).tolist() == [True, False, False, False, True]
    for channel, sig, expected in (("gps_speed", v, [False, False, False, True, True]),
                                   ("roll_rate", v, [True, False, False, True, True]),
                                   ("roll_rate", r, [True, False, False, False, True])):
        live = frame_decoder(SignalSpec(channel, msg, sig))
        frames = [msg.encode({"V": 0.0, "R": 0.0} | {sig.name: x * sig.scale + sig.offset},
                             scaling=True, strict=False) for x in raws.tolist()]
        got = [live(f) for f in frames]
        assert [g is not None and g[1] for g in got] == expected, (channel, sig.name)
