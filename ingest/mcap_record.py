"""A test record on disk: a rosbag2 MCAP file that Foxglove, rosbags and ``ros2 bag`` open.

Channels are standard messages, stamped with their sample times:

=============  ==============  ===================================  ==========================
channel        topic           type                                 field (SI, REP 103)
=============  ==============  ===================================  ==========================
roll_rate      /roll_rate      sensor_msgs/msg/Imu                  angular_velocity.x, rad/s
roll_angle     /roll_angle     geometry_msgs/msg/Vector3Stamped     vector.x, rad (total)
distance       /distance       geometry_msgs/msg/PointStamped       point.x, m from trip point
speed          /speed          geometry_msgs/msg/TwistStamped       twist.linear.x, m/s
gps_speed      /gps/speed      geometry_msgs/msg/TwistStamped       twist.linear.x, m/s
=============  ==============  ===================================  ==========================

Everything else (test metadata, events, the sources, each channel's unit and per-sample flags
as runs) is JSON in the bag's custom data (rosbag2 metadata, keys `RECORD_KEY` and
`CHANNELS_KEY`). Roll rate and angle are written in REP 103 (roll positive right side down);
inside a `TestRecord` they are positive in the direction of the roll (``roll_direction``).
"""

from __future__ import annotations

import itertools
import json
import os
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.interfaces import Connection
from rosbags.rosbag2 import Reader, ReaderError

from fit.model.vehicle import Vehicle
from fit.present.atomic import atomic_output
from ingest import ros_types as rt
from ingest.errors import IngestError
from ingest.record import (
    CHANNEL_UNITS,
    Channel,
    FlagArray,
    RollInitiation,
    TestRecord,
    with_roll_sign,
)

RECORD_KEY = "rollover.record"
CHANNELS_KEY = "rollover.channels"
FORMAT_VERSION = 1

CHANNEL_TOPICS = {
    "roll_rate": ("/roll_rate", rt.IMU),
    "roll_angle": ("/roll_angle", rt.VECTOR3_STAMPED),
    "distance": ("/distance", rt.POINT_STAMPED),
    "speed": ("/speed", rt.TWIST_STAMPED),
    "gps_speed": ("/gps/speed", rt.TWIST_STAMPED),
}


def _runs(flags: FlagArray) -> list[list[int]]:
    """Flags as runs [first index, count, bits] of equal non-zero bits."""
    if flags.size == 0:
        return []
    edges = np.flatnonzero(np.diff(flags.astype(np.int16), prepend=-1, append=-1))
    return [[int(a), int(b - a), int(flags[a])] for a, b in itertools.pairwise(edges) if flags[a]]


def _unruns(runs: list[list[int]], n: int) -> FlagArray:
    flags = np.zeros(n, dtype=np.uint8)
    for start, count, bits in runs:
        flags[start:start + count] = bits
    return flags


def _message(channel: str, t_ns: int, value: float) -> Any:
    ts = rt.typestore().types
    if channel == "roll_rate":
        return rt.imu(t_ns, value)
    head = rt.header(t_ns, "base_link")
    if channel == "roll_angle":
        return ts[rt.VECTOR3_STAMPED](header=head, vector=rt.vector3(value))
    if channel == "distance":
        point = ts["geometry_msgs/msg/Point"](x=float(value), y=0.0, z=0.0)
        return ts[rt.POINT_STAMPED](header=head, point=point)
    twist = ts["geometry_msgs/msg/Twist"](linear=rt.vector3(value), angular=rt.vector3(0.0))
    return ts[rt.TWIST_STAMPED](header=head, twist=twist)


def _value(channel: str, msg: Any) -> float:
    if channel == "roll_rate":
        return float(msg.angular_velocity.x)
    if channel == "roll_angle":
        return float(msg.vector.x)
    if channel == "distance":
        return float(msg.point.x)
    return float(msg.twist.linear.x)


def _metadata(record: TestRecord, offset_ns: int) -> dict[str, Any]:
    return {
        "format_version": FORMAT_VERSION,
        "test_id": record.test_id,
        "vehicle": asdict(record.vehicle) if record.vehicle else None,
        "surface": record.surface,
        "source": record.source,
        "synthetic": record.synthetic,
        "provenance": dict(record.provenance),
        "roll_initiation": asdict(record.roll_initiation) if record.roll_initiation else None,
        "first_contact_s": record.first_contact_s,
        "rest_distance_m": record.rest_distance_m,
        "total_roll_rad": record.total_roll_rad,
        "roll_direction": record.roll_direction,
        "warnings": list(record.warnings),
        "clock_offset_ns": offset_ns,
    }


