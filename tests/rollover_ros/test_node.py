"""The ROS 2 node over the real middleware (Fast DDS on loopback only)."""

from __future__ import annotations

import random
import subprocess
import time
from typing import Any

import numpy as np
import pytest

from tests.rollover_ros.helpers import BAGS, ROLLOVER, collect


def _replayed(ros_env: dict[str, str], bag: str, *replay_args: str,
              until_rest: bool = False) -> tuple[list[Any], Any]:
    """The /rollover/estimate messages of `rollover node --from-record bags/BAG.mcap` while
    `rollover replay` plays the bag to it (``replay_args``), until the replay has ended (and,
    ``until_rest``, the node declared rest); and the record. Checks that estimates came and
    that the last one's df and θf are within 10 % of the record's."""
    from rclpy.node import Node
    from rollover_msgs.msg import RolloverEstimate

    from ingest.mcap_record import read_record

    listener = Node("test_listener")
    got: list[Any] = []
    listener.create_subscription(RolloverEstimate, "/rollover/estimate", got.append, 1000)
    path = str(BAGS / f"{bag}.mcap")
    node = subprocess.Popen([*ROLLOVER, "node", "--from-record", path], env=ros_env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        time.sleep(3.0)
        replay = subprocess.Popen([*ROLLOVER, "replay", path, *replay_args], env=ros_env)
        collect(listener, 25.0, until=lambda: replay.poll() is not None and (
            not until_rest or (bool(got) and got[-1].phase == RolloverEstimate.PHASE_REST)))
        assert replay.wait(timeout=30) == 0
        collect(listener, 1.0)
    finally:
        node.terminate()
        out = node.communicate(timeout=10)[0].decode()
        listener.destroy_node()
    assert got, f"no estimate arrived; node said: {out[-2000:]}"
    record = read_record(path)
    assert record.total_roll_rad is not None and record.rest_distance_m is not None
    assert got[-1].total_roll_angle_rad == pytest.approx(record.total_roll_rad, rel=0.10)
    assert got[-1].rest_distance_m == pytest.approx(record.rest_distance_m, rel=0.10)
    return got, record


def test_replayed_record_through_the_node(ros_env: dict[str, str]) -> None:
    from rollover_msgs.msg import RolloverEstimate

    from fit.model import Phase
    from fit.online import UPDATE_S
    from ingest.replay import estimate_record

    got, record = _replayed(ros_env, "S3", "--topic", "/roll_rate", until_rest=True)
    assert got[-1].phase == RolloverEstimate.PHASE_REST
    stamps_ns = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got
                          if m.phase in (RolloverEstimate.PHASE_SLIDING,
                                         RolloverEstimate.PHASE_ROLLING)])
    # an estimate at every update in the roll
    assert stamps_ns.size > 100
    assert np.median(np.diff(stamps_ns)) == round(UPDATE_S * 1e9)
    # told what `rollover estimate` is told (--from-record: the trip's time, speed, roll rate
    # and angle, first contact), the node's first prediction is the offline one
    first = next(m for m in got if m.phase == RolloverEstimate.PHASE_AIRBORNE)
    offline = next(e for e in estimate_record(record) if e.phase == Phase.AIRBORNE)
    assert first.rest_distance_m == pytest.approx(offline.df_m, rel=1e-3)
    assert first.total_roll_angle_rad == pytest.approx(offline.thetaf_rad, rel=1e-3)


def test_a_video_only_bag_replayed_through_the_node(ros_env: dict[str, str]) -> None:
    # AN carries quarter-roll video angles and positions and no roll rate: over the wire
    # the node takes them (/roll_angle, /distance) and predicts from them
    from rollover_msgs.msg import RolloverEstimate

    got, _ = _replayed(ros_env, "AN", "--rate", "2")
    assert any(m.phase == RolloverEstimate.PHASE_ROLLING for m in got)


