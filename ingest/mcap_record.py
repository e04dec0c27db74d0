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

The flagged runs of each channel and the test's events are messages too, ``/rollover/flags``
and ``/rollover/events`` (`ingest.record_marks`), for other tools; `read_record` does not read
them. Test metadata, events, the sources and each channel's unit and stated error are JSON in
the bag's custom data (rosbag2 metadata, keys `RECORD_KEY` and `CHANNELS_KEY`). An attachment
(`COLUMNS_ATTACHMENT`, a zstd-compressed .npz that other tools ignore) holds the same channels
as arrays (stamps in ns, values) with each channel's per-sample flags as runs; `read_record`
reads it, and reads the messages (in bulk) where a file has none. Roll rate and angle are
written in REP 103 (roll positive right side down); inside a `TestRecord` they are positive in
the direction of the roll (``roll_direction``).
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Sequence
from dataclasses import asdict
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml
import zstandard
from mcap.exceptions import McapError
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader

from fit.model.vehicle import Vehicle
from fit.present.atomic import atomic_output
from ingest import ros_types as rt
from ingest.cdr_bulk import Template, stacked
from ingest.clock import seconds_from
from ingest.errors import IngestError, reading
from ingest.mcap_bulk import BulkMcapWriter, TopicMessages
from ingest.mcap_chunks import topic_block
from ingest.record import (
    CHANNEL_UNITS,
    Channel,
    FlagArray,
    RollInitiation,
    TestRecord,
    with_roll_sign,
)
from ingest.record_marks import marks
from ingest.rosbag2_metadata import rosbag2_metadata

RECORD_KEY = "rollover.record"
RECORD_LIBRARY = "rollover"
"""The MCAP header's library of a test record (a cut-off record is refused, not recovered)."""
CHANNELS_KEY = "rollover.channels"
FORMAT_VERSION = 2
COLUMNS_ATTACHMENT = "rollover/columns.npz.zst"
"""The attachment with the channels as arrays (`read_record` reads it; other tools ignore it)."""

CHANNEL_TOPICS = {
    "roll_rate": ("/roll_rate", rt.IMU),
    "roll_angle": ("/roll_angle", rt.VECTOR3_STAMPED),
    "distance": ("/distance", rt.POINT_STAMPED),
    "speed": ("/speed", rt.TWIST_STAMPED),
    "gps_speed": ("/gps/speed", rt.TWIST_STAMPED),
}


def _runs(flags: FlagArray) -> npt.NDArray[np.int64]:
    """Flags as runs, shape (K, 3): [first index, count, bits] of equal non-zero bits."""
    if flags.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    edges = np.flatnonzero(np.diff(flags.astype(np.int16), prepend=-1, append=-1))
    starts, ends = edges[:-1], edges[1:]
    keep = flags[starts] != 0
    return np.column_stack([starts[keep], (ends - starts)[keep],
                            flags[starts[keep]]]).astype(np.int64)


def _unruns(runs: npt.ArrayLike, n: int) -> FlagArray:
    """Flags of ``n`` samples from runs [first index, count, bits] (see `_runs`)."""
    flags = np.zeros(n, dtype=np.uint8)
    rows = np.asarray(runs, dtype=np.int64).reshape(-1, 3)
    if rows.size:
        if rows[:, 0].min() < 0 or (rows[:, 0] + rows[:, 1]).max() > n:
            raise IngestError(f"flag runs reach beyond the {n} samples")
        idx = np.repeat(np.arange(len(rows)), rows[:, 1])
        starts = np.repeat(rows[:, 0] - np.cumsum(rows[:, 1]) + rows[:, 1], rows[:, 1])
        flags[starts + np.arange(idx.size)] = rows[idx, 2]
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


@cache
def template(name: str) -> Template:
    """The CDR template of a channel's messages (see `CHANNEL_TOPICS`)."""
    store = rt.typestore()
    return Template.of(CHANNEL_TOPICS[name][1], lambda t_ns, v: _message(name, t_ns, v),
                       store.serialize_cdr)


