"""Benchmark of the node over the real middleware (loopback): the roll-rate input rate it
sustains without loss, and the latency from publishing a sample to receiving the estimate.

Three processes: the node; a listener (``--listen``) that records, for every estimate, its
arrival time minus its sample's stamp; this process, publishing sensor_msgs/Imu at a given
rate stamped with the wall clock. The node's sample count comes from its /diagnostics.
Run: ``.venv/bin/python bench/bench_node.py [--rates 1000 5000 10000] [--seconds 4] [--can]``
(``--can``: can_msgs/Frame RR3K frames on /from_can_bus, decoded with the DBC, instead of Imu).
First, in this process, what one Imu costs the node to read: rclpy's deserialize_message
against the node's own read of the two fields from the CDR bytes (`rollover_ros.cdr_fields`).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def cpu_seconds(pid: int) -> float:
    """CPU time (user + system, every thread) a process has used so far, s (Linux)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def listen(seconds: float) -> None:
    """Record estimate latencies and the node's sample count; print them as JSON."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from rollover_msgs.msg import RolloverEstimate

    rclpy.init()
    me = Node("bench_listener")
    latencies: list[float] = []
    samples = [0]

    def on_estimate(msg: RolloverEstimate) -> None:
        latencies.append(time.time() - (msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec))

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            for kv in s.values:
                if kv.key == "samples":
                    samples[0] = int(kv.value)

    me.create_subscription(RolloverEstimate, "/rollover/estimate", on_estimate, 1000)
    me.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    gc.freeze()  # as the node does: no full collection pausing the measurement
    end = time.time() + seconds
    while time.time() < end:
        rclpy.spin_once(me, timeout_sec=0.05)
    print(json.dumps({"latencies": latencies, "samples": samples[0]}))
    rclpy.shutdown()


def decode_costs(repeats: int = 7, n: int = 20000) -> None:
    """Median cost of reading one serialized Imu: rclpy's deserializer vs the CDR read."""
    import timeit

    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Imu

    from rollover_ros.cdr_fields import imu_stamp_and_roll_rate

    msg = Imu()
    msg.header.frame_id = "imu_link"
    raw = serialize_message(msg)
    full = np.median(timeit.repeat(lambda: deserialize_message(raw, Imu), number=n,
                                   repeat=repeats)) / n
    ours = np.median(timeit.repeat(lambda: imu_stamp_and_roll_rate(raw), number=n,
                                   repeat=repeats)) / n
    print(f"reading one Imu: deserialize_message {1e6 * full:.2f} µs, CDR read "
          f"{1e6 * ours:.2f} µs (ratio {full / ours:.0f}×; medians of {repeats} × {n})")


def frame_costs(repeats: int = 7, n: int = 20000) -> None:
    """Median cost of one serialized RR3K can_msgs/Frame to a roll rate: rclpy's deserializer
    and the one-row array decode the node had, vs the CDR read and the integer decode."""
    import timeit

    import numpy.typing as npt
    from can_msgs.msg import Frame
    from rclpy.serialization import deserialize_message, serialize_message

    from ingest.can_decode import frame_decoder, physical, raw_values
    from ingest.signal_map import load_signal_map
    from ingest.unit_names import si_factor
    from rollover_ros.cdr_fields import frame_fields

    spec = load_signal_map(None, "rr3k").for_frame_id(256)[0]
    msg = Frame(id=256, dlc=8)
    msg.data = np.arange(8, dtype=np.uint8)
    raw = serialize_message(msg)

    def before() -> float:
        m = deserialize_message(raw, Frame)
        row: npt.NDArray[np.uint8] = np.frombuffer(bytes(bytearray(m.data))[: m.dlc],
                                                   dtype=np.uint8)[None, :]
        factor, _ = si_factor(spec.signal.unit, spec.message.name)
        return float(physical(raw_values(row, spec.signal), spec.signal)[0] * factor)

    decode = frame_decoder(spec)  # as the node builds it, once per signal

    def now() -> tuple[float, bool] | None:
        _, _, data = frame_fields(raw)
        return decode(data)

    full = np.median(timeit.repeat(before, number=n, repeat=repeats)) / n
    ours = np.median(timeit.repeat(now, number=n, repeat=repeats)) / n
    print(f"one CAN frame to a roll rate: deserialize_message + array decode {1e6 * full:.2f} "
          f"µs, CDR read + integer decode {1e6 * ours:.2f} µs (ratio {full / ours:.0f}×; "
          f"medians of {repeats} × {n})")


