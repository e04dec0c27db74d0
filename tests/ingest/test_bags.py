"""ROS bags through rosbags: rosbag2 sqlite3 and MCAP, ROS 1; Imu, CAN frames, GPS."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import StoragePlugin

from ingest import ros_types as rt
from ingest.bag import read_bag
from ingest.bag_topics import BagTopics
from ingest.errors import IngestError
from ingest.record import SampleFlag
from ingest.signal_map import load_signal_map
from tests.ingest.helpers import T0, decoded_roll_rate, rr3k_messages, stamps_ns

N = 400


def _ns(t: float) -> int:
    return round(t * 1e9)


def _frame(t_ns: int, frame_id: int, data: bytes) -> Any:
    ts = rt.typestore().types
    return ts[rt.CAN_FRAME](header=rt.header(t_ns, "can0"), id=frame_id, is_rtr=False,
                            is_extended=False, is_error=False, dlc=len(data),
                            data=np.frombuffer(data.ljust(8, b"\0"), dtype=np.uint8).copy())


def _fix(t_ns: int, ok: bool) -> Any:
    ts = rt.typestore().types
    status = ts["sensor_msgs/msg/NavSatStatus"](status=0 if ok else -1, service=1)
    return ts[rt.NAVSATFIX](header=rt.header(t_ns, "gps"), status=status, latitude=48.1,
                            longitude=11.5, altitude=500.0,
                            position_covariance=np.zeros(9), position_covariance_type=0)


def _twist(t_ns: int, vx: float, vy: float) -> Any:
    ts = rt.typestore().types
    twist = ts["geometry_msgs/msg/Twist"](linear=rt.vector3(vx, vy), angular=rt.vector3(0.0))
    return ts[rt.TWIST_STAMPED](header=rt.header(t_ns, "gps"), twist=twist)


def write_bag2(path: Path, plugin: StoragePlugin, *, imu: bool = True, can: bool = False,
               gps: bool = True, second_imu: bool = False) -> np.ndarray[Any, Any]:
    """A rosbag2 with the requested topics; returns the Imu roll rates written."""
    store = rt.typestore()
    rates = np.sin(np.arange(N) / 50.0) * 5.0
    with Writer(path, version=9, storage_plugin=plugin) as w:
        conns = {}
        if imu:
            conns["imu"] = w.add_connection("/imu/data", rt.IMU, typestore=store)
        if second_imu:
            conns["imu2"] = w.add_connection("/imu/other", rt.IMU, typestore=store)
        if can:
            conns["can"] = w.add_connection("/from_can_bus", rt.CAN_FRAME, typestore=store)
        if gps:
            conns["fix"] = w.add_connection("/gps/fix", rt.NAVSATFIX, typestore=store)
            conns["vel"] = w.add_connection("/gps/vel", rt.TWIST_STAMPED, typestore=store)
        msgs = rr3k_messages(N)
        for i in range(N):
            t = _ns(T0 + i / 1000)
            if imu:
                w.write(conns["imu"], t, store.serialize_cdr(rt.imu(t, rates[i]), rt.IMU))
            if second_imu:
                w.write(conns["imu2"], t, store.serialize_cdr(rt.imu(t, 0.0), rt.IMU))
            if can:
                w.write(conns["can"], t, store.serialize_cdr(
                    _frame(t, msgs[i].arbitration_id, bytes(msgs[i].data)), rt.CAN_FRAME))
            if gps and i % 100 == 0:
                w.write(conns["fix"], t, store.serialize_cdr(_fix(t, i < 300), rt.NAVSATFIX))
                w.write(conns["vel"], t + 1, store.serialize_cdr(_twist(t + 1, 3.0, 4.0),
                                                                 rt.TWIST_STAMPED))
    return rates


@pytest.mark.parametrize("plugin", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_rosbag2_imu_and_gps_round_trip(tmp_path: Path, plugin: StoragePlugin) -> None:
    rates = write_bag2(tmp_path / "bag", plugin)
    part = read_bag(tmp_path / "bag")
    rr = part.channels["roll_rate"]
    assert rr.values.tolist() == rates.tolist()
    # the integer stamps exactly: seconds from the whole second before the first
    stamps = [_ns(T0 + i / 1000) for i in range(N)]
    assert part.clock_origin_ns == stamps[0] // 10**9 * 10**9
    assert stamps_ns(rr.t_s, part.clock_origin_ns) == stamps
    gps = part.channels["gps_speed"]
    assert gps.values.tolist() == [5.0] * 4  # horizontal speed of (3, 4)
    assert np.flatnonzero(gps.flags & SampleFlag.NO_FIX).tolist() == [3]


def test_bare_mcap_file_and_can_frames(tmp_path: Path) -> None:
    write_bag2(tmp_path / "bag", StoragePlugin.MCAP, imu=False, can=True, gps=False)
    mcap = tmp_path / "bag" / "bag.mcap"
    part = read_bag(mcap, signal_map=load_signal_map(None, "rr3k"))
    rr = part.channels["roll_rate"]
    assert rr.t_s.size == N
    expected = decoded_roll_rate("rr3k", "RollRate", rr3k_messages(N))
    np.testing.assert_allclose(np.degrees(rr.values), expected, rtol=1e-12, atol=1e-9)
    with pytest.raises(IngestError, match="holds CAN frames; give a DBC"):
        read_bag(mcap)


def test_ros1_bag(tmp_path: Path) -> None:
    store = rt.typestore()
    path = tmp_path / "x.bag"
    with Writer1(path) as w:
        conn = w.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=store)
        for i in range(50):
            t = _ns(T0 + i / 100)
            w.write(conn, t, store.serialize_ros1(rt.imu(t, 0.01 * i), rt.IMU))
    rr = read_bag(path).channels["roll_rate"]
    np.testing.assert_array_equal(rr.values, 0.01 * np.arange(50))


def test_ambiguous_missing_and_truncated(tmp_path: Path) -> None:
    write_bag2(tmp_path / "two", StoragePlugin.MCAP, second_imu=True, gps=False)
    with pytest.raises(IngestError, match=r"several sensor_msgs/msg/Imu topics \(/imu/data, "
                                          r"/imu/other\); choose one with --imu-topic"):
        read_bag(tmp_path / "two")
    part = read_bag(tmp_path / "two", BagTopics(imu="/imu/other"))
    assert part.channels["roll_rate"].values.max() == 0.0
    with pytest.raises(IngestError, match="no topic '/nope'"):
        read_bag(tmp_path / "two", BagTopics(imu="/nope"))
    mcap = tmp_path / "two" / "two.mcap"
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(IngestError, match=r"cut.mcap: the MCAP file ends early"):
        read_bag(cut)  # cut within its one chunk: tests/ingest/test_mcap_recover.py


def test_repeated_stamps_and_nan_rates(tmp_path: Path) -> None:
    store = rt.typestore()
    path = tmp_path / "rep"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/imu", rt.IMU, typestore=store)
        for i, t in enumerate([0, 1, 2, 2, 3]):
            t_ns = _ns(T0 + t / 1000)
            w.write(conn, t_ns + i, store.serialize_cdr(rt.imu(t_ns, 0.1), rt.IMU))
    # a repeated stamp keeps its first message and says so; the rest of the topic is read
    rep = read_bag(path)
    assert rep.channels["roll_rate"].t_s.size == 4
    assert any("/imu: 1 message(s) with a header stamp already seen" in w
               for w in rep.warnings)
    path = tmp_path / "nan"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/imu", rt.IMU, typestore=store)
        for i in range(30):
            t_ns = _ns(T0 + i / 1000)
            value = float("nan") if i == 7 else 0.1 * np.sin(i)
            w.write(conn, t_ns, store.serialize_cdr(rt.imu(t_ns, value), rt.IMU))
    part = read_bag(path)
    rr = part.channels["roll_rate"]
    assert np.flatnonzero(rr.flags & SampleFlag.NONFINITE).tolist() == [7]
    assert any("nonfinite" in w for w in part.warnings)


def test_imu_and_can_in_one_bag_need_a_choice(tmp_path: Path) -> None:
    rates = write_bag2(tmp_path / "both", StoragePlugin.SQLITE3, imu=True, can=True, gps=False)
    smap = load_signal_map(None, "rr3k")
    with pytest.raises(IngestError, match="roll rate both from Imu and from CAN frames; choose "
                                          "one with --roll-rate-topic"):
        read_bag(tmp_path / "both", signal_map=smap)
    from_can = read_bag(tmp_path / "both", BagTopics(roll_rate="/from_can_bus"), smap)
    expected = decoded_roll_rate("rr3k", "RollRate", rr3k_messages(N))
    np.testing.assert_allclose(np.degrees(from_can.channels["roll_rate"].values), expected,
                               rtol=1e-12, atol=1e-9)
    assert any("/imu/data not used" in w for w in from_can.warnings)
    from_imu = read_bag(tmp_path / "both", BagTopics(roll_rate="/imu/data"), smap)
    assert from_imu.channels["roll_rate"].values.tolist() == rates.tolist()
    with pytest.raises(IngestError, match="--roll-rate-topic '/gps' is not an Imu or CAN"):
        read_bag(tmp_path / "both", BagTopics(roll_rate="/gps"), smap)


def test_the_steps_of_reading_a_bag(tmp_path: Path) -> None:
    # topic choice, then the GPS join on its own: the last NavSatFix before each speed sample
    from ingest.bag import BagSamples, _Bag, gps_channel
    from ingest.bag_topics import choose_topics
    from ingest.can_frames import FrameCollector

    bags = Path(__file__).resolve().parents[2] / "bags"
    warnings: list[str] = []
    with _Bag(bags / "S3" / "bag", rt.typestore()) as reader:
        picked = choose_topics(reader.connections, BagTopics(roll_rate="/from_can_bus"),
                               load_signal_map(None, "rr3k"), bags / "S3" / "bag", warnings)
    assert {k: (c.topic if c else None) for k, c in picked.items()} == {
        "imu": None, "can": "/from_can_bus", "fix": "/gps/fix", "twist": "/gps/vel"}
    assert warnings == [f"{bags / 'S3' / 'bag'}: /imu/data not used: the roll rate comes from "
                        "/from_can_bus"]
    samples = BagSamples(([], []), ([0.0, 1.0, 2.0], [True, False, True]),
                         ([0.5, 1.5, 2.5, -1.0], [10.0, 11.0, 12.0, 9.0]),
                         FrameCollector("x"))
    gps = gps_channel(samples, picked, tmp_path, warnings)
    assert gps is not None
    assert gps.t_s.tolist() == [-1.0, 0.5, 1.5, 2.5]  # put in stamp order
    assert [bool(f & SampleFlag.NO_FIX) for f in gps.flags] == [True, False, True, False]


def test_imu_read_in_bulk_equals_deserialising_each(tmp_path: Path) -> None:
    # payloads of one size, byte order and frame id are read with strided views; a topic
    # whose frame ids differ in length is deserialised message by message: same values
    store = rt.typestore()
    rng = np.random.default_rng(5)
    rates = rng.normal(0, 3, 200)
    for frames, name in ((["imu_link"] * 200, "bulk"), (["a", "imu_link"] * 100, "mixed")):
        path = tmp_path / name
        with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            conn = w.add_connection("/imu", rt.IMU, typestore=store)
            for i, (frame, rate) in enumerate(zip(frames, rates, strict=True)):
                t_ns = _ns(T0 + i / 1000) if i != 50 else 0  # one unstamped: its log time
                log_ns = _ns(T0 + i / 1000)
                w.write(conn, log_ns, store.serialize_cdr(rt.imu(t_ns, float(rate), frame),
                                                          rt.IMU))
        part = read_bag(path)
        rr = part.channels["roll_rate"]
        assert rr.values.tolist() == rates.tolist(), name
        assert stamps_ns(rr.t_s, part.clock_origin_ns) == [_ns(T0 + i / 1000)
                                                           for i in range(200)], name


def test_a_folder_of_storage_files_without_metadata_says_what_it_is(tmp_path: Path) -> None:
    # a recording that was not closed (rosbag2 writes metadata.yaml then): its storage file
    # reads on its own; a folder of test records is named as such
    import shutil

    from ingest.errors import UnknownFormatError
    from ingest.readers import read_inputs

    write_bag2(tmp_path / "bag", StoragePlugin.MCAP)
    (tmp_path / "bag" / "metadata.yaml").unlink()
    with pytest.raises(UnknownFormatError, match=r"bag: a rosbag2 bag without its metadata."
                                                 r"yaml \(bag.mcap; a recording not closed\?\)"
                                                 r": give its storage file itself as the "
                                                 "input, or rebuild the metadata with 'ros2 "
                                                 "bag reindex'"):
        read_inputs([tmp_path / "bag"])
    assert read_bag(tmp_path / "bag" / "bag.mcap").channels["roll_rate"].values.size == N
    bags = Path(__file__).resolve().parents[2] / "bags"
    (tmp_path / "records").mkdir()
    for name in ("S1.mcap", "S2.mcap"):
        shutil.copy(bags / name, tmp_path / "records" / name)
    with pytest.raises(UnknownFormatError, match=r"records: a folder of test records \(S1.mcap, "
                                                 r"S2.mcap\): give one of them \('rollover "
                                                 r"batch' takes many\)"):
        read_inputs([tmp_path / "records"])
