"""The ROS 2 node: messages in, plain data to `fit.online.OnlineEstimator`, estimates out.

Subscribes (sensor-data QoS): roll rate ``sensor_msgs/msg/Imu`` (``angular_velocity.x``,
REP 103), CAN frames ``can_msgs/msg/Frame`` decoded with the DBC, GPS
``sensor_msgs/msg/NavSatFix`` (fix status) and ``geometry_msgs/msg/TwistStamped`` (speed),
roll angles ``geometry_msgs/msg/Vector3Stamped`` (``vector.x``, rad, total) and CG
distances ``geometry_msgs/msg/PointStamped`` (``point.x``, m from the trip point), as the
bags carry them (`ingest.mcap_record`); or reads a CAN bus directly through python-can.
Publishes ``rollover_msgs/msg/RolloverEstimate`` on ``/rollover/estimate`` at every update
and ``diagnostic_msgs/msg/DiagnosticArray`` on ``/diagnostics`` once a second. All the
estimating is in `fit.online`; this module only converts.
"""

from __future__ import annotations

import gc
import math
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import rclpy
from can_msgs.msg import Frame
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, TwistStamped, Vector3Stamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from rollover_msgs.msg import RolloverEstimate
from sensor_msgs.msg import Imu, NavSatFix

from fit.errors import RolloverError
from fit.model.units import deg_to_rad
from fit.online import (
    ASSUMED_V0_M_S,
    Estimate,
    OnlineConfig,
    OnlineEstimator,
    rolling_shape,
)
from ingest.can_decode import FrameDecoder, frame_decoder
from ingest.replay import STREAMS
from ingest.signal_map import SignalMap, load_signal_map
from rollover_ros.cdr_fields import frame_fields, imu_stamp_and_roll_rate
from rollover_ros.estimate_msg import estimate_fields
from rollover_ros.node_params import check_parameters, declare_parameters, typed_value

ROLL_RATE, GPS_SPEED = STREAMS.index("roll_rate"), STREAMS.index("gps_speed")
ROLL_ANGLE, DISTANCE = STREAMS.index("roll_angle"), STREAMS.index("distance")
PushObserver = Callable[[OnlineEstimator, float, int, float, Sequence[Estimate]], object]
"""What the node calls after each sample: the estimator, the sample's time (s), stream
(`ingest.replay.STREAMS`) and value, and the estimates it completed."""


def _stamp_s(msg: Any) -> float:
    return float(msg.header.stamp.sec) + 1e-9 * float(msg.header.stamp.nanosec)


