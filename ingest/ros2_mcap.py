"""ROS 2 messages one at a time into an MCAP file as ``ros2 bag record`` writes them, and the
rosbag2 metadata record such a file carries (`rosbag2_metadata`)."""

from __future__ import annotations

from typing import Any

import yaml
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from ingest import ros_types as rt


def rosbag2_metadata(first_ns: int, last_ns: int, topics: list[tuple[str, str, int]],
                     custom: dict[str, str]) -> dict[str, str]:
    """The ``rosbag2`` metadata record's data: times of the first and last message (int ns),
    every (topic, type, message count), and the ``custom`` data."""
    info = {
        "version": 9, "storage_identifier": "mcap",
        "duration": {"nanoseconds": max(last_ns - first_ns, 0)},
        "starting_time": {"nanoseconds_since_epoch": min(first_ns, last_ns)},
        "message_count": sum(n for _, _, n in topics),
        "topics_with_message_count": [
            {"topic_metadata": {"name": topic, "type": msgtype,
                                "serialization_format": "cdr", "offered_qos_profiles": []},
             "message_count": n}
            for topic, msgtype, n in topics],
        "compression_format": "", "compression_mode": "", "custom_data": custom,
        "ros_distro": "kilted",
    }
    return {"serialized_metadata": yaml.safe_dump(info, sort_keys=False)}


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
        topics = [(topic, msgtype, self.counts[topic])
                  for topic, (_, msgtype) in self.channels.items()]
        self.writer.add_metadata("rosbag2", rosbag2_metadata(self.first, self.last, topics,
                                                             custom))
        self.writer.finish()  # type: ignore[no-untyped-call]
