"""ROS bags (rosbag2 MCAP or sqlite3 through rosbags' rosbag2 reader, ROS 1 through its
AnyReader).

Roll rate from ``sensor_msgs/msg/Imu`` (``angular_velocity.x``, REP 103) or from CAN frames
recorded as ``can_msgs/msg/Frame`` (ros2_socketcan layout) decoded with the DBC; GPS from
``sensor_msgs/msg/NavSatFix`` (its fix status) and ``geometry_msgs/msg/TwistStamped``
(horizontal speed). Topics are found by message type; where a bag has several topics of one
type, name the one to read (`ingest.bag_topics.BagTopics`). Topics of other types are not
parsed (a bag may hold service events or messages whose definitions this typestore lacks).
Times are the header stamps (the log time where a stamp is zero).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Connection
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.typesys.store import Typestore

from ingest import ros_types as rt
from ingest.bag_bulk import bulk_fields
from ingest.bag_topics import BagTopics, check_format, choose_topics
from ingest.can_decode import decode
from ingest.can_frames import FrameCollector
from ingest.cdr_bulk import stacked
from ingest.clock import seconds_from, whole_second_ns
from ingest.errors import CorruptInputError, IngestError, UnknownFormatError
from ingest.mcap_chunks import topic_block
from ingest.mcap_record import RECORD_LIBRARY, is_record
from ingest.mcap_recover import cut_off, recover
from ingest.part import Part
from ingest.quality import QualityOptions, assess, describe
from ingest.record import Channel, SampleFlag
from ingest.signal_map import SignalMap

BAG_SUFFIXES = (".mcap", ".db3", ".bag")


def _stamp_ns(msg: Any, log_ns: int) -> int:
    """A message's time: its header stamp, the log time where that is 0; integer ns."""
    ns = rt.stamp_ns(msg)
    return ns if ns else log_ns


class _Bag:
    """A bag open for reading: rosbag2 through its own reader (no message definition is
    parsed until a message of it is deserialized), ROS 1 through AnyReader."""

    def __init__(self, path: Path, store: Typestore) -> None:
        self.store = store
        self.ros1 = path.suffix.lower() == ".bag"
        self.reader: Any = (AnyReader([path], default_typestore=store) if self.ros1
                            else Rosbag2Reader(path))

    def __enter__(self) -> _Bag:
        self.reader.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.reader.close()

    @property
    def connections(self) -> list[Connection]:
        return list(self.reader.connections)

    def messages(self, connections: list[Connection]) -> Any:
        return self.reader.messages(connections=connections)

    def deserialize(self, raw: bytes, conn: Connection) -> Any:
        if self.ros1:
            return self.reader.deserialize(raw, conn.msgtype)
        return self.store.deserialize_cdr(raw, conn.msgtype)