class RolloverNode(Node):
    """Phase and rest predictions of a rollover, live."""

    def __init__(self, **overrides: Any) -> None:
        super().__init__("rollover_estimator")
        declare_parameters(self)
        self.add_on_set_parameters_callback(check_parameters)
        for name, value in overrides.items():
            typed = typed_value(self, name, value)
            result = self.set_parameters([Parameter(name, value=typed)])[0]
            if not result.successful:
                raise RolloverError(f"parameter {name} = {value!r}: {result.reason}")
        self._lock = threading.Lock()
        self._estimator = self._new_estimator()
        self._signal_map = self._load_map()
        # per frame id, the channels decoded from it, each decoder built once
        self._decoders: dict[int, list[tuple[str, FrameDecoder]]] = {}
        for spec in (self._signal_map.specs if self._signal_map is not None else ()):
            self._decoders.setdefault(spec.message.frame_id, []).append(
                (spec.channel, frame_decoder(spec)))
        self._last_rate_wall: float | None = None
        self._gps_fix = True
        self._bad_frames = 0
        self._gps_at_limit = 0
        self._bad_imu = 0
        self.observe: PushObserver | None = None
        """Called with the estimator after each sample it is given, and the estimates that
        sample completed (the live view: the estimator keeps none)."""
        self.pub = self.create_publisher(RolloverEstimate, "/rollover/estimate",
                                         QoSProfile(depth=100))
        self.diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        gp = self.get_parameter
        # roll-rate samples: keep-last 2000 (2 s at 1 kHz), reliable: a reliable subscription
        # also hears best-effort (sensor-data) publishers, and loses nothing while the node
        # keeps up (1, 5 and 10 kHz, bench/bench_node.py)
        fast = QoSProfile(depth=2000)
        # raw: the fields used are read from the CDR bytes (rollover_ros/cdr_fields.py; an Imu
        # 18 µs → 0.6 µs, a CAN frame to a roll rate 21 µs → 1.5 µs)
        self.create_subscription(Imu, gp("roll_rate_topic").value, self._on_imu, fast,
                                 raw=True)
        self.create_subscription(Frame, gp("can_topic").value, self._on_frame, fast,
                                 raw=True)
        self.create_subscription(NavSatFix, gp("fix_topic").value, self._on_fix,
                                 qos_profile_sensor_data)
        self.create_subscription(TwistStamped, gp("twist_topic").value, self._on_twist,
                                 qos_profile_sensor_data)
        sparse = QoSProfile(depth=100)  # reliable: video angles and positions are few
        self.create_subscription(Vector3Stamped, gp("roll_angle_topic").value,
                                 self._on_angle, sparse)
        self.create_subscription(PointStamped, gp("distance_topic").value,
                                 self._on_distance, sparse)
        self.create_timer(1.0, self._publish_diagnostics)
        self._bus: Any = None
        self._notifier: Any = None
        if gp("can_interface").value:
            self._open_bus()
        self._say_setup(set(overrides))

    def _say_setup(self, given: set[str]) -> None:
        """Log which vehicle, surface and inputs the node uses; warn where any is a default."""
        gp = self.get_parameter
        log = self.get_logger()
        vehicle = f"r = {gp('r_m').value:.3f} m, k = {gp('k_m').value:.3f} m"
        defaults = [name for name in ("r_m", "k_m", "surface") if name not in given]
        dbc = gp("dbc").value or gp("signal_map").value
        can = (f"CAN frames {gp('can_topic').value} (DBC {dbc})" if self._signal_map is not None
               else f"CAN frames {gp('can_topic').value} ignored (no dbc parameter)")
        bus = (f", CAN bus {gp('can_interface').value} {gp('can_channel').value}"
               if gp("can_interface").value else "")
        log.info(f"vehicle {vehicle}, surface {gp('surface').value}, rolling shape "
                 f"{gp('rolling_shape').value}, an estimate every "
                 f"{1e3 * float(gp('update_s').value):g} ms; roll rate "
                 f"{gp('roll_rate_topic').value} (Imu), {can}{bus}; GPS {gp('fix_topic').value}"
                 f", {gp('twist_topic').value}; roll angle {gp('roll_angle_topic').value}, "
                 f"distance {gp('distance_topic').value}")
        if defaults:
            log.warning(f"default {', '.join(defaults)} (not given): the predictions are for "
                        "that vehicle and surface; set them with -p NAME=VALUE or "
                        "--from-record")

    # ----- parameters ------------------------------------------------------------------
    def _opt(self, name: str) -> float | None:
        value = float(self.get_parameter(name).value)
        return None if math.isnan(value) else value

    def _new_estimator(self) -> OnlineEstimator:
        gp = self.get_parameter
        clip = float(gp("clip_limit_deg_s").value)
        return OnlineEstimator(OnlineConfig(
            r_m=float(gp("r_m").value), k_m=float(gp("k_m").value),
            surface=str(gp("surface").value), trip_s=self._opt("trip_time_s"),
            first_contact_s=self._opt("first_contact_s"), v0_m_s=self._opt("trip_speed_m_s"),
            omega0_rad_s=self._opt("trip_roll_rate_rad_s"),
            theta0_rad=self._opt("trip_roll_angle_rad"),
            angle_sd_rad=self._opt("angle_sd_rad"), position_sd_m=self._opt("position_sd_m"),
            clip_rad_s=deg_to_rad(clip) if clip > 0 else None,
            update_s=float(gp("update_s").value),
            tuning=rolling_shape(str(gp("rolling_shape").value))), keep_estimates=False)

    def _load_map(self) -> SignalMap | None:
        dbc, smap = self.get_parameter("dbc").value, self.get_parameter("signal_map").value
        if not dbc and not smap:
            return None
        return load_signal_map(smap or None, dbc or None)

    # ----- input -----------------------------------------------------------------------
    def _rate(self, t_s: float, rate: float, clipped: bool = False) -> None:
        self._sample(ROLL_RATE, t_s, rate, clipped)
        self._last_rate_wall = time.monotonic()

    def _sample(self, stream: int, t_s: float, value: float, clipped: bool = False) -> None:
        """A roll rate (``clipped``: at the sensor's range limit), roll angle or distance
        (`STREAMS`' number ``stream``) to the estimator; the estimates it completed are
        published."""
        with self._lock:
            est = self._estimator
            if stream == ROLL_RATE:
                estimates = est.push_roll_rate(t_s, value, clipped)
            elif stream == ROLL_ANGLE:
                estimates = est.push_roll_angle(t_s, value)
            else:
                estimates = est.push_position(t_s, value)
            if self.observe is not None:
                self.observe(est, t_s, stream, value, estimates)
        for e in estimates:
            self.pub.publish(to_message(e))

    def _on_imu(self, raw: bytes) -> None:
        try:
            t_s, rate = imu_stamp_and_roll_rate(raw)
        except ValueError:
            self._bad_imu += 1
            return
        self._rate(t_s, rate)

    def _on_frame(self, raw: bytes) -> None:
        try:
            t_s, frame_id, data = frame_fields(raw)
        except ValueError:
            self._bad_frames += 1
            return
        self._frame(t_s, frame_id, data)

    def _frame(self, t_s: float, frame_id: int, data: bytes) -> None:
        for channel, decode in self._decoders.get(frame_id, ()):
            decoded = decode(data)
            if decoded is None:
                self._bad_frames += 1
            elif channel == "roll_rate":  # at the DBC's range limit: a bound (clipped)
                self._rate(t_s, *decoded)
            elif channel == "gps_speed":
                if decoded[1]:  # at the range limit: the speed may be beyond it
                    self._gps_at_limit += 1
                else:
                    self._speed(t_s, decoded[0], True)

    def _on_angle(self, msg: Vector3Stamped) -> None:
        self._sample(ROLL_ANGLE, _stamp_s(msg), float(msg.vector.x))

    def _on_distance(self, msg: PointStamped) -> None:
        self._sample(DISTANCE, _stamp_s(msg), float(msg.point.x))

    def _on_fix(self, msg: NavSatFix) -> None:
        self._gps_fix = int(msg.status.status) >= 0

    def _on_twist(self, msg: TwistStamped) -> None:
        speed = float(np.hypot(msg.twist.linear.x, msg.twist.linear.y))
        self._speed(_stamp_s(msg), speed, self._gps_fix)

    def _speed(self, t_s: float, speed: float, fix: bool) -> None:
        with self._lock:
            self._estimator.push_gps_speed(t_s, speed, fix)
            if self.observe is not None:
                self.observe(self._estimator, t_s, GPS_SPEED, speed, ())

    def _open_bus(self) -> None:
        import can

        bus = can.Bus(interface=self.get_parameter("can_interface").value,
                      channel=self.get_parameter("can_channel").value or None)
        node = self

        class Listener(can.Listener):
            def on_message_received(self, msg: can.Message) -> None:
                if not (msg.is_error_frame or msg.is_remote_frame):
                    node._frame(float(msg.timestamp), int(msg.arbitration_id), bytes(msg.data))

        self._bus = bus
        self._notifier = can.Notifier(bus, [Listener()])

    def close(self) -> None:
        """Stop reading the CAN bus."""
        if self._notifier is not None:
            self._notifier.stop()
        if self._bus is not None:
            self._bus.shutdown()

    # ----- diagnostics -----------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        c = self._estimator.counters
        now = time.monotonic()
        status = DiagnosticStatus(name="rollover_estimator: roll rate",
                                  hardware_id="roll-rate sensor")
        problems = []
        if self._last_rate_wall is None:
            problems.append("no roll rate yet")
        elif now - self._last_rate_wall > float(self.get_parameter("stale_s").value):
            problems.append(f"stale: no roll rate for {now - self._last_rate_wall:.1f} s")
        if c.clipped:
            problems.append(f"clipped: {c.clipped} samples at the range limit (taken as "
                            "bounds)")
        if c.stuck:
            problems.append(f"dead: {c.stuck} stuck samples")
        if c.nonfinite:
            problems.append(f"{c.nonfinite} NaN/inf samples")
        if c.impossible:
            problems.append(f"{c.impossible} samples beyond what a vehicle can do")
        if c.out_of_order or c.duplicate:
            problems.append(f"{c.out_of_order} out-of-order and {c.duplicate} duplicated "
                            "stamps")
        if c.time_jump:
            problems.append(f"{c.time_jump} stamps far ahead of the clock or behind their "
                            "stream")
        if c.restart:
            problems.append(f"started over {c.restart} time(s): the stamps went back and "
                            "stayed back (a bag played again?)")
        if c.outlier:
            problems.append(f"{c.outlier} samples far from the predicted")
        if self._bad_frames:
            problems.append(f"{self._bad_frames} CAN frames of the wrong length")
        if self._bad_imu:
            problems.append(f"{self._bad_imu} Imu messages that could not be read")
        status.level = DiagnosticStatus.WARN if problems else DiagnosticStatus.OK
        status.message = "; ".join(problems) or "ok"
        status.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("clipped", c.clipped), ("stuck", c.stuck), ("nonfinite", c.nonfinite),
            ("impossible", c.impossible),
            ("out_of_order", c.out_of_order), ("duplicate", c.duplicate),
            ("bad_frames", self._bad_frames), ("bad_imu", self._bad_imu),
            ("phase", self._estimator.phase.name),
            ("time_jump", c.time_jump), ("restart", c.restart), ("outlier", c.outlier),
            ("samples", self._estimator.samples))]
        gps = DiagnosticStatus(name="rollover_estimator: GPS", hardware_id="GPS")
        gps_problems = []
        if not self._gps_fix or c.gps_no_fix:
            gps_problems.append(f"no GPS fix ({c.gps_no_fix} samples without)")
        if self._gps_at_limit:
            gps_problems.append(f"{self._gps_at_limit} CAN GPS speeds at the signal's range "
                                "limit, left out (the speed may be beyond it)")
        if self._estimator.trip_speed_assumed:
            gps_problems.append("no trip speed (none given, no GPS speed before trip): "
                                f"predictions assume {ASSUMED_V0_M_S:.1f} m/s")
        gps.level = DiagnosticStatus.WARN if gps_problems else DiagnosticStatus.OK
        gps.message = "; ".join(gps_problems) or "ok"
        gps.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("no_fix", c.gps_no_fix), ("at_range_limit", self._gps_at_limit))]
        arr = DiagnosticArray(status=[status, gps])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag.publish(arr)


