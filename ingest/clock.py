"""The record's clock: times in float seconds from an integer-nanosecond origin.

A record's times (``Channel.t_s``, the event times) are seconds from its origin,
``clock_origin_ns``: the stamp of t = 0 on the inputs' clock, in integer ns. Inputs stamped in
integer ns (ROS bags, MCAP) are read relative to the whole second at or before their first
stamp, so that a float second holds them to far below 1 ns and `ingest.mcap_record` writes back
the very integers read. Inputs on an absolute clock given in float seconds (CAN logs, NMEA,
video folders with ``clock_origin_s``) are moved to such an origin too (`rebased`): a channel
whose times all lie within the float parse's error of whole µs is put back on them (a log
written to the µs), other times keep the precision the parse gave them (0.24 µs at today's
POSIX times).
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from ingest.part import Part

NS_PER_S = 1_000_000_000

ABSOLUTE_CLOCK_S = float(2**22)
"""Times beyond this (about 48.5 days) are on an absolute clock (POSIX time): there a float64
second no longer resolves 1 ns. No test's own clock runs that long."""


def origin_utc(origin_ns: int) -> str:
    """A POSIX stamp (integer ns) as UTC date and time, to the second."""
    when = dt.datetime.fromtimestamp(origin_ns // NS_PER_S, dt.UTC)
    return when.strftime("%Y-%m-%d %H:%M:%S UTC")


def whole_second_ns(stamp_ns: int) -> int:
    """The whole second at or before an integer-ns stamp, ns."""
    return (stamp_ns // NS_PER_S) * NS_PER_S


def seconds_from(stamps_ns: npt.NDArray[np.int64], origin_ns: int) -> npt.NDArray[np.float64]:
    """Integer-ns stamps as float seconds from ``origin_ns`` (exact to the float's
    resolution: the difference is taken in integers)."""
    out: npt.NDArray[np.float64] = (np.asarray(stamps_ns, dtype=np.int64) - origin_ns) / 1e9
    return out


def _times(part: Part) -> Iterable[float]:
    for ch in part.channels.values():
        if ch.t_s.size:
            yield float(ch.t_s[0])
            yield float(ch.t_s[-1])
    if part.first_contact_s is not None:
        yield part.first_contact_s
    if part.roll_initiation is not None:
        yield part.roll_initiation.t_s


def shifted(part: Part, delta_s: float, origin_ns: int) -> Part:
    """The part with every time moved by ``delta_s`` (s) and its origin set to
    ``origin_ns``."""
    if delta_s == 0.0:
        return dataclasses.replace(part, clock_origin_ns=origin_ns)
    channels = {name: dataclasses.replace(ch, t_s=ch.t_s + delta_s)
                for name, ch in part.channels.items()}
    ri = part.roll_initiation
    return dataclasses.replace(
        part, channels=channels, clock_origin_ns=origin_ns,
        first_contact_s=None if part.first_contact_s is None else part.first_contact_s + delta_s,
        roll_initiation=None if ri is None else dataclasses.replace(ri, t_s=ri.t_s + delta_s))


def rebased(part: Part) -> Part:
    """A part on an absolute clock in float seconds (origin 0, times past `ABSOLUTE_CLOCK_S`)
    moved to the whole second at or before its first time, each channel's times put back on
    the µs grid where they all lie within the float's error of it (`on_us_grid`); any other
    part as it is."""
    times = list(_times(part))
    if part.clock_origin_ns or not times or max(abs(t) for t in times) < ABSOLUTE_CLOCK_S:
        return part
    origin_s = math.floor(min(times))
    moved = shifted(part, -float(origin_s), origin_s * NS_PER_S)
    error_s = math.ulp(max(abs(t) for t in times))
    channels = {name: dataclasses.replace(ch, t_s=on_us_grid(ch.t_s, error_s))
                for name, ch in moved.channels.items()}
    return dataclasses.replace(moved, channels=channels)


def on_us_grid(t_s: npt.NDArray[np.float64], error_s: float) -> npt.NDArray[np.float64]:
    """Times put on the whole microseconds where every one lies within ``error_s`` (the float
    parse's error, s) of one: a log written to the µs (candump, ASC, BLF) read as float POSIX
    seconds, whose µs the parse moved by up to 0.24 µs; else (also where the error is too
    large to tell the µs apart: POSIX times past 2³¹ s) the times as they are."""
    if t_s.size < 2 or error_s >= 0.25e-6:
        return t_s
    us = np.round(t_s * 1e6) / 1e6
    return us if float(np.max(np.abs(t_s - us))) <= error_s else t_s


def common_origin(parts: Sequence[Part]) -> list[Part]:
    """The parts on one origin: the earliest non-zero origin of the parts with times (0 if
    none has one); the others' times moved onto it (exactly: by an integer difference)."""
    timed = {id(p) for p in parts if any(True for _ in _times(p))}
    origins = [p.clock_origin_ns for p in parts if id(p) in timed and p.clock_origin_ns]
    origin = min(origins) if origins else 0
    return [p if p.clock_origin_ns == origin or id(p) not in timed
            else shifted(p, (p.clock_origin_ns - origin) / 1e9, origin) for p in parts]


def given_time_s(t_s: float, origin_ns: int) -> float:
    """A time given by the user (``--trip-time``) on the record's clock: as it is, or, past
    `ABSOLUTE_CLOCK_S`, a time on the inputs' absolute clock moved to the record's origin."""
    if abs(t_s) < ABSOLUTE_CLOCK_S or not origin_ns:
        return t_s
    return t_s - origin_ns / 1e9
