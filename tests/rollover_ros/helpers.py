"""What the node's tests share: paths, the CLI's command line, spinning a node."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
PROFILE = ROOT / "rollover_ros" / "config" / "fastdds_loopback.xml"
BAGS = ROOT / "bags"
ROLLOVER = [sys.executable, "-m", "rollover_ros.cli"]


def collect(node: Any, seconds: float, until: Any = None) -> None:
    """Spin ``node`` for up to ``seconds`` s, or until ``until()`` is true."""
    import rclpy

    end = time.time() + seconds
    while time.time() < end and not (until and until()):
        rclpy.spin_once(node, timeout_sec=0.05)