def to_message(est: Estimate) -> RolloverEstimate:
    """A RolloverEstimate message from an estimate."""
    msg = RolloverEstimate(**estimate_fields(est))
    t_ns = round(est.t_s * 1e9)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    msg.header.frame_id = "base_link"
    return msg


def spin(node: RolloverNode) -> None:
    """Spin the node on rclpy's EventsExecutor, in this (the main) thread: the single-threaded
    executor tops out near 5 kHz of small messages here. (Spun from another thread, the
    EventsExecutor delivered nothing in these wheels; spin_once in the main thread does.)"""
    from rclpy.experimental.events_executor import EventsExecutor

    executor = EventsExecutor()
    executor.add_node(node)
    # Everything built so far (modules, the node, the estimator) lives as long as the node:
    # moved out of the collector's reach, a full collection no longer walks its ~10⁵ objects
    # (a 50 ms pause in the middle of a 10 kHz stream here).
    gc.freeze()
    try:
        while rclpy.ok():
            try:
                executor.spin_once(timeout_sec=0.1)
            except Exception:
                if rclpy.ok():
                    raise
                # shut down (SIGTERM, SIGINT) while a callback published: its publisher's
                # context is gone, which is no error of ours
                break
    finally:
        executor.remove_node(node)


def main(overrides: dict[str, Any] | None = None) -> None:
    """Run the node until interrupted."""
    rclpy.init()
    node = RolloverNode(**(overrides or {}))
    from rclpy.executors import ExternalShutdownException

    try:
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.close()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