def _columns(channels: dict[str, Channel], t_ns: dict[str, npt.NDArray[np.int64]]) -> bytes:
    """The columnar copy of the channels: an .npz (zstd-compressed) of each channel's stamps
    (int ns, as in the messages), values (REP 103, as in the messages) and flag runs."""
    arrays: dict[str, npt.NDArray[Any]] = {}
    for name, ch in channels.items():
        arrays[f"{name}.t_ns"] = t_ns[name]
        arrays[f"{name}.values"] = ch.values
        arrays[f"{name}.flag_runs"] = _runs(ch.flags)
    buf = io.BytesIO()
    np.savez(buf, allow_pickle=False, **arrays)
    return zstandard.compress(buf.getvalue())


def clock_offset_ns(record: TestRecord) -> int:
    """What is added to the record's times (as ns) to stamp its messages (ns ≥ 0): the
    record's clock origin, plus whole seconds where a channel would start before stamp 0."""
    channels = record.channels()
    t_min = min((float(ch.t_s[0]) for ch in channels.values()), default=0.0)
    first_ns = record.clock_origin_ns + round(t_min * 1e9)
    shift = 0 if first_ns >= 0 else -(first_ns // 1_000_000_000) * 1_000_000_000
    return record.clock_origin_ns + shift


def write_record(record: TestRecord, path: str | os.PathLike[str],
                 extra: Sequence[TopicMessages] = (), custom: dict[str, str] | None = None
                 ) -> None:
    """Write a test record as a rosbag2-profile MCAP file (zstd chunks), atomically: nothing
    is left half-written. ``extra``: more topics written with it (estimates); ``custom``: more
    rosbag2 custom data.

    The file holds what ``ros2 bag record`` would write for these topics (profile ``ros2``,
    ``ros2msg`` schemas, CDR messages, the ``rosbag2`` metadata record with the custom data),
    the messages built in bulk (`ingest.cdr_bulk`, `ingest.mcap_bulk`), and an attachment
    `COLUMNS_ATTACHMENT` with the same channels as arrays, which `read_record` reads.

    Raises:
        IngestError: the record has no channel, or the file cannot be written.
    """
    target = Path(path)
    channels = record.channels()
    if not channels:
        raise IngestError(f"{record.test_id}: the record has no channel to write")
    offset_ns = clock_offset_ns(record)
    signed = with_roll_sign(channels, record.roll_direction)
    stamps = {name: np.round(ch.t_s * 1e9).astype(np.int64) + offset_ns
              for name, ch in signed.items()}
    store = rt.typestore()
    topics: list[tuple[str, str, int]] = []
    try:
        with atomic_output(target) as tmp, tmp.open("wb") as fh:
            out = BulkMcapWriter(fh, profile="ros2", library=RECORD_LIBRARY)
            own = [TopicMessages(*CHANNEL_TOPICS[name], stamps[name],
                                 template(name).payloads(stamps[name], ch.values))
                   for name, ch in signed.items()]
            own += marks(record, signed, stamps, offset_ns, store)
            schemas: dict[str, int] = {}
            for part in [*own, *extra]:
                if part.msgtype not in schemas:
                    msgdef, _ = store.generate_msgdef(part.msgtype, ros_version=2)
                    schemas[part.msgtype] = out.register_schema(part.msgtype, "ros2msg",
                                                                msgdef.encode())
                chan = out.register_channel(part.topic, "cdr", schemas[part.msgtype],
                                            {"offered_qos_profiles": ""})
                if isinstance(part.payloads, np.ndarray):
                    out.add_messages(chan, part.log_ns, part.payloads)
                else:
                    out.add_message_list(chan, part.log_ns.tolist(), part.payloads)
                topics.append((part.topic, part.msgtype, int(part.log_ns.size)))
            channel_meta = {name: {"topic": CHANNEL_TOPICS[name][0], "unit": ch.unit,
                                   "source": ch.source, "samples": int(ch.t_s.size)}
                            | ({} if ch.error_sd is None else {"error_sd": ch.error_sd})
                            for name, ch in signed.items()}
            every = [part.log_ns for part in [*own, *extra] if part.log_ns.size]
            first = min(int(s.min()) for s in every)
            last = max(int(s.max()) for s in every)
            out.add_metadata("rosbag2", rosbag2_metadata(first, last, topics, {
                RECORD_KEY: json.dumps(_metadata(record, offset_ns)),
                CHANNELS_KEY: json.dumps(channel_meta), **(custom or {})}))
            out.add_attachment(COLUMNS_ATTACHMENT, "application/zstd", _columns(signed, stamps))
            out.finish()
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


Columns = dict[str, tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], FlagArray]]
"""Each channel's stamps (int ns, as in the messages), values (REP 103) and flags."""


