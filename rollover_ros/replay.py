"""Replaying a bag or record onto ROS 2 topics with its recorded timing (``ros2 bag play`` is
not available from the wheels)."""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader, AnyReaderError

from ingest import ros_types as rt
from ingest.errors import IngestError


def message_class(msgtype: str) -> Any:
    """The rclpy message class of "pkg/msg/Name". Raises IngestError if not installed."""
    pkg, _, name = msgtype.split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError):
        raise IngestError(f"message type {msgtype} is not installed for rclpy") from None


def wait_for_subscribers(node: Node, pubs: list[Any], wanted: int, timeout_s: float,
                         settle_s: float = 0.5) -> int:
    """Spin until one of ``pubs`` has ``wanted`` matched subscriptions and then until no
    topic's count has changed for ``settle_s`` (a subscriber's other topics, and its own side
    of discovery, complete too), at most ``timeout_s`` in all; returns the most subscriptions
    matched on one topic."""
    end = time.monotonic() + timeout_s
    counts = [p.get_subscription_count() for p in pubs]
    stable_since = time.monotonic()
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.02)
        now = [p.get_subscription_count() for p in pubs]
        if now != counts:
            counts, stable_since = now, time.monotonic()
        if max(counts, default=0) >= wanted and time.monotonic() - stable_since >= settle_s:
            break
    return max(counts, default=0)


def replay(path: str | Path, rate: float = 1.0, loop: bool = False,
           topics: list[str] | None = None, node: Node | None = None, wait_for: int = 1,
           wait_timeout_s: float = 10.0, say: Any = None,
           started: Callable[[], object] | None = None) -> int:
    """Publish every message of the bag at its recorded log time (× 1/rate); returns the
    number published. Serialised CDR bytes are published as they are.

    Before the first message it waits (`wait_for_subscribers`) until ``wait_for``
    subscriptions are matched on one of the topics, at most ``wait_timeout_s``; ``say``
    (a function of one string) is told when they are not and the replay goes ahead.
    ``started`` is called just before the first message goes out.

    Raises:
        IngestError: a missing, truncated or unreadable bag, a topic it does not have, or a
            message type rclpy does not have.
    """
    if not rate > 0:
        raise IngestError(f"--rate must be > 0, got {rate}")
    path = Path(path)
    if not path.exists():
        raise IngestError(f"{path}: no such file or folder")
    own = node is None
    if own:
        rclpy.init()
        node = Node("rollover_replay")
    assert node is not None
    count = 0
    try:
        with AnyReader([path], default_typestore=rt.typestore()) as reader:
            have = sorted({c.topic for c in reader.connections})
            missing = sorted(set(topics or ()) - set(have))
            if missing:
                raise IngestError(f"{path}: no topic {', '.join(missing)}; the bag has "
                                  f"{', '.join(have) or 'no topics'}")
            conns = [c for c in reader.connections if topics is None or c.topic in topics]
            if not conns:
                raise IngestError(f"{path}: no messages to replay")
            reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
            pubs = {c.id: node.create_publisher(message_class(c.msgtype), c.topic, reliable)
                    for c in conns}
            if wait_for > 0:
                matched = wait_for_subscribers(node, list(pubs.values()), wait_for,
                                               wait_timeout_s)
                if matched < wait_for and say is not None:
                    say(f"{matched} of {wait_for} subscriber(s) after {wait_timeout_s:g} s on "
                        f"{', '.join(sorted({c.topic for c in conns}))}; replaying anyway")
            if started is not None:
                started()
            while True:
                first: int | None = None
                start = time.perf_counter()
                for conn, log_ns, raw in reader.messages(connections=conns):
                    first = log_ns if first is None else first
                    due = start + (log_ns - first) * 1e-9 / rate
                    while (wait := due - time.perf_counter()) > 0:
                        time.sleep(min(wait, 0.002) if wait > 0.0005 else 0)
                    pubs[conn.id].publish(bytes(raw))
                    count += 1
                if not loop:
                    break
            # the last messages reach their subscribers before the publishers go away
            for pub in pubs.values():
                pub.wait_for_all_acked(Duration(seconds=5.0))
    except (AnyReaderError, OSError, ValueError, KeyError, IndexError, AssertionError) as exc:
        raise IngestError(f"{path}: cannot replay: {type(exc).__name__}: {exc}") from None
    finally:
        if own:
            node.destroy_node()
            rclpy.shutdown()
    return count
