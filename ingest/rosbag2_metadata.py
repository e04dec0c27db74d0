"""The rosbag2 metadata record an MCAP file carries for ``ros2 bag`` and rosbags to open it as
a bag (`rosbag2_metadata`)."""

from __future__ import annotations

import yaml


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
