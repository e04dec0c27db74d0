"""``rollover node`` and ``rollover replay``: the ROS 2 side."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

from fit.errors import RolloverError
from rollover_ros.commands.arg_types import add_foxglove_option
from rollover_ros.commands.log import log

NODE_HELP = "run the ROS 2 node: live phase and rest predictions of a rollover"
NODE_DESCRIPTION = """\
Run the rollover estimator as a ROS 2 node. It subscribes to the roll rate (sensor_msgs/Imu on
/roll_rate, REP 103), CAN frames (can_msgs/Frame on /from_can_bus, decoded with the DBC given
by -p dbc=FILE), GPS (sensor_msgs/NavSatFix on /gps/fix, geometry_msgs/TwistStamped on
/gps/speed), roll angles (geometry_msgs/Vector3Stamped on /roll_angle, rad in vector.x) and
CG distances (geometry_msgs/PointStamped on /distance, m in point.x), as the bags carry them,
or reads a CAN bus through python-can (-p can_interface=NAME -p can_channel=CH); it publishes
rollover_msgs/RolloverEstimate on /rollover/estimate at every update (50 Hz by default
while samples come) and diagnostic_msgs/DiagnosticArray on /diagnostics (clipped, stale, dead
sensor, no GPS fix). Its updates are made as samples arrive: with only sparse samples (roll angles,
distances) they come with each sample.

Vehicle, surface and the known events come from --from-record RECORD (a test record's metadata)
or from -p NAME=VALUE (parameters: r_m, k_m, surface, trip_time_s, first_contact_s,
trip_speed_m_s, trip_roll_rate_rad_s, trip_roll_angle_rad, clip_limit_deg_s, angle_sd_rad,
position_sd_m, dbc, signal_map, roll_rate_topic, can_topic, fix_topic, twist_topic,
roll_angle_topic, distance_topic, can_interface, can_channel, stale_s, update_s,
rolling_shape). update_s is the time between estimates (0.02 s by default; 0.01 takes about
twice the CPU), as rollover estimate --update-s; rolling_shape is physics (default) or paper:
the prior of how the roll rate falls from the peak to rest, as rollover estimate
--rolling-shape.

Loopback only: Fast DDS binds every interface and multicasts unless told otherwise; the repo
ships a loopback-only profile, used when FASTDDS_DEFAULT_PROFILES_FILE is not set.
"""
REPLAY_HELP = "publish a bag's or record's topics with their recorded timing"


def _profile() -> None:
    if "FASTDDS_DEFAULT_PROFILES_FILE" not in os.environ:
        os.environ["FASTDDS_DEFAULT_PROFILES_FILE"] = str(
            Path(__file__).resolve().parents[1] / "config" / "fastdds_loopback.xml")


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``node`` and ``replay``."""
    p = sub.add_parser("node", help=NODE_HELP, description=NODE_DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--from-record", metavar="RECORD",
                   help="take vehicle, surface, the trip's time, speed, roll rate and angle, "
                        "first contact, the roll angles' and positions' errors and the "
                        "roll-rate sensor's range (where the record states them) from a "
                        "test record (.mcap from rollover ingest)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="NAME=VALUE",
                   type=_name_value, help="set a node parameter (repeatable)")
    p.add_argument("--print", action="store_true", dest="print_estimates",
                   help="also print each phase change and the last estimate")
    add_foxglove_option(p, "also serve the live view (roll rate, estimates with their bands, "
                           "events, skipped samples, as 'rollover estimate --live') to Foxglove")
    p.set_defaults(run=run_node)
    q = sub.add_parser("replay", help=REPLAY_HELP,
                       description="Publish every message of a rosbag2 bag, MCAP file or test "
                                   "record on its topic, at its recorded time (× 1/--rate), "
                                   "as serialised CDR. Loopback-only Fast DDS as for 'node'.")
    q.add_argument("bag", metavar="BAG")
    q.add_argument("--rate", type=float, default=1.0, help="speed-up (default 1: real time)")
    q.add_argument("--loop", action="store_true", help="start over at the end")
    q.add_argument("--topic", action="append", dest="topics", metavar="TOPIC",
                   help="replay only these topics (repeatable)")
    q.add_argument("--wait-for", type=int, default=1, metavar="N",
                   help="before the first message, wait until N subscribers are matched on "
                        "one of the topics (default 1; 0: do not wait)")
    q.add_argument("--wait-timeout", type=float, default=10.0, metavar="S",
                   help="how long to wait for them (and with --foxglove for a Foxglove "
                        "client), s (default 10); then it says so and replays anyway")
    add_foxglove_option(q, "also serve the live view (the streaming estimator run over the "
                           "bag's data at the replay's pace, as 'rollover estimate --live'; "
                           "once, also with --loop) to Foxglove")
    q.set_defaults(run=run_replay)


def _name_value(item: str) -> tuple[str, Any]:
    """``-p NAME=VALUE`` as (name, value), the value a number where it reads as one (the node
    converts it to the parameter's declared type). Raises ArgumentTypeError without "="."""
    name, sep, text = item.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"{item!r}: use NAME=VALUE")
    for kind in (int, float):
        try:
            return name, kind(text)
        except ValueError:
            pass
    return name, text


