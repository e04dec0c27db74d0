"""Fixed-size ROS 2 messages in bulk: CDR payloads of one stamped scalar per message, built
from a byte template with numpy and read back with strided views, no Python object per message.

A `Template` is one message serialised by rosbags with sentinel values; the sentinels' byte
offsets say where the stamp (``header.stamp.sec``, ``nanosec``) and the value (a float64 field)
sit. `Template.payloads` copies the template N times and writes stamps and values in; the
result is byte for byte what rosbags' ``serialize_cdr`` gives for each message (`Template.of`
checks that on a second message). `Template.fields` reads stamps and values out of N payloads
of the template's size.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ingest.errors import IngestError

_SENTINEL_SEC = 1_234_567_891
_SENTINEL_NSEC = 987_654_321
_SENTINEL_VALUE = -1.234_567_890_123_456_7e-300


def find_field(payload: bytes, needle: bytes, what: str) -> int:
    """The byte offset of a sentinel value's bytes in a serialised message, which must hold
    them at one place.

    Raises:
        IngestError: they are nowhere or at more than one place.
    """
    at = payload.find(needle)
    if at < 0 or payload.find(needle, at + 1) >= 0:
        raise IngestError(f"CDR template: the {what} is not at one place in the payload")
    return at


def patched(payload: bytes, columns: list[tuple[int, npt.NDArray[Any]]]) -> npt.NDArray[np.uint8]:
    """N copies of a serialised message, shape (N, size), with each column (N values of a
    little-endian dtype) written at its byte offset."""
    n = columns[0][1].shape[0] if columns else 0
    out = np.empty((n, len(payload)), dtype=np.uint8)
    out[:] = np.frombuffer(payload, dtype=np.uint8)
    for at, col in columns:
        width = col.dtype.itemsize
        out[:, at:at + width] = np.ascontiguousarray(col).view(np.uint8).reshape(n, width)
    return out


def stamp_columns(t_ns: npt.NDArray[np.int64], what: str
                  ) -> tuple[npt.NDArray[Any], npt.NDArray[Any]]:
    """Stamps (int ns) as the seconds (int32) and nanoseconds (uint32) of builtin
    Time, little-endian.

    Raises:
        IngestError: a stamp before 0 ns or beyond 2³¹ s.
    """
    t = np.asarray(t_ns, dtype=np.int64)
    if t.size and (t.min() < 0 or t.max() >= 2**31 * 1_000_000_000):
        raise IngestError(f"{what}: a stamp is outside 0 … 2³¹ s")
    sec, nsec = np.divmod(t, 1_000_000_000)
    return sec.astype("<i4"), nsec.astype("<u4")


def stacked(raws: list[bytes]) -> npt.NDArray[np.uint8] | None:
    """Serialised messages of one size as one block, shape (N, size); None when their sizes
    differ (they cannot be read with one template) or there are none."""
    if not raws or any(len(raw) != len(raws[0]) for raw in raws):
        return None
    return np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), -1)


@dataclass(frozen=True)
class Template:
    """One fixed-size message type with one stamped float64 value.

    Attributes:
        msgtype: the ROS 2 type name (``sensor_msgs/msg/Imu``).
        payload: a serialised message (CDR with its 4-byte encapsulation header).
        sec_at, nsec_at, value_at: byte offsets of the stamp's seconds (int32), nanoseconds
            (uint32) and the value (float64), little-endian.
    """

    msgtype: str
    payload: bytes
    sec_at: int
    nsec_at: int
    value_at: int

    @property
    def size(self) -> int:
        """Bytes per message."""
        return len(self.payload)

    @classmethod
    def of(cls, msgtype: str, make: Callable[[int, float], Any],
           serialize: Callable[[Any, str], bytes | memoryview]) -> Template:
        """The template of messages ``make(t_ns, value)``, serialised by ``serialize``.

        Raises:
            IngestError: the message is not fixed-size in the stamp and value, or the bulk
                payload of a test message differs from the serialiser's.
        """
        t_ns = _SENTINEL_SEC * 1_000_000_000 + _SENTINEL_NSEC
        payload = bytes(serialize(make(t_ns, _SENTINEL_VALUE), msgtype))
        template = cls(msgtype, payload,
                       find_field(payload, struct.pack("<i", _SENTINEL_SEC), "stamp's seconds"),
                       find_field(payload, struct.pack("<I", _SENTINEL_NSEC), "nanoseconds"),
                       find_field(payload, struct.pack("<d", _SENTINEL_VALUE), "value"))
        probe_t, probe_v = 1_700_000_123_456_789_012, 3.25
        probe = bytes(serialize(make(probe_t, probe_v), msgtype))
        bulk = template.payloads(np.array([probe_t]), np.array([probe_v]))
        if bulk.tobytes() != probe:
            raise IngestError(f"CDR template of {msgtype}: bulk payload differs from rosbags'")
        return template

    def payloads(self, t_ns: npt.NDArray[np.int64], values: npt.NDArray[np.float64]
                 ) -> npt.NDArray[np.uint8]:
        """N payloads, shape (N, size): the template with each stamp (int ns, ≥ 0) and value.

        Raises:
            IngestError: a stamp before 0 ns or beyond 2³¹ s.
        """
        sec, nsec = stamp_columns(t_ns, self.msgtype)
        return patched(self.payload, [(self.sec_at, sec), (self.nsec_at, nsec),
                                      (self.value_at, np.asarray(values, dtype="<f8"))])

    def fields(self, payloads: npt.NDArray[np.uint8]
               ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """Stamps (int ns) and values of N payloads of this template's size, shape (N, size)."""
        def column(at: int, dtype: str) -> npt.NDArray[Any]:
            width = np.dtype(dtype).itemsize
            return np.ascontiguousarray(payloads[:, at:at + width]).view(dtype).ravel()

        sec = column(self.sec_at, "<i4").astype(np.int64)
        nsec = column(self.nsec_at, "<u4").astype(np.int64)
        return sec * 1_000_000_000 + nsec, column(self.value_at, "<f8").astype(np.float64)
