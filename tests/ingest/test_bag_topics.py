"""ingest.bag_topics: the topic chosen for each kind, from the bag's connections alone (no bag
file; reading whole bags is tests/ingest/test_bags.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    MessageDefinition,
    MessageDefinitionFormat,
)

from ingest import ros_types as rt
from ingest.bag_topics import BagTopics, check_format, choose_topics
from ingest.errors import IngestError
from ingest.signal_map import load_signal_map

BAG = Path("test.mcap")


def _conn(i: int, topic: str, msgtype: str, fmt: str = "cdr") -> Connection:
    return Connection(id=i, topic=topic, msgtype=msgtype,
                      msgdef=MessageDefinition(MessageDefinitionFormat.NONE, ""), digest="",
                      msgcount=1, ext=ConnectionExtRosbag2(fmt, []), owner=None)


def test_each_kind_is_its_types_only_topic_or_none() -> None:
    conns = [_conn(1, "/imu", rt.IMU), _conn(2, "/fix", rt.NAVSATFIX),
             _conn(3, "/rosout", "rcl_interfaces/msg/Log")]
    warnings: list[str] = []
    picked = choose_topics(conns, BagTopics(), None, BAG, warnings)
    assert {k: None if c is None else c.topic for k, c in picked.items()} == {
        "imu": "/imu", "can": None, "fix": "/fix", "twist": None}
    assert warnings == []


def test_several_topics_of_a_type_need_a_name_and_the_name_must_fit() -> None:
    conns = [_conn(1, "/imu_a", rt.IMU), _conn(2, "/imu_b", rt.IMU), _conn(3, "/fix", rt.NAVSATFIX)]
    with pytest.raises(IngestError, match=r"several sensor_msgs/msg/Imu topics.*--imu-topic"):
        choose_topics(conns, BagTopics(), None, BAG, [])
    picked = choose_topics(conns, BagTopics(imu="/imu_b"), None, BAG, [])
    assert picked["imu"] is not None and picked["imu"].topic == "/imu_b"
    with pytest.raises(IngestError, match=r"no topic '/imu_c'; topics: /fix, /imu_a, /imu_b"):
        choose_topics(conns, BagTopics(imu="/imu_c"), None, BAG, [])
    with pytest.raises(IngestError, match="topic '/fix' is sensor_msgs/msg/NavSatFix, not"):
        choose_topics(conns, BagTopics(imu="/fix"), None, BAG, [])


def test_can_frames_need_a_dbc_and_the_roll_rate_topic_drops_the_other() -> None:
    conns = [_conn(1, "/imu", rt.IMU), _conn(2, "/can", rt.CAN_FRAME)]
    with pytest.raises(IngestError, match="holds CAN frames; give a DBC"):
        choose_topics(conns, BagTopics(), None, BAG, [])
    rr3k = load_signal_map(None, "rr3k")
    warnings: list[str] = []
    picked = choose_topics(conns, BagTopics(roll_rate="/can"), rr3k, BAG, warnings)
    assert picked["imu"] is None and picked["can"] is not None
    assert warnings == ["test.mcap: /imu not used: the roll rate comes from /can"]
    with pytest.raises(IngestError, match="--roll-rate-topic '/fix' is not an Imu"):
        choose_topics(conns, BagTopics(roll_rate="/fix"), rr3k, BAG, [])


def test_no_topic_to_read_and_other_serializations_are_refused() -> None:
    with pytest.raises(IngestError, match="the bag has no topics"):
        choose_topics([], BagTopics(), None, BAG, [])
    with pytest.raises(IngestError, match="no topic of a type this reads"):
        choose_topics([_conn(1, "/log", "rcl_interfaces/msg/Log")], BagTopics(), None, BAG, [])
    with pytest.raises(IngestError, match="topic /imu is serialized as 'json'"):
        check_format(BAG, [_conn(1, "/imu", rt.IMU, "json")])
    check_format(BAG, [_conn(1, "/imu", rt.IMU)])  # CDR passes
