"""The node's Imu and CAN frame readers from CDR bytes agree with rclpy's own serializer."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu

from rollover_ros.cdr_fields import frame_fields, imu_stamp_and_roll_rate


@pytest.mark.parametrize("frame_id", ["", "a", "imu", "imu_link", "base_link/roll_rate_sensor"])
def test_stamp_and_roll_rate_as_rclpy_serializes_them(frame_id: str) -> None:
    rng = np.random.default_rng(len(frame_id))
    for _ in range(20):
        msg = Imu()
        msg.header.frame_id = frame_id
        msg.header.stamp.sec = int(rng.integers(0, 2**31 - 1))
        msg.header.stamp.nanosec = int(rng.integers(0, 10**9))
        msg.orientation.w = float(rng.normal())
        msg.angular_velocity.x = float(rng.normal(0, 10))
        msg.angular_velocity.y = float(rng.normal(0, 10))  # not read: must not leak in
        t_s, rate = imu_stamp_and_roll_rate(serialize_message(msg))
        assert rate == msg.angular_velocity.x
        assert t_s == msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def test_bytes_that_are_not_an_imu_raise_value_error() -> None:
    good = serialize_message(Imu())
    for bad in (b"", b"\x07\x07\x00\x00" + good[4:], good[:40]):
        with pytest.raises(ValueError, match=r"CDR|too short"):
            imu_stamp_and_roll_rate(bad)


@pytest.mark.parametrize("frame_id", ["", "a", "can0", "vehicle/can_bus_0"])
@pytest.mark.parametrize("dlc", [0, 3, 8])
def test_frame_fields_as_rclpy_serializes_them(frame_id: str, dlc: int) -> None:
    from can_msgs.msg import Frame

    rng = np.random.default_rng(dlc + len(frame_id))
    for _ in range(10):
        msg = Frame()
        msg.header.frame_id = frame_id
        msg.header.stamp.sec = int(rng.integers(0, 2**31 - 1))
        msg.header.stamp.nanosec = int(rng.integers(0, 10**9))
        msg.id = int(rng.integers(0, 2**29))
        msg.is_extended = bool(rng.integers(0, 2))
        msg.dlc = dlc
        msg.data = rng.integers(0, 256, 8).astype(np.uint8)
        t_s, frame_id_read, data = frame_fields(serialize_message(msg))
        assert frame_id_read == msg.id
        assert data == bytes(bytearray(msg.data))[:dlc]
        assert t_s == msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def test_bytes_that_are_not_a_frame_raise_value_error() -> None:
    from can_msgs.msg import Frame

    good = serialize_message(Frame())
    too_long = Frame()
    too_long.dlc = 9  # a classic CAN frame has at most 8 data bytes
    for bad in (b"", b"\x07\x07\x00\x00" + good[4:], good[:-3],
                serialize_message(too_long)):
        with pytest.raises(ValueError, match=r"CDR|too short|dlc"):
            frame_fields(bad)
