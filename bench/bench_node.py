"""Benchmark of the node over the real middleware (loopback): the roll-rate input rate it
sustains without loss, and the latency from publishing a sample to receiving the estimate.

A node runs in its own process; this process publishes sensor_msgs/Imu at a given rate
(stamped with the wall clock) and listens to /rollover/estimate and /diagnostics.
Run: ``.venv/bin/python bench/bench_node.py [--rates 1000 5000 10000] [--seconds 4]``.
"""

from __future__ import annotations

import argparse
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Run the node, stream at each rate, print received fraction and latency."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rates", type=float, nargs="+", default=[1000.0, 5000.0, 10000.0])
    ap.add_argument("--seconds", type=float, default=4.0)
    args = ap.parse_args()
    os.environ.setdefault("FASTDDS_DEFAULT_PROFILES_FILE",
                          str(ROOT / "rollover_ros" / "config" / "fastdds_loopback.xml"))
    os.environ["ROS_DOMAIN_ID"] = str(random.randint(10, 200))
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from rollover_msgs.msg import RolloverEstimate
    from sensor_msgs.msg import Imu

    rclpy.init()
    for rate in args.rates:
        node = subprocess.Popen([sys.executable, "-m", "rollover_ros.cli", "node", "-p",
                                 "r_m=1.1", "-p", "k_m=0.68"], env=dict(os.environ))
        me = Node("bench")
        pub = me.create_publisher(Imu, "/roll_rate", 1000)
        latencies: list[float] = []
        samples = [0]

        def on_estimate(msg: RolloverEstimate, latencies: list[float] = latencies) -> None:
            sent = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            latencies.append(time.time() - sent)

        def on_diag(msg: DiagnosticArray, samples: list[int] = samples) -> None:
            for s in msg.status:
                for kv in s.values:
                    if kv.key == "samples":
                        samples[0] = int(kv.value)

        me.create_subscription(RolloverEstimate, "/rollover/estimate", on_estimate, 1000)
        me.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
        time.sleep(3.0)
        n = int(rate * args.seconds)
        start = time.perf_counter()
        msg = Imu()
        for i in range(n):
            while time.perf_counter() - start < i / rate:
                pass
            now = time.time()
            msg.header.stamp.sec = int(now)
            msg.header.stamp.nanosec = int((now % 1) * 1e9)
            msg.angular_velocity.x = 0.5 + 0.001 * (i % 100)
            pub.publish(msg)
            if i % 200 == 0:
                rclpy.spin_once(me, timeout_sec=0)
        achieved = n / (time.perf_counter() - start)
        end = time.time() + 3.0
        while time.time() < end:
            rclpy.spin_once(me, timeout_sec=0.05)
        node.terminate()
        node.wait(timeout=10)
        lat = np.array(latencies) * 1e3
        p50, p99 = (np.percentile(lat, [50, 99]) if lat.size else (float("nan"),) * 2)
        print(f"{rate:7.0f} Hz asked ({achieved:7.0f} Hz published): node took "
              f"{samples[0]}/{n} = {100 * samples[0] / n:.1f} %; estimate latency p50 "
              f"{p50:.1f} ms, p99 {p99:.1f} ms ({lat.size} estimates)")
        me.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