def record_parameters(path: str) -> dict[str, Any]:
    """Node parameters from a record: vehicle, surface, the trip's time, speed, roll rate and
    roll angle, first contact, the roll angles' and positions' errors where it states them
    (what `rollover estimate` is told of the record), and the roll-rate sensor's range limit
    where the record flags samples clipped at it (so that the node takes them as bounds, as
    `rollover estimate` takes the flagged samples)."""
    import numpy as np

    from fit.model.paper import first_surface
    from fit.model.units import rad_to_deg
    from ingest.mcap_record import read_record

    rec = read_record(path)
    origin_s = rec.clock_origin_ns / 1e9  # the node's clock is the messages' stamps
    out: dict[str, Any] = {}
    if rec.vehicle is not None:
        out |= {"r_m": rec.vehicle.r_m, "k_m": rec.vehicle.k_m}
    if rec.surface:
        first = first_surface(rec.surface)
        if first in ("pavement", "dirt"):
            out["surface"] = first
    ri = rec.roll_initiation
    if ri is not None:
        out["trip_time_s"] = ri.t_s + origin_s
        if ri.speed_m_s is not None:
            out["trip_speed_m_s"] = ri.speed_m_s
        # the trip state in the roll direction, as `fit.online.run_record` gives it
        if ri.roll_rate_rad_s is not None:
            out["trip_roll_rate_rad_s"] = abs(ri.roll_rate_rad_s)
        if ri.roll_angle_rad is not None:
            out["trip_roll_angle_rad"] = abs(ri.roll_angle_rad)
    if rec.first_contact_s is not None:
        out["first_contact_s"] = rec.first_contact_s + origin_s
    if rec.roll_angle is not None and rec.roll_angle.error_sd is not None:
        out["angle_sd_rad"] = rec.roll_angle.error_sd
    if rec.distance is not None and rec.distance.error_sd is not None:
        out["position_sd_m"] = rec.distance.error_sd
    rate = rec.roll_rate
    if rate is not None:
        clipped = rate.clipped_only  # as `ingest.replay` feeds them
        if clipped.any():
            out["clip_limit_deg_s"] = rad_to_deg(float(np.abs(rate.values[clipped]).min()))
    return out


def node_parameters(args: argparse.Namespace) -> dict[str, Any]:
    """The node's parameters from ``rollover node``'s options: the record's (--from-record),
    then each ``-p NAME=VALUE``."""
    params = record_parameters(args.from_record) if args.from_record else {}
    return params | dict(args.param)


def run_node(args: argparse.Namespace) -> int:
    """Run the node until Ctrl-C."""
    _profile()
    params = node_parameters(args)
    import rclpy

    from rollover_ros.node import RolloverNode, spin

    rclpy.init()
    node = RolloverNode(**params)
    view = None
    if args.foxglove is not None:
        from rollover_ros.live_view import LiveView

        try:
            view = LiveView(args.foxglove, offset_ns=0, name="rollover node")
        except RolloverError:
            node.destroy_node()
            rclpy.shutdown()
            raise
        node.observe = view.observe_pushed
        log.info(f"serving the live view to Foxglove at {view.url} (loopback only)")
    latest: list[Any] = []
    if args.print_estimates:
        from rollover_msgs.msg import RolloverEstimate

        def show(msg: Any) -> None:
            if not latest or msg.phase != latest[-1].phase:
                print(_describe(msg), flush=True)
            latest[:] = [msg]

        node.create_subscription(RolloverEstimate, "/rollover/estimate", show, 100)
    from rclpy.executors import ExternalShutdownException

    try:
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass  # Ctrl-C: rclpy's own handler shuts the context down
    finally:
        if latest:
            print("last estimate: " + _describe(latest[-1]).lstrip(), flush=True)
        node.close()
        if view is not None:
            view.stop()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


def _describe(msg: Any) -> str:
    """`phase_line` for a RolloverEstimate message."""
    from rollover_ros.estimate_msg import phase_line

    t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
    rel = t - msg.roll_initiation_s if math.isfinite(msg.roll_initiation_s) else t
    return phase_line(rel, msg.phase, msg.rest_distance_m, msg.rest_distance_sd_m,
                      msg.total_roll_angle_rad, msg.total_roll_angle_sd_rad)


def run_replay(args: argparse.Namespace) -> int:
    """Replay and report how many messages went out."""
    _profile()
    from rollover_ros.replay import replay

    if args.wait_for < 0 or not args.wait_timeout >= 0:
        raise RolloverError("--wait-for must be >= 0 and --wait-timeout >= 0 s")
    if args.foxglove is None:
        n = replay(args.bag, rate=args.rate, loop=args.loop, topics=args.topics,
                   wait_for=args.wait_for, wait_timeout_s=args.wait_timeout, say=log.warning)
    else:
        n = _replay_with_view(args)
    log.info(f"replayed {n} messages from {args.bag}")
    return 0


def _replay_with_view(args: argparse.Namespace) -> int:
    """Replay while the live view plays the same data through the estimator, started with
    the first message and paced as the replay is."""
    import threading
    import time

    from ingest.readers import IngestOptions, read_inputs
    from ingest.replay import run_record
    from rollover_ros.live_view import LINGER_S, serve
    from rollover_ros.replay import replay

    record = read_inputs([args.bag], IngestOptions())
    view, observe = serve(record, args.foxglove, args.rate, args.wait_timeout)
    def play() -> None:
        try:
            run_record(record, observe=observe)
        except RolloverError as exc:  # no vehicle, no rotation data: the replay goes on
            log.warning(f"the live view cannot run the estimator: {exc}")

    runner = threading.Thread(target=play, daemon=True)
    try:
        n = replay(args.bag, rate=args.rate, loop=args.loop, topics=args.topics,
                   wait_for=args.wait_for, wait_timeout_s=args.wait_timeout, say=log.warning,
                   started=runner.start)
        runner.join()
        time.sleep(LINGER_S)  # the clients' last messages are still being sent
    finally:
        view.stop()
    return n
