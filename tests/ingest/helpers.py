"""Test data for the ingest tests: CAN frames encoded with cantools, written with python-can."""

from __future__ import annotations

from pathlib import Path

import can
import numpy as np
import numpy.typing as npt
from cantools.database.can import Message

from ingest.signal_map import load_dbc

T0 = 1_700_000_000.0
"""Start of the test logs, POSIX s."""


def source_clock_s(t_s: object, origin_ns: int) -> npt.NDArray[np.float64]:
    """Record times (s from the record's clock origin) on the inputs' clock, s (float:
    to about 0.1 µs at POSIX times)."""
    return np.asarray(t_s, dtype=np.float64) + origin_ns / 1e9


def stamps_ns(t_s: npt.NDArray[np.float64], origin_ns: int) -> list[int]:
    """Record times as the integer-ns stamps they stand for."""
    out: list[int] = (origin_ns + np.round(t_s * 1e9).astype(np.int64)).tolist()
    return out


def roll_rate_profile_deg_s(t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """A rollover-like roll rate: rises to 600 deg/s at 1.5 s, falls to 0 at 5 s."""
    up = np.clip(t, 0, 1.5) / 1.5 * 600.0
    down = np.clip(t - 1.5, 0, 3.5) / 3.5 * 600.0
    return np.asarray(up - down, dtype=np.float64)


def rr3k_messages(n: int = 2000, rate_hz: float = 1000.0, *, noise_deg_s: float = 1.0,
                  fail_at: int | None = None, drop: tuple[int, ...] = (), seed: int = 1
                  ) -> list[can.Message]:
    """RR3K frames: roll rate profile + noise; from ``fail_at`` on, status SENSOR_FAULT and a
    value stuck at 0; frames with index in ``drop`` left out (the counter shows the gap)."""
    db, _ = load_dbc("rr3k")
    msg = db.get_message_by_name("RollRate")
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    rate = roll_rate_profile_deg_s(t) + rng.normal(0, noise_deg_s, n)
    out = []
    for i in range(n):
        failed = fail_at is not None and i >= fail_at
        data = msg.encode({"RollRate": 0.0 if failed else round(float(rate[i]), 1),
                           "PitchRate": 0.0, "YawRate": 0.0, "Status": 3 if failed else 0,
                           "Counter": i % 256})
        if i not in drop:
            out.append(can.Message(timestamp=T0 + t[i], arbitration_id=msg.frame_id,
                                   is_extended_id=False, data=data, channel=1))
    return out


def oxts_messages(n: int = 2000, rate_hz: float = 100.0, seed: int = 2) -> list[can.Message]:
    """OxTS RateVehicle frames; the roll rate clips at ±327.67 deg/s (raw saturated)."""
    db, _ = load_dbc("oxts")
    msg = db.get_message_by_name("RateVehicle")
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    rate = np.clip(roll_rate_profile_deg_s(t) + rng.normal(0, 0.3, n), -327.68, 327.67)
    return [can.Message(timestamp=T0 + t[i], arbitration_id=msg.frame_id, is_extended_id=False,
                        data=msg.encode({"AngRateX": round(float(rate[i]), 2), "AngRateY": 0.0,
                                         "AngRateZ": 0.0}), channel=1)
            for i in range(n)]


WRITERS = {".log": can.CanutilsLogWriter, ".asc": can.ASCWriter, ".blf": can.BLFWriter,
           ".trc": can.TRCWriter}


def write_log(path: Path, messages: list[can.Message]) -> Path:
    """Write messages with python-can's own writer for the suffix of ``path``."""
    with WRITERS[path.suffix](path) as writer:
        for m in messages:
            writer.on_message_received(m)
    return path


def decoded(msg: Message, data: bytes | bytearray, *, scaling: bool = True
            ) -> dict[str, float]:
    """cantools' own per-frame decode of one message, numbers only."""
    values = msg.decode(bytes(data), decode_choices=False, scaling=scaling)
    assert isinstance(values, dict)
    return {k: float(v) for k, v in values.items()}  # type: ignore[arg-type]


def decoded_roll_rate(dbc: str, signal: str, messages: list[can.Message]) -> list[float]:
    """One signal of each message decoded by cantools (for comparison with our decoder)."""
    db, _ = load_dbc(dbc)
    return [decoded(db.get_message_by_frame_id(m.arbitration_id), m.data)[signal]
            for m in messages]
