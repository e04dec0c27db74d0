"""Fixtures of the node's tests: the real middleware, on loopback only."""

from __future__ import annotations

import os
import random
from collections.abc import Iterator

import pytest

from tests.rollover_ros.helpers import PROFILE


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, str]]:
    """Loopback-only Fast DDS and a domain of our own, here and in the child processes."""
    domain = str(random.randint(10, 200))
    monkeypatch.setenv("FASTDDS_DEFAULT_PROFILES_FILE", str(PROFILE))
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    import rclpy

    rclpy.init()
    yield dict(os.environ)
    rclpy.shutdown()
