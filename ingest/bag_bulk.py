"""The fixed-layout message types a bag is read for — ``sensor_msgs/msg/Imu``,
``geometry_msgs/msg/TwistStamped``, ``sensor_msgs/msg/NavSatFix``, ``can_msgs/msg/Frame`` —
read in bulk: the fields wanted taken out of N serialised messages with strided numpy views,
no Python object per message.

Every message of one topic with one frame id has one CDR layout: after the header (stamp,
frame id) each field sits at a fixed offset, aligned to its size (`Layout`, computed from the
field list of each type). A block of payloads is read this way only if every payload has that
size, the little-endian CDR encapsulation and the same frame id, and the first and last
messages read alike by rosbags' deserialiser; otherwise `bulk_fields` returns None and the
caller deserialises each message.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import numpy.typing as npt

from ingest import ros_types as rt

_CDR_LE = bytes([0, 1, 0, 0])
"""The encapsulation header of little-endian CDR."""

def _xyz(name: str, axes: str = "xyz") -> tuple[tuple[str, str, int], ...]:
    return tuple((f"{name}.{a}", "<f8", 1) for a in axes)


_AFTER_HEADER: Mapping[str, tuple[tuple[str, str, int], ...]] = {
    rt.IMU: (*_xyz("orientation", "xyzw"), ("orientation_covariance", "<f8", 9),
             *_xyz("angular_velocity"), ("angular_velocity_covariance", "<f8", 9),
             *_xyz("linear_acceleration"), ("linear_acceleration_covariance", "<f8", 9)),
    rt.TWIST_STAMPED: (*_xyz("twist.linear"), *_xyz("twist.angular")),
    rt.NAVSATFIX: (("status.status", "<i1", 1), ("status.service", "<u2", 1),
                   ("latitude", "<f8", 1), ("longitude", "<f8", 1), ("altitude", "<f8", 1),
                   ("position_covariance", "<f8", 9), ("position_covariance_type", "<u1", 1)),
    rt.CAN_FRAME: (("id", "<u4", 1), ("is_rtr", "<u1", 1), ("is_extended", "<u1", 1),
                   ("is_error", "<u1", 1), ("dlc", "<u1", 1), ("data", "<u1", 8)),
}
"""Each type's fields after its std_msgs/Header, in order: name, dtype, count."""

BULK_TYPES = tuple(_AFTER_HEADER)


@dataclass(frozen=True)
class Layout:
    """Where the fields of one message type with one frame id sit in its serialised form.

    Attributes:
        msgtype: the ROS 2 type name.
        head: the bytes every payload starts with after the stamp: the frame id's length and
            characters (with its NUL).
        size: bytes per message (a payload may carry up to 3 bytes of padding after them).
        offsets: field name → (byte offset in the payload, dtype, count).
    """

    msgtype: str
    head: bytes
    size: int
    offsets: Mapping[str, tuple[int, str, int]]

    @classmethod
    @cache
    def of(cls, msgtype: str, frame_id: str) -> Layout:
        """The layout of ``msgtype`` messages stamped with ``frame_id``. Raises KeyError for a
        type not in `BULK_TYPES`."""
        name = frame_id.encode("utf-8") + b"\0"
        head = len(name).to_bytes(4, "little") + name
        at = 8 + len(head)  # the body's offset: the stamp's 8 bytes, the frame id
        offsets: dict[str, tuple[int, str, int]] = {}
        for field, dtype, count in _AFTER_HEADER[msgtype]:
            width = np.dtype(dtype).itemsize
            at += -at % width  # CDR aligns a primitive to its size, from the body's start
            offsets[field] = (4 + at, dtype, count)
            at += width * count
        return cls(msgtype, head, 4 + at, offsets)

    def matches(self, payloads: npt.NDArray[np.uint8]) -> bool:
        """Whether every payload (rows) has this layout's size (up to 3 bytes of padding),
        little-endian CDR and this frame id."""
        width = payloads.shape[1]
        if not self.size <= width < self.size + 4:
            return False
        expected = np.frombuffer(_CDR_LE + bytes(8) + self.head, dtype=np.uint8)
        return bool((payloads[:, :4] == expected[:4]).all()
                    and (payloads[:, 12:12 + len(self.head)] == expected[12:]).all())

    def column(self, payloads: npt.NDArray[np.uint8], field: str) -> npt.NDArray[Any]:
        """One field of every payload: shape (N,), or (N, count) for an array field."""
        at, dtype, count = self.offsets[field]
        width = np.dtype(dtype).itemsize * count
        out = np.ascontiguousarray(payloads[:, at:at + width]).view(dtype)
        return out.ravel() if count == 1 else out.reshape(-1, count)

    def stamps_ns(self, payloads: npt.NDArray[np.uint8]) -> npt.NDArray[np.int64]:
        """Every payload's header stamp, int ns."""
        sec = np.ascontiguousarray(payloads[:, 4:8]).view("<i4").ravel().astype(np.int64)
        nsec = np.ascontiguousarray(payloads[:, 8:12]).view("<u4").ravel().astype(np.int64)
        return sec * 1_000_000_000 + nsec


def _value(msg: Any, field: str) -> Any:
    for part in field.split("."):
        msg = getattr(msg, part)
    return msg


def bulk_fields(msgtype: str, payloads: npt.NDArray[np.uint8], log_ns: npt.NDArray[np.int64],
                deserialize: Callable[[bytes], Any]
                ) -> tuple[npt.NDArray[np.int64], dict[str, npt.NDArray[Any]]] | None:
    """The stamps (integer ns: the header's, the log time where it is 0) and every field of N
    payloads of one type, shape (N, size); None where they cannot be read in bulk (see the
    module doc). ``deserialize`` is rosbags' for this topic: it reads the first and last
    message to check the layout against."""
    if msgtype not in _AFTER_HEADER or payloads.shape[0] == 0:
        return None
    first = deserialize(payloads[0].tobytes())
    layout = Layout.of(msgtype, str(first.header.frame_id))
    if not layout.matches(payloads):
        return None
    fields = {name: layout.column(payloads, name) for name in layout.offsets}
    for i, msg in ((0, first), (-1, deserialize(payloads[-1].tobytes()))):
        for name, column in fields.items():
            if not np.array_equal(np.asarray(column[i]), np.asarray(_value(msg, name)),
                                  equal_nan=column.dtype.kind == "f"):
                return None
        if rt.stamp_ns(msg) != int(layout.stamps_ns(payloads[[i]])[0]):
            return None
    stamp = layout.stamps_ns(payloads)
    return np.where(stamp != 0, stamp, log_ns).astype(np.int64), fields