class Ros2McapWriter:
    """ROS 2 messages into an MCAP file as ``ros2 bag record`` writes them (profile ``ros2``,
    ``ros2msg`` schemas, CDR, zstd chunks), with the rosbag2 metadata record. Use inside
    `fit.present.atomic.atomic_output` so that nothing is left half-written."""

    def __init__(self, fh: Any) -> None:
        self.store = rt.typestore()
        self.writer = McapWriter(fh, compression=CompressionType.ZSTD)
        self.writer.start(profile="ros2", library="rollover")
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, tuple[int, str]] = {}
        self.counts: dict[str, int] = {}
        self.first, self.last = 2**63 - 1, 0

    def topic(self, topic: str, msgtype: str) -> None:
        """Register a topic of a message type the typestore knows."""
        if msgtype not in self.schemas:
            msgdef, _ = self.store.generate_msgdef(msgtype, ros_version=2)
            self.schemas[msgtype] = self.writer.register_schema(msgtype, "ros2msg",
                                                                msgdef.encode())
        chan = self.writer.register_channel(topic, "cdr", self.schemas[msgtype],
                                            {"offered_qos_profiles": ""})
        self.channels[topic] = (chan, msgtype)
        self.counts[topic] = 0

    def write(self, topic: str, t_ns: int, msg: Any) -> None:
        """One message, logged at ``t_ns``."""
        chan, msgtype = self.channels[topic]
        self.writer.add_message(chan, t_ns, bytes(self.store.serialize_cdr(msg, msgtype)), t_ns,
                                sequence=self.counts[topic])
        self.counts[topic] += 1
        self.first, self.last = min(self.first, t_ns), max(self.last, t_ns)

    def finish(self, custom: dict[str, str]) -> None:
        """Write the rosbag2 metadata (with ``custom`` data) and close the file."""
        info = {
            "version": 9, "storage_identifier": "mcap",
            "duration": {"nanoseconds": max(self.last - self.first, 0)},
            "starting_time": {"nanoseconds_since_epoch": min(self.first, self.last)},
            "message_count": sum(self.counts.values()),
            "topics_with_message_count": [
                {"topic_metadata": {"name": topic, "type": msgtype,
                                    "serialization_format": "cdr", "offered_qos_profiles": []},
                 "message_count": self.counts[topic]}
                for topic, (_, msgtype) in self.channels.items()],
            "compression_format": "", "compression_mode": "", "custom_data": custom,
            "ros_distro": "kilted",
        }
        self.writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(
            info, sort_keys=False)})
        self.writer.finish()  # type: ignore[no-untyped-call]


def write_record(record: TestRecord, path: str | os.PathLike[str]) -> None:
    """Write a test record as a rosbag2-profile MCAP file (zstd chunks), atomically: nothing
    is left half-written.

    The file holds what ``ros2 bag record`` would write for these topics (profile ``ros2``,
    ``ros2msg`` schemas, CDR messages, the ``rosbag2`` metadata record with the custom data).

    Raises:
        IngestError: the record has no channel, or the file cannot be written.
    """
    target = Path(path)
    channels = record.channels()
    if not channels:
        raise IngestError(f"{record.test_id}: the record has no channel to write")
    t_min = min(float(ch.t_s[0]) for ch in channels.values())
    offset_ns = 0 if t_min >= 0 else int(np.ceil(-t_min)) * 1_000_000_000
    channel_meta = {}
    try:
        with atomic_output(target) as tmp, tmp.open("wb") as fh:
            out = Ros2McapWriter(fh)
            for name, ch in with_roll_sign(channels, record.roll_direction).items():
                topic, msgtype = CHANNEL_TOPICS[name]
                out.topic(topic, msgtype)
                t_ns = np.round(ch.t_s * 1e9).astype(np.int64) + offset_ns
                for t, v in zip(t_ns.tolist(), ch.values.tolist(), strict=True):
                    out.write(topic, t, _message(name, t, v))
                channel_meta[name] = {"topic": topic, "unit": ch.unit, "source": ch.source,
                                      "samples": int(ch.t_s.size), "flags": _runs(ch.flags)}
            out.finish({RECORD_KEY: json.dumps(_metadata(record, offset_ns)),
                        CHANNELS_KEY: json.dumps(channel_meta)})
    except (OSError, McapError) as exc:
        raise IngestError(f"{target}: cannot write the record: {exc}") from None


