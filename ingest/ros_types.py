"""The ROS 2 message types the project reads and writes, in one rosbags typestore.

Standard types come from rosbags' Kilted store; ``can_msgs/msg/Frame`` (the ros2_socketcan
layout) is registered from its message definition, so CAN frames recorded by ros2_socketcan
deserialise without a ROS install.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

CAN_FRAME = "can_msgs/msg/Frame"
CAN_FRAME_MSG = """\
std_msgs/Header header
uint32 id
bool is_rtr
bool is_extended
bool is_error
uint8 dlc
uint8[8] data
"""

IMU = "sensor_msgs/msg/Imu"
NAVSATFIX = "sensor_msgs/msg/NavSatFix"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"


ESTIMATE = "rollover_msgs/msg/RolloverEstimate"
FLAGGED_RUN = "rollover_msgs/msg/FlaggedRun"
ROLLOVER_EVENT = "rollover_msgs/msg/RolloverEvent"
ROLLOVER_MSGS = (ESTIMATE, FLAGGED_RUN, ROLLOVER_EVENT)


def msg_text(msgtype: str) -> str:
    """The definition of one of `ROLLOVER_MSGS` (a copy of the interface package's
    ``rollover_msgs/msg/<Name>.msg``, shipped with the Python package)."""
    from importlib import resources

    name = msgtype.rsplit("/", 1)[-1]
    return resources.files("rollover_ros").joinpath("msg", f"{name}.msg").read_text(
        encoding="utf-8")


@cache
def typestore() -> Typestore:
    """The Kilted typestore with can_msgs/msg/Frame and the rollover_msgs types."""
    store = get_typestore(Stores.ROS2_KILTED)
    store.register(get_types_from_msg(CAN_FRAME_MSG, CAN_FRAME))
    for msgtype in ROLLOVER_MSGS:
        store.register(get_types_from_msg(msg_text(msgtype), msgtype))
    return store


def stamp_ns(msg: Any) -> int:
    """A message's header stamp in ns (0 if unset)."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def stamp(t_ns: int) -> Any:
    """A builtin_interfaces/Time at ``t_ns``."""
    return typestore().types["builtin_interfaces/msg/Time"](
        sec=int(t_ns // 1_000_000_000), nanosec=int(t_ns % 1_000_000_000))


def header(t_ns: int, frame_id: str) -> Any:
    """A std_msgs/Header at ``t_ns``."""
    return typestore().types["std_msgs/msg/Header"](stamp=stamp(t_ns), frame_id=frame_id)


def vector3(x: float, y: float = 0.0, z: float = 0.0) -> Any:
    """A geometry_msgs/Vector3."""
    return typestore().types["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def imu(t_ns: int, roll_rate_rad_s: float, frame_id: str = "base_link") -> Any:
    """A sensor_msgs/Imu carrying only a roll rate (REP 103 x axis, rad/s): orientation and
    linear acceleration marked unknown (covariance[0] = −1, REP 145)."""
    ts = typestore()
    unknown = np.zeros(9, dtype=np.float64)
    unknown[0] = -1.0
    return ts.types[IMU](
        header=header(t_ns, frame_id),
        orientation=ts.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=unknown.copy(),
        angular_velocity=vector3(roll_rate_rad_s),
        angular_velocity_covariance=np.zeros(9, dtype=np.float64),
        linear_acceleration=vector3(0.0),
        linear_acceleration_covariance=unknown.copy(),
    )