def test_bad_input_over_the_wire_is_reported(ros_env: dict[str, str]) -> None:
    from can_msgs.msg import Frame
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from sensor_msgs.msg import Imu

    talker = Node("test_talker")
    imu_pub = talker.create_publisher(Imu, "/roll_rate", 100)
    can_pub = talker.create_publisher(Frame, "/from_can_bus", 100)
    diags: list[Any] = []
    talker.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    node = subprocess.Popen([*ROLLOVER, "node", "-p", "dbc=rr3k", "-p", "r_m=1.1",
                             "-p", "k_m=0.68"], env=ros_env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 20.0
        while (imu_pub.get_subscription_count() < 1 or can_pub.get_subscription_count() < 1) \
                and time.time() < deadline:
            time.sleep(0.05)  # matched: nothing published is lost to discovery
        time.sleep(0.5)
        for i in range(20):
            t = 10.0 + 0.01 * i - (0.5 if i % 5 == 3 else 0.0)  # every 5th stamp goes back
            msg = Imu()
            msg.header.stamp.sec = int(t)
            msg.header.stamp.nanosec = round((t % 1) * 1e9)
            msg.angular_velocity.x = (float("nan") if i % 5 == 1 else 1e30 if i == 2
                                      else 0.1)
            imu_pub.publish(msg)
            frame = Frame(id=0x100, dlc=3)
            frame.data[:3] = [1, 2, 3]
            can_pub.publish(frame)
            if i == 7:
                imu_pub.publish(b"\x00\x01\x00\x00" + bytes(20))  # a truncated Imu
            collect(talker, 0.02)
        collect(talker, 5.0, until=lambda: any(
            "out-of-order" in s.message and "could not be read" in s.message
            for d in diags for s in d.status))
        assert node.poll() is None, "the node died"
    finally:
        node.terminate()
        out = node.communicate(timeout=10)[0].decode()
    messages = " | ".join(s.message for d in diags for s in d.status)
    assert "NaN/inf samples" in messages, out[-2000:]
    assert "1 samples beyond what a vehicle can do" in messages
    assert "out-of-order" in messages
    assert "CAN frames of the wrong length" in messages
    assert "1 Imu messages that could not be read" in messages
    assert "predictions assume 18.0 m/s" in messages  # neither a trip speed nor GPS was given
    talker.destroy_node()


def test_a_far_future_stamp_does_not_stop_the_node(ros_env: dict[str, str]) -> None:
    # one Imu stamped 2^31 - 1 s among samples at 10 s: it is counted as a time jump on
    # /diagnostics, and the estimates go on with the samples after it
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from rollover_msgs.msg import RolloverEstimate
    from sensor_msgs.msg import Imu

    from fit.online import UPDATE_S

    talker = Node("test_far_future")
    pub = talker.create_publisher(Imu, "/roll_rate", 1000)
    got: list[Any] = []
    diags: list[Any] = []
    talker.create_subscription(RolloverEstimate, "/rollover/estimate", got.append, 1000)
    talker.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    node = subprocess.Popen([*ROLLOVER, "node", "-p", "r_m=1.1", "-p", "k_m=0.68"],
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 20.0
        while pub.get_subscription_count() < 1 and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        stamps = [10.0 + 0.001 * i for i in range(100)] + [2.0**31 - 1] + [
            10.1 + 0.001 * i for i in range(200)]
        for i, t in enumerate(stamps):
            msg = Imu()
            msg.header.stamp.sec = int(t)
            msg.header.stamp.nanosec = round((t % 1) * 1e9)
            msg.angular_velocity.x = 0.02 + 0.01 * ((i * 7) % 5 - 2)  # a sensor's noise
            pub.publish(msg)
            if i % 20 == 0:
                collect(talker, 0.01)
        collect(talker, 5.0, until=lambda: any(
            "far ahead" in s.message for d in diags for s in d.status))
        assert node.poll() is None, "the node died"
    finally:
        node.terminate()
        out = node.communicate(timeout=10)[0].decode()
    # an estimate at each update from 10.15 s to the last sample, 10.299 s (less one)
    after = [m for m in got if m.header.stamp.sec == 10 and m.header.stamp.nanosec > 150_000_000]
    assert len(after) >= int(0.149 / UPDATE_S) - 1, out[-2000:]
    assert all(m.header.stamp.sec < 100 for m in got)
    assert any("1 stamps far ahead of the clock" in s.message for d in diags
               for s in d.status)
    talker.destroy_node()


def test_direct_can_input_from_a_python_can_virtual_bus(ros_env: dict[str, str]) -> None:
    import can

    from rollover_ros.node import RolloverNode
    from tests.ingest.helpers import rr3k_messages

    channel = f"vtest{random.randint(0, 10**6)}"
    node = RolloverNode(dbc="rr3k", can_interface="virtual", can_channel=channel,
                        r_m=1.1, k_m=0.68)
    sender = can.Bus(interface="virtual", channel=channel)
    try:
        # a live bus stamps frames on arrival: send them at their 1 kHz pace
        start = time.perf_counter()
        for i, msg in enumerate(rr3k_messages(3000)):
            while time.perf_counter() - start < i * 1e-3:
                pass
            sender.send(msg)
        deadline = time.time() + 10
        while time.time() < deadline and node._estimator.samples < 3000:
            time.sleep(0.05)
        assert node._estimator.samples == 3000
        assert node._estimator.phase >= 2  # it saw the roll begin
        assert node._estimator.estimates == []  # published, not kept: a live node runs for hours
    finally:
        sender.shutdown()
        node.close()
        node.destroy_node()


def test_can_frames_at_the_dbc_range_limit_are_bounds_as_offline(ros_env: dict[str, str]) -> None:
    # OxTS's roll rate saturates at ±327.67 deg/s: the node finds those frames from the DBC,
    # as the offline reader flags them, and weighs them as bounds (counted clipped), not as
    # a dead sensor's stuck run; its estimates are the offline estimator's on the same data
    from fit.online import OnlineConfig, OnlineEstimator, rolling_shape
    from ingest.can_decode import decode
    from ingest.can_frames import FrameCollector
    from ingest.record import SampleFlag
    from ingest.signal_map import load_signal_map
    from rollover_ros.node import RolloverNode
    from tests.ingest.helpers import oxts_messages

    messages = oxts_messages(2000)
    collector = FrameCollector("test")
    for m in messages:
        collector.add(m.timestamp, m.arbitration_id, m.is_extended_id, bytes(m.data))
    rate = decode(collector.frames(), load_signal_map(None, "oxts"))[0]["roll_rate"]
    flagged = (rate.flags & SampleFlag.CLIPPED) != 0
    assert flagged.sum() > 100
    offline = OnlineEstimator(OnlineConfig(r_m=1.1, k_m=0.68, surface="pavement",
                                           tuning=rolling_shape("physics")))
    for t, v, clipped in zip(rate.t_s.tolist(), rate.values.tolist(), flagged.tolist(),
                             strict=True):
        offline.push_roll_rate(t, v, clipped)
    node = RolloverNode(dbc="oxts", r_m=1.1, k_m=0.68, surface="pavement")
    live: list[Any] = []
    node.observe = lambda _est, _t, _stream, _value, done: live.extend(done)
    try:
        for m in messages:
            node._frame(float(m.timestamp), int(m.arbitration_id), bytes(m.data))
        counters = node._estimator.counters
    finally:
        node.destroy_node()
    assert (counters.clipped, counters.stuck) == (int(flagged.sum()), 0)
    assert live and [repr(e) for e in live] == [repr(e) for e in offline.estimates]  # NaN too


def test_can_gps_speeds_at_the_dbc_range_limit_are_left_out(ros_env: dict[str, str]) -> None:
    # OxTS's VelForward saturates at ±327.67 m/s: such a frame says only that the speed was
    # at least that; the node leaves it out, as the offline record flags it clipped and
    # `record_samples` leaves it out, and says so on /diagnostics (it reached the estimator
    # as a value, refused there as beyond what a vehicle can do)
    from ingest.signal_map import load_dbc
    from rollover_ros.node import RolloverNode

    msg = load_dbc("oxts")[0].get_message_by_name("VelocityLevel")
    speeds = [15.0, 15.1, 327.67, 15.2, -327.68, 15.1]
    node = RolloverNode(dbc="oxts", r_m=1.1, k_m=0.68, surface="pavement")
    try:
        for i, v in enumerate(speeds):
            node._frame(100.0 + 0.1 * i, msg.frame_id,
                        msg.encode({"VelForward": v, "VelLateral": 0.0}))
        counters = node._estimator.counters
        assert (counters.impossible, counters.outlier, node._estimator.samples) == (0, 0, 4)
        assert node._gps_at_limit == 2
    finally:
        node.destroy_node()


def test_roll_angles_and_distances_go_in_as_offline(ros_env: dict[str, str]) -> None:
    # AN has quarter-roll video angles and positions only: told the record (--from-record),
    # the node given its samples as the messages the bag carries makes the estimates the
    # offline estimator makes from the same samples at the messages' stamps (without
    # run_record's ticks)
    from geometry_msgs.msg import PointStamped, Vector3Stamped

    from fit.online import OnlineEstimator
    from ingest.mcap_record import read_record
    from ingest.replay import STREAMS, pushers, record_config, record_samples
    from rollover_ros.commands.ros_cmd import record_parameters
    from rollover_ros.node import RolloverNode

    record = read_record(BAGS / "AN.mcap")
    samples = record_samples(record)
    assert {STREAMS[k] for _, k, _ in samples} == {"roll_angle", "distance"}
    assert record.clock_origin_ns == 0  # the stamps are the record's times
    offline = OnlineEstimator(record_config(record))
    push = pushers(offline)
    node = RolloverNode(**record_parameters(str(BAGS / "AN.mcap")))
    live: list[Any] = []
    node.observe = lambda _est, _t, _stream, _value, done: live.extend(done)
    try:
        for t, kind, value in samples:
            msg: Any = Vector3Stamped() if STREAMS[kind] == "roll_angle" else PointStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round(t % 1 * 1e9)
            push[kind](msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec, value)
            if STREAMS[kind] == "roll_angle":
                msg.vector.x = value
                node._on_angle(msg)
            else:
                msg.point.x = value
                node._on_distance(msg)
    finally:
        node.destroy_node()
    assert len(offline.estimates) > 100
    assert [repr(e) for e in live] == [repr(e) for e in offline.estimates]


def test_parameters_take_their_declared_type_and_unknown_ones_are_named(
        ros_env: dict[str, str]) -> None:
    from fit.errors import RolloverError
    from rollover_ros.node import RolloverNode

    # from the command line `-p r_m=1 -p can_channel=0` reads as whole numbers
    node = RolloverNode(r_m=1, can_channel=0, surface="dirt")
    try:
        assert node.get_parameter("r_m").value == 1.0
        assert isinstance(node.get_parameter("r_m").value, float)
        assert node.get_parameter("can_channel").value == "0"
    finally:
        node.destroy_node()
    with pytest.raises(RolloverError, match=r"no node parameter 'rm'.*\br_m\b"):
        RolloverNode(rm=1.1)
    with pytest.raises(RolloverError, match="r_m = 'abc': r_m takes a number"):
        RolloverNode(r_m="abc")
    with pytest.raises(RolloverError, match="out of range"):
        RolloverNode(r_m=9)
    with pytest.raises(RolloverError, match="rolling_shape must be one of"):
        RolloverNode(rolling_shape="flat")


def test_the_rolling_shape_and_update_parameters_set_the_estimators(
        ros_env: dict[str, str]) -> None:
    from fit.online import ROLLING_SHAPES, UPDATE_S, rolling_shape
    from rollover_ros.node import RolloverNode

    for name in ROLLING_SHAPES:
        node = RolloverNode(rolling_shape=name)
        try:
            assert node._estimator.tuning == rolling_shape(name)
            assert node._estimator.cfg.update_s == UPDATE_S
        finally:
            node.destroy_node()
    assert rolling_shape("paper") != rolling_shape("physics")
    node = RolloverNode(update_s=0.02)
    try:
        assert node._estimator.cfg.update_s == 0.02
    finally:
        node.destroy_node()


def test_the_node_help_names_every_parameter(ros_env: dict[str, str]) -> None:
    import re

    from rollover_ros.commands.ros_cmd import NODE_DESCRIPTION
    from rollover_ros.node import RolloverNode

    listed = re.search(r"\(parameters: (.*?)\)\.", NODE_DESCRIPTION, re.S)
    assert listed is not None
    named = {part.strip() for part in listed.group(1).split(",")}
    node = RolloverNode()
    try:
        # less rclpy's own
        declared = set(node.list_parameters([], 1).names) - {
            "use_sim_time", "start_type_description_service"}
    finally:
        node.destroy_node()
    assert named == declared


def test_the_node_says_what_it_uses_and_warns_of_defaults(ros_env: dict[str, str]) -> None:
    node = subprocess.Popen([*ROLLOVER, "node", "-p", "r_m=1.2", "-p", "k_m=0.7", "-p",
                             "update_s=0.02"],
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    time.sleep(4.0)
    node.terminate()
    out = node.communicate(timeout=10)[0].decode()
    assert ("vehicle r = 1.200 m, k = 0.700 m, surface pavement, rolling shape physics, an "
            "estimate every 20 ms; roll rate /roll_rate") in out
    assert "default surface (not given)" in out and "default r_m" not in out