def custom_data(path: str | os.PathLike[str]) -> dict[str, str]:
    """The rosbag2 custom data embedded in an MCAP file ({} if it has none).

    Raises:
        IngestError: not a readable MCAP file (truncated, corrupt).
    """
    try:
        with Path(path).open("rb") as fh:
            reader = make_reader(fh)
            for meta in reader.iter_metadata():
                if meta.name == "rosbag2" and "serialized_metadata" in meta.metadata:
                    info = yaml.safe_load(meta.metadata["serialized_metadata"]) or {}
                    return dict(info.get("custom_data") or {})
    except (McapError, OSError, ValueError, EOFError, yaml.YAMLError) as exc:
        raise IngestError(f"{path}: not a readable MCAP file: {type(exc).__name__}: "
                          f"{exc}") from None
    return {}


def is_record(path: str | os.PathLike[str]) -> bool:
    """True for an MCAP file written by `write_record`."""
    try:
        return RECORD_KEY in custom_data(path)
    except IngestError:
        return False


def read_record(path: str | os.PathLike[str]) -> TestRecord:
    """Read a test record written by `write_record`.

    Raises:
        IngestError: not a record, or a truncated or corrupt file (names the file and topic).
    """
    data = custom_data(path)
    if RECORD_KEY not in data:
        raise IngestError(f"{path}: an MCAP file, but not a rollover test record (no "
                          f"{RECORD_KEY!r} in its custom data)")
    try:
        meta = json.loads(data[RECORD_KEY])
        chan_meta = json.loads(data[CHANNELS_KEY])
    except (KeyError, json.JSONDecodeError) as exc:
        raise IngestError(f"{path}: damaged record metadata: {exc}") from None
    offset_ns = int(meta.get("clock_offset_ns", 0))
    direction = int(meta.get("roll_direction", 1))
    store = rt.typestore()
    samples: dict[str, tuple[list[float], list[float]]] = {name: ([], []) for name in chan_meta}
    topic_to_name = {m["topic"]: name for name, m in chan_meta.items()}
    try:
        with Reader(Path(path)) as reader:
            conns: list[Connection] = [c for c in reader.connections
                                       if c.topic in topic_to_name]
            for conn, _, raw in reader.messages(connections=conns):
                name = topic_to_name[conn.topic]
                msg = store.deserialize_cdr(raw, conn.msgtype)
                samples[name][0].append((rt.stamp_ns(msg) - offset_ns) / 1e9)
                samples[name][1].append(_value(name, msg))
    except (ReaderError, OSError, ValueError, IndexError, AssertionError) as exc:
        raise IngestError(f"{path}: cannot read the record's messages: "
                          f"{type(exc).__name__}: {exc}") from None
    channels: dict[str, Channel] = {}
    for name, m in chan_meta.items():
        t, v = samples[name]
        if len(t) != m["samples"]:
            raise IngestError(f"{path}: topic {m['topic']} has {len(t)} messages, the record "
                              f"says {m['samples']} (truncated?)")
        channels[name] = Channel(t_s=np.array(t), values=np.array(v),
                                 unit=m.get("unit", CHANNEL_UNITS[name]), source=m["source"],
                                 flags=_unruns(m["flags"], len(t)))
    veh = meta.get("vehicle")
    ri = meta.get("roll_initiation")
    record = TestRecord(
        test_id=meta["test_id"],
        vehicle=Vehicle(**veh) if veh else None,
        surface=meta.get("surface"),
        source=meta.get("source", ""),
        synthetic=bool(meta.get("synthetic", False)),
        provenance=meta.get("provenance", {}),
        roll_initiation=RollInitiation(**ri) if ri else None,
        first_contact_s=meta.get("first_contact_s"),
        rest_distance_m=meta.get("rest_distance_m"),
        total_roll_rad=meta.get("total_roll_rad"),
        roll_direction=direction,
        warnings=tuple(meta.get("warnings", [])),
    )
    return record.with_channels(with_roll_sign(channels, direction))