@dataclass
class BagSamples:
    """The samples read off the chosen topics (times in s from ``origin_ns``: header stamps,
    else log times)."""

    imu: tuple[list[float], list[float]]
    fixes: tuple[list[float], list[bool]]
    twist: tuple[list[float], list[float]]
    frames: FrameCollector
    origin_ns: int | None = None
    """The whole second at or before the first stamp read (`ingest.clock`)."""

    def _origin(self, first_ns: int) -> int:
        if self.origin_ns is None:
            self.origin_ns = whole_second_ns(first_ns)
        return self.origin_ns

    def seconds(self, stamps_ns: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """Stamps (integer ns) as seconds from the origin (set by the first stamps)."""
        if not stamps_ns.size:
            return seconds_from(stamps_ns, self.origin_ns or 0)
        return seconds_from(stamps_ns, self._origin(int(stamps_ns.min())))

    def second(self, stamp_ns: int) -> float:
        """One stamp (integer ns) as seconds from the origin, as `seconds` gives it."""
        return (stamp_ns - self._origin(stamp_ns)) / 1e9


def read_samples(reader: _Bag, picked: dict[str, Connection | None], path: Path
                 ) -> BagSamples:
    """Read the chosen topics' messages (only theirs: no other definition is parsed): in bulk
    where their layout allows (`ingest.bag_bulk`: an MCAP bag's topic chunk by chunk, or a
    sqlite bag's messages gathered), else each deserialised.

    Raises:
        CorruptInputError: a message or the bag that cannot be read, named with where.
    """
    out = BagSamples(([], []), ([], []), ([], []), FrameCollector(str(path)))
    chosen = [c for c in picked.values() if c is not None]
    if not reader.ros1:
        check_format(path, chosen)
    by_id = {(c.id, c.topic): k for k, c in picked.items() if c is not None}
    read, where = 0, ""
    gathered: dict[str, tuple[list[bytes], list[int]]] = {}
    try:
        for kind, conn in picked.items():  # an MCAP bag's topics, chunk by chunk
            if conn is None or reader.ros1:
                continue
            where = f"the topic {conn.topic}"
            block = _topic_block(path, conn)
            if block is not None and _bulk(out, kind, conn, block[1], block[0], reader):
                chosen = [c for c in chosen if c is not conn]
        for conn, log_ns, raw in (reader.messages(chosen) if chosen else ()):
            read += 1
            kind = by_id[(conn.id, conn.topic)]
            if not reader.ros1:  # gathered, to be read in bulk below
                raws, logs = gathered.setdefault(kind, ([], []))
                raws.append(raw)
                logs.append(log_ns)
                continue
            where = f"message {read} ({conn.topic})"
            _add(out, kind, reader.deserialize(raw, conn), log_ns)
        for kind, (raws, logs) in gathered.items():
            conn = picked[kind]
            assert conn is not None
            where = f"a message of {conn.topic}"
            rows = stacked(raws)
            if rows is None or not _bulk(out, kind, conn, rows,
                                         np.asarray(logs, dtype=np.int64), reader):
                for raw, log_ns in zip(raws, logs, strict=True):
                    _add(out, kind, reader.deserialize(raw, conn), log_ns)
    except IngestError:
        raise
    except MemoryError:
        raise CorruptInputError(f"{path}: cannot read the bag{f' at {where}' if where else ''}"
                                ": a length in it is corrupt (it asks for more memory than "
                                "there is)") from None
    except Exception as exc:  # rosbags, zstd, apsw, CDR: the bag is corrupt there
        at = f" at {where}" if where else ""
        raise CorruptInputError(f"{path}: cannot read the bag{at}: {type(exc).__name__}: "
                                f"{' '.join(str(exc).split())[:200]}") from None
    return out


def _add(out: BagSamples, kind: str, msg: Any, log_ns: int) -> None:
    """One deserialised message into the samples."""
    t = out.second(_stamp_ns(msg, log_ns))
    if kind == "imu":
        out.imu[0].append(t)
        out.imu[1].append(float(msg.angular_velocity.x))
    elif kind == "can":
        n = min(int(msg.dlc), 8)
        out.frames.add(t, int(msg.id), bool(msg.is_extended),
                       bytes(np.asarray(msg.data, dtype=np.uint8)[:n]),
                       is_error=bool(msg.is_error), is_remote=bool(msg.is_rtr))
    elif kind == "fix":
        out.fixes[0].append(t)
        out.fixes[1].append(int(msg.status.status) >= 0)
    else:
        out.twist[0].append(t)
        out.twist[1].append(float(np.hypot(msg.twist.linear.x, msg.twist.linear.y)))


def _bulk(out: BagSamples, kind: str, conn: Connection, payloads: npt.NDArray[np.uint8],
          log_ns: npt.NDArray[np.int64], reader: _Bag) -> bool:
    """A topic's payloads into the samples in bulk, as `_add` would put each; False (nothing
    added) where their layout does not allow it."""
    got = bulk_fields(conn.msgtype, payloads, log_ns, lambda raw: reader.deserialize(raw, conn))
    if got is None:
        return False
    t = out.seconds(got[0])
    f = got[1]
    if kind == "imu":
        out.imu = (t.tolist(), f["angular_velocity.x"].astype(np.float64).tolist())
    elif kind == "can":
        dlc = np.minimum(f["dlc"], 8)
        data = np.where(np.arange(8) < dlc[:, None], f["data"], 0).astype(np.uint8)
        out.frames.add_block(t, f["id"], f["is_extended"] != 0, dlc, data,
                             is_error=f["is_error"] != 0, is_remote=f["is_rtr"] != 0)
    elif kind == "fix":
        out.fixes = (t.tolist(), (f["status.status"] >= 0).tolist())
    else:
        speed = np.hypot(f["twist.linear.x"], f["twist.linear.y"])
        out.twist = (t.tolist(), speed.astype(np.float64).tolist())
    return True


def _mcap_files(path: Path) -> list[Path]:
    """The MCAP storage files of a rosbag2 bag (a folder or a bare .mcap), else []."""
    if path.is_file():
        return [path] if path.suffix.lower() == ".mcap" else []
    return sorted(path.glob("*.mcap"))


def _topic_block(path: Path, conn: Connection
                 ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.uint8]] | None:
    """A topic's log times and payloads, read chunk by chunk from the bag's MCAP files
    (`ingest.mcap_chunks`); None where that cannot be done."""
    files = _mcap_files(path)
    parts = [topic_block(f, conn.topic) for f in files]
    if not parts or any(part is None for part in parts):
        return None
    blocks = [part for part in parts if part is not None]
    if len({b[1].shape[1] for b in blocks}) != 1:
        return None
    log_ns = np.concatenate([b[0] for b in blocks])
    payloads = np.concatenate([b[1] for b in blocks])
    if log_ns.size != conn.msgcount or log_ns.size == 0:
        return None
    return log_ns, payloads