def _read_columns(path: Path, chan_meta: dict[str, Any]) -> Columns | None:
    """The channels from the record's columnar attachment, or None if it has none. The
    attachment's lengths are checked against the file's own message counts (its summary), so a
    file whose messages were edited without it is read from its messages instead."""
    with path.open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        blob = next((a.data for a in reader.iter_attachments()
                     if a.name == COLUMNS_ATTACHMENT), None)
    if blob is None or summary is None or summary.statistics is None:
        return None
    counts = {summary.channels[cid].topic: n
              for cid, n in summary.statistics.channel_message_counts.items()}
    with np.load(io.BytesIO(zstandard.decompress(blob)), allow_pickle=False) as npz:
        arrays = {key: npz[key] for key in npz.files}
    out: Columns = {}
    for name, m in chan_meta.items():
        t_ns = arrays[f"{name}.t_ns"].astype(np.int64)
        if counts.get(m["topic"]) != t_ns.size:
            return None
        out[name] = (t_ns, arrays[f"{name}.values"].astype(np.float64),
                     _unruns(arrays[f"{name}.flag_runs"].tolist(), t_ns.size))
    return out


def _read_messages(path: Path, chan_meta: dict[str, Any]) -> Columns:
    """The channels from the record's messages. A topic whose payloads all have its template's
    size is decoded in bulk: read chunk by chunk (`ingest.mcap_chunks`) where the file allows,
    else through rosbags' raw iteration; any other is deserialised message by message. Flags
    from the channels' metadata."""
    blocks = {name: topic_block(path, m["topic"]) for name, m in chan_meta.items()}
    left = {m["topic"]: name for name, m in chan_meta.items()
            if (got := blocks[name]) is None or got[1].shape[1] != template(name).size}
    raws: dict[str, list[bytes]] = {name: [] for name in left.values()}
    if left:
        with Reader(path) as reader:  # rosbags' raw iteration: 2.5x mcap's iter_messages here
            conns = [c for c in reader.connections if c.topic in left]
            for conn, _, raw in reader.messages(connections=conns):
                raws[left[conn.topic]].append(raw)
    store = rt.typestore()
    out: Columns = {}
    for name in chan_meta:
        tmpl = template(name)
        got = blocks[name]
        block = got[1] if name not in raws and got is not None else stacked(raws[name])
        if block is not None and block.shape[1] == tmpl.size:
            t_ns, values = tmpl.fields(block)
        else:
            msgs = [store.deserialize_cdr(raw, CHANNEL_TOPICS[name][1]) for raw in raws[name]]
            t_ns = np.array([rt.stamp_ns(msg) for msg in msgs], dtype=np.int64)
            values = np.array([_value(name, msg) for msg in msgs], dtype=np.float64)
        out[name] = (t_ns, values, _unruns(chan_meta[name].get("flags", []), t_ns.size))
    return out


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
    with reading(Path(path), "a test record"):
        columns = _read_columns(Path(path), chan_meta)
        if columns is None:
            columns = _read_messages(Path(path), chan_meta)
    channels: dict[str, Channel] = {}
    for name, m in chan_meta.items():
        t_ns, values, flags = columns[name]
        if t_ns.size != m["samples"]:
            raise IngestError(f"{path}: topic {m['topic']} has {t_ns.size} messages, the record "
                              f"says {m['samples']} (truncated?)")
        error_sd = m.get("error_sd")
        if error_sd is not None and (isinstance(error_sd, bool)
                                     or not isinstance(error_sd, (int, float))):
            raise IngestError(f"{path}: damaged record metadata: the error of {name} is "
                              f"{error_sd!r}, not a number")
        channels[name] = Channel(t_s=seconds_from(t_ns, offset_ns), values=values,
                                 unit=m.get("unit", CHANNEL_UNITS[name]), source=m["source"],
                                 flags=flags, error_sd=error_sd)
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
        clock_origin_ns=offset_ns,
    )
    return record.with_channels(with_roll_sign(channels, direction))