def main() -> None:
    """Run the node and the listener, stream at each rate, print loss and latency."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rates", type=float, nargs="+", default=[1000.0, 5000.0, 10000.0])
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--can", action="store_true",
                    help="publish RR3K CAN frames (can_msgs/Frame) instead of Imu")
    ap.add_argument("--listen", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.listen:
        listen(args.listen)
        return
    os.environ.setdefault("FASTDDS_DEFAULT_PROFILES_FILE",
                          str(ROOT / "rollover_ros" / "config" / "fastdds_loopback.xml"))
    frame_costs() if args.can else decode_costs()
    import rclpy
    from can_msgs.msg import Frame
    from rclpy.node import Node
    from sensor_msgs.msg import Imu

    from ingest.synth.writers import rr3k_payloads

    given_domain = os.environ.get("ROS_DOMAIN_ID")  # the caller's domain, else one per rate
    for rate in args.rates:
        os.environ["ROS_DOMAIN_ID"] = given_domain or str(random.randint(10, 200))
        env = dict(os.environ)
        node = subprocess.Popen([sys.executable, "-m", "rollover_ros.cli", "node", "-p",
                                 "r_m=1.1", "-p", "k_m=0.68",
                                 *(["-p", "dbc=rr3k"] if args.can else [])], env=env)
        listener = subprocess.Popen([sys.executable, __file__, "--listen",
                                     str(args.seconds + 8.0)], env=env, stdout=subprocess.PIPE)
        try:
            rclpy.init()
            me = Node("bench_talker")
            pub = (me.create_publisher(Frame, "/from_can_bus", 1000) if args.can
                   else me.create_publisher(Imu, "/roll_rate", 1000))
            deadline = time.time() + 20.0
            while pub.get_subscription_count() < 1 and time.time() < deadline:
                time.sleep(0.05)  # the node is up and matched: no sample lost to discovery
            time.sleep(1.0)
            n = int(rate * args.seconds)
            cpu_start = cpu_seconds(node.pid)
            values = 0.5 + 0.001 * (np.arange(n, dtype=np.float64) % 100)
            payloads = rr3k_payloads(values, np.zeros(n, np.uint8), np.zeros(n, bool),
                                     np.random.default_rng(0))
            msg: Any = Frame(id=256, dlc=8) if args.can else Imu()
            start = time.perf_counter()
            for i in range(n):
                while time.perf_counter() - start < i / rate:
                    pass
                now = time.time()
                msg.header.stamp.sec = int(now)
                msg.header.stamp.nanosec = int((now % 1) * 1e9)
                if args.can:
                    msg.data = payloads[i]
                else:
                    msg.angular_velocity.x = values[i]
                pub.publish(msg)
            achieved = n / (time.perf_counter() - start)
            me.destroy_node()
            rclpy.shutdown()
            out = json.loads(listener.communicate(timeout=60)[0])
            cpu_s = cpu_seconds(node.pid) - cpu_start
            node.terminate()
            node.wait(timeout=10)
            lat = np.array(out["latencies"]) * 1e3
            p50, p99 = np.percentile(lat, [50, 99]) if lat.size else (float("nan"),) * 2
            kind = "CAN" if args.can else "Imu"
            print(f"{kind} {rate:7.0f} Hz asked ({achieved:7.0f} Hz published): node took "
                  f"{out['samples']}/{n} = {100 * out['samples'] / n:.1f} %; publish-to-estimate "
                  f"latency p50 {p50:.1f} ms, p99 {p99:.1f} ms ({lat.size} estimates); node "
                  f"CPU {1e6 * cpu_s / n:.0f} µs per sample")
        finally:  # never leave the node or the listener running (they hold our stdout)
            for proc in (node, listener):
                if proc.poll() is None:
                    proc.kill()


if __name__ == "__main__":
    main()