def imu_channel(samples: BagSamples, conn: Connection | None, path: Path,
                options: QualityOptions, warnings: list[str]) -> Channel | None:
    """The roll rate of the Imu topic (REP 103 x), in stamp order, flagged."""
    if not samples.imu[0]:
        return None
    topic = conn.topic if conn else ""
    t, v = _sorted(samples.imu, f"{path}: {topic}", warnings)
    flags = assess(t, v, is_rate=True, options=options)
    source = f"{path}: {topic} (sensor_msgs/msg/Imu angular_velocity.x)"
    warnings += describe(source, t, flags & ~np.uint8(SampleFlag.DROPOUT))
    return Channel(t_s=t, values=v, unit="rad/s", source=source, flags=flags)


def gps_channel(samples: BagSamples, picked: dict[str, Connection | None], path: Path,
                warnings: list[str]) -> Channel | None:
    """The GPS speed (TwistStamped, horizontal), each sample flagged NO_FIX where the last
    NavSatFix before it reports none.

    Raises:
        IngestError: every speed sample without a fix.
    """
    if not samples.twist[0]:
        return None
    topic = picked["twist"].topic if picked["twist"] else ""
    t, v = _sorted(samples.twist, f"{path}: {topic}", warnings)
    flags = np.zeros(t.size, np.uint8)
    if samples.fixes[0]:
        ft, ok = np.array(samples.fixes[0]), np.array(samples.fixes[1])
        order = np.argsort(ft, kind="stable")
        ft, ok = ft[order], ok[order]
        last = np.searchsorted(ft, t, side="right") - 1
        no_fix = (last < 0) | ~ok[np.clip(last, 0, None)]
        flags[no_fix] |= np.uint8(SampleFlag.NO_FIX)
        if no_fix.all():
            raise IngestError(f"{path}: no GPS fix: every NavSatFix on "
                              f"{picked['fix'].topic if picked['fix'] else ''} before a speed "
                              "sample reports STATUS_NO_FIX")
        if no_fix.any():
            warnings.append(f"{path}: {int(no_fix.sum())} GPS speed sample(s) without a fix")
    return Channel(t_s=t, values=v, unit="m/s", flags=flags,
                   source=f"{path}: {topic} (TwistStamped, horizontal)")


def unclosed_bag(folder: Path) -> UnknownFormatError | None:
    """The error for a folder of rosbag2 storage files without the metadata.yaml that rosbag2
    writes when a recording is closed (None where it holds none)."""
    storage = sorted(p.name for p in folder.iterdir() if p.suffix.lower() in (".mcap", ".db3"))
    if not storage:
        return None
    if all(is_record(folder / name) for name in storage):
        return UnknownFormatError(
            f"{folder}: a folder of test records ({', '.join(storage[:3])}"
            f"{', ...' if len(storage) > 3 else ''}): give one of them ('rollover batch' "
            "takes many)")
    return UnknownFormatError(
        f"{folder}: a rosbag2 bag without its metadata.yaml ({', '.join(storage[:3])}"
        f"{', ...' if len(storage) > 3 else ''}; a recording not closed?): give its storage "
        "file itself as the input, or rebuild the metadata with 'ros2 bag reindex'")


def read_bag(path: str | Path, topics: BagTopics = BagTopics(),
             signal_map: SignalMap | None = None,
             options: QualityOptions = QualityOptions()) -> Part:
    """Read roll rate and GPS channels from a ROS bag: choose the topics, read their samples,
    make the channels (Imu roll rate, CAN frames decoded, GPS speed with its fix). A bare
    MCAP file cut off while it was written is read up to the cut (`ingest.mcap_recover`),
    with a warning that says how much was kept.

    Raises:
        IngestError: unreadable bag (or a cut-off one with no whole message), ambiguous or
            missing topics, CAN frames without a DBC, roll rate from both an Imu and CAN
            frames with no choice made.
    """
    path = Path(path)
    if path.is_file() and path.suffix.lower() == ".mcap" and cut_off(path):
        return _read_cut_off(path, topics, signal_map, options)
    return _read_bag(path, topics, signal_map, options)


