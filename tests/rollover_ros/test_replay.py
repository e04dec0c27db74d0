"""`rollover replay` (rollover_ros.replay) over the real middleware, on loopback only."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

from tests.rollover_ros.helpers import BAGS, ROLLOVER, collect


def test_replay_of_a_bad_bag_or_topic_is_a_clear_error(ros_env: dict[str, str],
                                                       tmp_path: Path) -> None:
    truncated = tmp_path / "truncated.mcap"
    truncated.write_bytes((BAGS / "S3.mcap").read_bytes()[:3000])
    cases = [([str(truncated)], "truncated.mcap: cannot replay: AnyReaderError"),
             ([str(tmp_path / "none.mcap")], "none.mcap: no such file or folder"),
             ([str(BAGS / "S3.mcap"), "--topic", "/nope"],
              "S3.mcap: no topic /nope; the bag has /distance, /gps/speed, /roll_rate")]
    for args, message in cases:
        done = subprocess.run([*ROLLOVER, "replay", *args], env=ros_env, capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 1, done.stderr
        assert message in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_a_subscriber_started_first_receives_every_replayed_message(
        ros_env: dict[str, str]) -> None:
    # replay waits until a subscriber is matched, then publishes from the first message
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosbags.highlevel import AnyReader

    from ingest import ros_types as rt
    from rollover_ros.replay import message_class

    bag = BAGS / "S3.mcap"
    with AnyReader([bag], default_typestore=rt.typestore()) as reader:
        expected = {c.topic: c.msgcount for c in reader.connections}
        types = {c.topic: c.msgtype for c in reader.connections}
    listener = Node("test_replay_listener")
    got = dict.fromkeys(expected, 0)

    def counter(topic: str) -> Any:
        def count(_msg: Any) -> None:
            got[topic] += 1
        return count

    qos = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    for topic, msgtype in types.items():
        listener.create_subscription(message_class(msgtype), topic, counter(topic), qos)
    replay = subprocess.Popen([*ROLLOVER, "replay", str(bag), "--rate", "2"], env=ros_env,
                              stderr=subprocess.PIPE, text=True)
    collect(listener, 40.0, until=lambda: replay.poll() is not None
             and got == expected)
    _, err = replay.communicate(timeout=30)
    collect(listener, 0.5)
    assert replay.returncode == 0, err
    assert got == expected, err
    assert expected["/roll_rate"] == 9026
    listener.destroy_node()


def test_replay_says_when_nobody_subscribes(ros_env: dict[str, str]) -> None:
    done = subprocess.run([*ROLLOVER, "replay", str(BAGS / "S3.mcap"), "--topic", "/distance",
                           "--wait-timeout", "0.5", "--rate", "50"], env=ros_env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "0 of 1 subscriber(s) after 0.5 s on /distance; replaying anyway" in done.stderr
