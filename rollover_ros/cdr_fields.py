"""The fields the node needs from serialized ``sensor_msgs/msg/Imu`` and ``can_msgs/msg/Frame``
messages, read straight from their CDR bytes (rclpy hands them over on a ``raw=True``
subscription) instead of building the Python message: for an Imu 0.6 µs instead of 18 µs per
message here (medians of one run, `bench/bench_node.py`), which lets the node keep up with a
10 kHz roll-rate stream.

The layouts (ROS 2 CDR, XCDR1, alignment counted from after the 4-byte encapsulation header)
begin with ``header.stamp.sec`` int32, ``header.stamp.nanosec`` uint32, ``header.frame_id``
string (uint32 length including the terminating NUL, then the bytes). Then, for an Imu, aligned
to 8, ``orientation`` (4 float64), ``orientation_covariance`` (9 float64) and
``angular_velocity`` (x, y, z float64); for a Frame, aligned to 4, ``id`` uint32, ``is_rtr``,
``is_extended``, ``is_error`` (bool, one byte each), ``dlc`` uint8 and ``data`` (8 uint8, a
fixed array: no length).
"""

from __future__ import annotations

import struct

from fit.errors import RolloverError


class CdrError(RolloverError, ValueError):
    """Bytes that are not the CDR encoding of the message they were received as."""


_HEADER = 4
_LITTLE = {b"\x00\x01", b"\x00\x03"}  # CDR_LE, PL_CDR_LE
_BIG = {b"\x00\x00", b"\x00\x02"}
_AFTER_STRING_TO_RATE_X = 4 * 8 + 9 * 8  # orientation, orientation_covariance


def _endian(buf: bytes | bytearray | memoryview) -> str:
    kind = bytes(buf[:2])
    if kind in _LITTLE:
        return "<"
    if kind in _BIG:
        return ">"
    raise CdrError(f"not a CDR message (encapsulation {kind.hex() or 'missing'})")


def _header(buf: bytes | bytearray | memoryview, end: str) -> tuple[float, int]:
    """(header stamp, s; the offset just past ``header.frame_id``, counted from after the
    encapsulation, before any alignment). Raises struct.error when too short."""
    sec, nanosec, length = struct.unpack_from(end + "iII", buf, _HEADER)
    return sec + 1e-9 * nanosec, 12 + length


def imu_stamp_and_roll_rate(buf: bytes | bytearray | memoryview) -> tuple[float, float]:
    """(header stamp, s; angular_velocity.x, rad/s) of a serialized sensor_msgs/msg/Imu.

    Raises:
        CdrError: the bytes are not a CDR-encoded Imu (unknown encapsulation, too short).
    """
    end = _endian(buf)
    try:
        stamp, past = _header(buf, end)
        body = (past + 7) & ~7  # aligned to 8
        (rate_x,) = struct.unpack_from(end + "d", buf, _HEADER + body + _AFTER_STRING_TO_RATE_X)
    except struct.error as exc:
        raise CdrError(f"a serialized Imu of {len(buf)} bytes is too short: {exc}") from exc
    return stamp, rate_x


def frame_fields(buf: bytes | bytearray | memoryview) -> tuple[float, int, bytes]:
    """(header stamp, s; id; the first dlc bytes of data) of a serialized can_msgs/msg/Frame.

    Raises:
        CdrError: the bytes are not a CDR-encoded Frame (unknown encapsulation, too short, a
            dlc over 8).
    """
    end = _endian(buf)
    try:
        stamp, past = _header(buf, end)
        body = (past + 3) & ~3  # aligned to 4
        frame_id, _, _, _, dlc = struct.unpack_from(end + "I???B", buf, _HEADER + body)
        start = _HEADER + body + 8
        data = bytes(buf[start:start + 8])
    except struct.error as exc:
        raise CdrError(f"a serialized Frame of {len(buf)} bytes is too short: {exc}") from exc
    if len(data) < 8:
        raise CdrError(f"a serialized Frame of {len(buf)} bytes is too short for its data")
    if dlc > 8:
        raise CdrError(f"a CAN frame with dlc {dlc} (at most 8)")
    return stamp, frame_id, data[:dlc]