def _read_cut_off(path: Path, topics: BagTopics, signal_map: SignalMap | None,
                  options: QualityOptions) -> Part:
    """`read_bag` of a cut-off MCAP file: its whole records copied into a temporary file
    and read from there; every message and source names ``path``."""
    with tempfile.TemporaryDirectory(prefix="rollover-recovered-") as tmp:
        copy = Path(tmp) / path.name
        kept = recover(path, copy)
        if kept.library == RECORD_LIBRARY:  # written whole or not at all: a broken copy
            raise CorruptInputError(f"{path}: a test record cut off after {kept.read_bytes} "
                                    f"of its bytes (its metadata is at the end): copy it "
                                    "again, or write it again with 'rollover ingest'")
        try:
            part = _read_bag(copy, topics, signal_map, options)
        except IngestError as exc:
            raise type(exc)(str(exc).replace(str(copy), str(path))) from None

    def named(text: str) -> str:
        return text.replace(str(copy), str(path))

    lost = (f"{path}: the MCAP file ends early (cut off while it was written?): read "
            f"{kept.messages} whole messages in its first {kept.read_bytes} of "
            f"{kept.size_bytes} bytes; what was recorded after them is lost")
    return replace(part, source=named(part.source),
                   channels={k: replace(c, source=named(c.source))
                             for k, c in part.channels.items()},
                   warnings=(lost, *map(named, part.warnings)))


def _read_bag(path: Path, topics: BagTopics, signal_map: SignalMap | None,
              options: QualityOptions) -> Part:
    """`read_bag` of a bag that is whole (or refused as corrupt)."""
    warnings: list[str] = []
    try:
        bag = _Bag(path, rt.typestore())
        with bag as reader:
            picked = choose_topics(reader.connections, topics, signal_map, path, warnings)
            samples = read_samples(reader, picked, path)
    except IngestError:
        raise
    except Exception as exc:  # opening: rosbags, apsw, yaml
        raise CorruptInputError(f"{path}: cannot read the bag: {type(exc).__name__}: "
                                f"{' '.join(str(exc).split())[:200]}") from None
    channels: dict[str, Channel] = {}
    if (rate := imu_channel(samples, picked["imu"], path, options, warnings)) is not None:
        channels["roll_rate"] = rate
    frames = samples.frames.frames()
    if len(frames) and signal_map is not None:
        decoded, report = decode(frames, signal_map, options)
        if "roll_rate" in decoded and "roll_rate" in channels:
            if topics.roll_rate is None:
                raise IngestError(f"{path}: roll rate both from Imu and from CAN frames; choose "
                                  "one with --roll-rate-topic")
            del decoded["roll_rate"]
            warnings.append(f"{path}: the CAN roll rate not used: the roll rate comes from "
                            f"{topics.roll_rate}")
        channels.update(decoded)
        warnings += report.warnings
    if (gps := gps_channel(samples, picked, path, warnings)) is not None:
        channels["gps_speed"] = gps
    return Part(source=str(path), channels=channels, warnings=tuple(warnings),
                clock_origin_ns=samples.origin_ns or 0)


def _sorted(samples: tuple[list[float], list[float]], where: str, warnings: list[str]
            ) -> tuple[np.ndarray[Any, np.dtype[np.float64]],
                       np.ndarray[Any, np.dtype[np.float64]]]:
    """Samples in header-stamp order: messages recorded out of stamp order are put in order,
    and a repeated stamp (a driver that stamped two messages alike) keeps its first message;
    either is said in ``warnings``, not fatal."""
    t = np.array(samples[0], dtype=np.float64)
    v = np.array(samples[1], dtype=np.float64)
    backwards = int(np.count_nonzero(np.diff(t) < 0))
    if backwards:
        order = np.argsort(t, kind="stable")
        t, v = t[order], v[order]
        warnings.append(f"{where}: {backwards} message(s) recorded out of header-stamp "
                        "order: put in order")
    repeated = np.concatenate([[False], np.diff(t) == 0])
    if repeated.any():
        first = int(np.flatnonzero(repeated)[0])
        warnings.append(f"{where}: {int(repeated.sum())} message(s) with a header stamp "
                        f"already seen (first at t = {t[first]:.6f} s): dropped")
        t, v = t[~repeated], v[~repeated]
    return t, v
