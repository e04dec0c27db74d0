"""Which topic of a ROS bag to read for each kind of data: found by message type, or named
where a bag has several topics of one type (`BagTopics`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import Connection

from ingest import ros_types as rt
from ingest.errors import IngestError
from ingest.signal_map import SignalMap


@dataclass(frozen=True)
class BagTopics:
    """Which topic to read for each kind; None: the only topic of that message type.

    ``roll_rate`` names the topic the roll rate comes from (the Imu or the CAN topic) where a
    bag has both; the other is then not used for roll rate.
    """

    imu: str | None = None
    can: str | None = None
    navsatfix: str | None = None
    twist: str | None = None
    roll_rate: str | None = None


def _pick(conns: list[Connection], msgtype: str, wanted: str | None, path: Path,
          option: str) -> Connection | None:
    of_type = [c for c in conns if c.msgtype == msgtype]
    if wanted is not None:
        found = [c for c in conns if c.topic == wanted]
        if not found:
            raise IngestError(f"{path}: no topic {wanted!r}; topics: "
                              f"{', '.join(sorted({c.topic for c in conns}))}")
        if found[0].msgtype != msgtype:
            raise IngestError(f"{path}: topic {wanted!r} is {found[0].msgtype}, not {msgtype}")
        return found[0]
    topics = sorted({c.topic for c in of_type})
    if len(topics) > 1:
        raise IngestError(f"{path}: several {msgtype} topics ({', '.join(topics)}); choose one "
                          f"with {option}")
    return of_type[0] if of_type else None


def check_format(path: Path, conns: list[Connection]) -> None:
    """Raises IngestError where a topic of ``conns`` is not CDR-serialized."""
    for c in conns:
        fmt = getattr(c.ext, "serialization_format", "cdr")
        if fmt != "cdr":
            raise IngestError(f"{path}: topic {c.topic} is serialized as {fmt!r}; this reads "
                              "CDR (the ROS 2 default)")


def choose_topics(conns: list[Connection], topics: BagTopics, signal_map: SignalMap | None,
                  path: Path, warnings: list[str]) -> dict[str, Connection | None]:
    """The topic to read for each kind (imu, can, fix, twist; None where the bag has none).

    Raises:
        IngestError: no topic of a type this reads, an ambiguous or unknown topic, CAN frames
            without a DBC or map.
    """
    if not conns:
        raise IngestError(f"{path}: the bag has no topics")
    picked = {
        "imu": _pick(conns, rt.IMU, topics.imu, path, "--imu-topic"),
        "can": _pick(conns, rt.CAN_FRAME, topics.can, path, "--can-topic"),
        "fix": _pick(conns, rt.NAVSATFIX, topics.navsatfix, path, "--fix-topic"),
        "twist": _pick(conns, rt.TWIST_STAMPED, topics.twist, path, "--twist-topic"),
    }
    if all(c is None for c in picked.values()):
        raise IngestError(f"{path}: no topic of a type this reads (sensor_msgs/msg/Imu, "
                          "can_msgs/msg/Frame, sensor_msgs/msg/NavSatFix, "
                          "geometry_msgs/msg/TwistStamped)")
    if topics.roll_rate is not None:
        rate_topics = {c.topic for c in (picked["imu"], picked["can"]) if c is not None}
        if topics.roll_rate not in rate_topics:
            raise IngestError(f"{path}: --roll-rate-topic {topics.roll_rate!r} is not an Imu "
                              "or CAN frame topic of the bag")
        can_conn, imu_conn = picked["can"], picked["imu"]
        if can_conn is not None and topics.roll_rate == can_conn.topic and imu_conn is not None:
            warnings.append(f"{path}: {imu_conn.topic} not used: the roll rate comes from "
                            f"{topics.roll_rate}")
            picked["imu"] = None
    if picked["can"] is not None and signal_map is None:
        raise IngestError(f"{path}: topic {picked['can'].topic} holds CAN frames; give a DBC "
                          "(--dbc) or a signal map (--map) to decode them")
    return picked
