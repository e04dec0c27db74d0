"""Bag topics read in bulk (`ingest.bag_bulk`): the layouts against rosbags' serialiser for
every type and frame-id length, and a whole bag read in bulk against the same bag read one
deserialised message at a time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import StoragePlugin

from ingest import bag as bag_module
from ingest import ros_types as rt
from ingest.bag import read_bag
from ingest.bag_bulk import BULK_TYPES, Layout, bulk_fields
from ingest.bag_topics import BagTopics, choose_topics
from ingest.signal_map import load_signal_map
from tests.ingest.helpers import T0, rr3k_messages


def _message(msgtype: str, rng: np.random.Generator, frame_id: str, t_ns: int) -> Any:
    ts = rt.typestore().types
    header = rt.header(t_ns, frame_id)

    def f(n: int) -> npt.NDArray[np.float64]:
        return rng.normal(size=n)

    if msgtype == rt.IMU:
        return ts[rt.IMU](header=header, orientation=ts["geometry_msgs/msg/Quaternion"](
            x=f(1)[0], y=f(1)[0], z=f(1)[0], w=f(1)[0]), orientation_covariance=f(9),
            angular_velocity=rt.vector3(*f(3)), angular_velocity_covariance=f(9),
            linear_acceleration=rt.vector3(*f(3)), linear_acceleration_covariance=f(9))
    if msgtype == rt.TWIST_STAMPED:
        twist = ts["geometry_msgs/msg/Twist"](linear=rt.vector3(*f(3)),
                                              angular=rt.vector3(*f(3)))
        return ts[rt.TWIST_STAMPED](header=header, twist=twist)
    if msgtype == rt.NAVSATFIX:
        status = ts["sensor_msgs/msg/NavSatStatus"](status=int(rng.integers(-1, 3)),
                                                    service=int(rng.integers(0, 16)))
        return ts[rt.NAVSATFIX](header=header, status=status, latitude=f(1)[0],
                                longitude=f(1)[0], altitude=f(1)[0],
                                position_covariance=f(9),
                                position_covariance_type=int(rng.integers(0, 4)))
    return ts[rt.CAN_FRAME](header=header, id=int(rng.integers(0, 2**29)),
                            is_rtr=bool(rng.random() < 0.2), is_extended=bool(rng.random() < 0.5),
                            is_error=bool(rng.random() < 0.2), dlc=int(rng.integers(0, 9)),
                            data=rng.integers(0, 256, 8).astype(np.uint8))


def _value(msg: Any, field: str) -> Any:
    for part in field.split("."):
        msg = getattr(msg, part)
    return msg


@pytest.mark.parametrize("msgtype", BULK_TYPES)
@pytest.mark.parametrize("frame_id", ["", "a", "gps", "base_link", "imu_link_12"])
def test_a_layout_reads_what_rosbags_wrote(msgtype: str, frame_id: str) -> None:
    store = rt.typestore()
    rng = np.random.default_rng(len(frame_id))
    stamps = [1_700_000_000_123_456_789 + 1_000_003 * i for i in range(50)]
    msgs = [_message(msgtype, rng, frame_id, t) for t in stamps]
    raws = [bytes(store.serialize_cdr(m, msgtype)) for m in msgs]
    layout = Layout.of(msgtype, frame_id)
    assert {len(r) for r in raws} == {layout.size}
    payloads = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), -1)
    got = bulk_fields(msgtype, payloads, np.zeros(len(raws), np.int64),
                      lambda raw: store.deserialize_cdr(raw, msgtype))
    assert got is not None
    t, fields = got
    assert t.dtype == np.int64 and t.tolist() == stamps
    for name, column in fields.items():
        want = np.array([np.asarray(_value(m, name)) for m in msgs])
        assert np.array_equal(column, want.reshape(column.shape)), name
    other = Layout.of(msgtype, frame_id + "x")  # another frame id: not this layout
    assert not other.matches(payloads)


def test_payloads_of_another_frame_id_or_byte_order_are_left_to_the_deserialiser() -> None:
    store = rt.typestore()
    raws = [bytes(store.serialize_cdr(rt.imu(10**18 + i, 0.5, "a" if i else "b"), rt.IMU))
            for i in range(3)]
    payloads = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(3, -1)
    read = lambda raw: store.deserialize_cdr(raw, rt.IMU)  # noqa: E731
    assert bulk_fields(rt.IMU, payloads, np.zeros(3, np.int64), read) is None
    same = np.frombuffer(b"".join(raws[1:]), dtype=np.uint8).reshape(2, -1)
    assert bulk_fields(rt.IMU, same, np.zeros(2, np.int64), read) is not None
    big = [bytes(store.serialize_cdr(rt.imu(10**18 + i, 0.5, "a"), rt.IMU, little_endian=False))
           for i in range(2)]
    big_endian = np.frombuffer(b"".join(big), dtype=np.uint8).reshape(2, -1)
    assert big_endian.shape == same.shape
    assert bulk_fields(rt.IMU, big_endian, np.zeros(2, np.int64), read) is None


def _bag(path: Path, plugin: StoragePlugin) -> None:
    """Every bulk type on its own topic: CAN frames of every length with error and remote
    frames among them, Imu with some zero stamps (the log time is used), GPS fixes lost."""
    store = rt.typestore()
    rng = np.random.default_rng(7)
    frames = rr3k_messages(600)
    with Writer(path, version=9, storage_plugin=plugin) as w:
        conns = {t: w.add_connection(f"/{t.split('/')[-1].lower()}", t, typestore=store)
                 for t in BULK_TYPES}
        for i in range(600):
            log = round((T0 + i / 1000) * 1e9)
            stamp = 0 if i % 97 == 0 else log - 5000
            w.write(conns[rt.IMU], log, store.serialize_cdr(rt.imu(stamp, rng.normal()), rt.IMU))
            frame = _message(rt.CAN_FRAME, rng, "can0", log)
            frame.id, frame.data = frames[i].arbitration_id, np.frombuffer(
                bytes(frames[i].data), dtype=np.uint8).copy()
            frame.is_extended = False
            frame.dlc = 8 if i % 5 else int(rng.integers(0, 9))
            w.write(conns[rt.CAN_FRAME], log, store.serialize_cdr(frame, rt.CAN_FRAME))
            if i % 10 == 0:
                fix = _message(rt.NAVSATFIX, rng, "gps", log)
                fix.status.status = 0 if i < 400 else -1
                w.write(conns[rt.NAVSATFIX], log, store.serialize_cdr(fix, rt.NAVSATFIX))
                w.write(conns[rt.TWIST_STAMPED], log + 1, store.serialize_cdr(
                    _message(rt.TWIST_STAMPED, rng, "gps", log + 1), rt.TWIST_STAMPED))


@pytest.mark.parametrize("roll_rate", ["/frame", "/imu"])
@pytest.mark.parametrize("plugin", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_a_bag_read_in_bulk_is_the_bag_read_message_by_message(
        tmp_path: Path, plugin: StoragePlugin, roll_rate: str,
        monkeypatch: pytest.MonkeyPatch) -> None:
    _bag(tmp_path / "bag", plugin)
    from ingest.bag_bulk import bulk_fields as real

    calls: list[str] = []

    def counted(msgtype: str, *args: Any) -> Any:
        calls.append(msgtype)
        return real(msgtype, *args)

    signals = load_signal_map(None, "rr3k")
    topics = BagTopics(roll_rate=roll_rate)
    monkeypatch.setattr(bag_module, "bulk_fields", counted)
    bulk = read_bag(tmp_path / "bag", topics, signal_map=signals)
    used = {t for t in BULK_TYPES if t != rt.IMU or roll_rate == "/imu"}
    assert sorted(calls) == sorted(used)  # every topic used went the bulk way
    monkeypatch.setattr(bag_module, "bulk_fields", lambda *args: None)
    each = read_bag(tmp_path / "bag", topics, signal_map=signals)
    assert bulk.channels.keys() == each.channels.keys() >= {"roll_rate", "gps_speed"}
    for name, ch in each.channels.items():
        got = bulk.channels[name]
        assert np.array_equal(got.t_s, ch.t_s) and np.array_equal(got.values, ch.values), name
        assert np.array_equal(got.flags, ch.flags) and got.source == ch.source, name
    assert bulk.warnings == each.warnings
    assert any("error" in w or "remote" in w for w in bulk.warnings)


@pytest.mark.parametrize("plugin", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_can_frames_read_in_bulk_are_the_frames_read_one_by_one(
        tmp_path: Path, plugin: StoragePlugin, monkeypatch: pytest.MonkeyPatch) -> None:
    _bag(tmp_path / "bag", plugin)
    signals = load_signal_map(None, "rr3k")

    def frames() -> Any:
        with bag_module._Bag(tmp_path / "bag", rt.typestore()) as reader:
            picked = choose_topics(reader.connections, BagTopics(roll_rate="/frame"),
                                   signals, tmp_path / "bag", [])
            return bag_module.read_samples(reader, picked, tmp_path / "bag").frames.frames()

    bulk = frames()
    monkeypatch.setattr(bag_module, "bulk_fields", lambda *args: None)
    each = frames()
    assert bulk.error_frames == each.error_frames > 0
    assert bulk.remote_frames == each.remote_frames > 0
    assert (bulk.dlc < 8).any()
    for name in ("t_s", "arbitration_id", "is_extended", "dlc", "data"):
        assert np.array_equal(getattr(bulk, name), getattr(each, name)), name
