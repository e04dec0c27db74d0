"""The test record: one rollover test's data, as the fitter and the node consume it.

Frozen dataclasses with numpy arrays, SI units inside. Times are seconds on the record's clock:
absolute POSIX time where the instruments gave it (CAN, GPS, bags), or seconds from roll
initiation for tabular video analysis. Every event time is on the same clock.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import IntFlag

import numpy as np
import numpy.typing as npt

from fit.model.vehicle import Vehicle
from ingest.errors import IngestError

FloatArray = npt.NDArray[np.float64]
FlagArray = npt.NDArray[np.uint8]


class SampleFlag(IntFlag):
    """Why a sample is not to be trusted (bits; 0 = good). `UNUSABLE` samples are left out of
    fits; `DROPOUT` only says that samples are missing before this one."""

    CLIPPED = 1
    """At the signal's range limit: the true value may be larger."""
    STUCK = 2
    """Part of a run of identical values: a stuck or dead sensor."""
    DROPOUT = 4
    """Frames are missing before this sample (counter gap or time gap)."""
    FAULT = 8
    """The sensor's own status field reports a fault."""
    IMPLAUSIBLE = 16
    """A jump no vehicle makes between two samples: garbage."""
    NO_FIX = 32
    """GPS without a valid fix."""
    AFTER_TRIP = 64
    """GPS speed after roll initiation: the antenna rotates, this is not CG speed."""
    NONFINITE = 128
    """NaN or infinite value in the input."""


UNUSABLE = ~SampleFlag.DROPOUT & 0xFF
"""Every flag that makes a sample unusable."""

CHANNEL_UNITS = {
    "roll_rate": "rad/s",
    "roll_angle": "rad",
    "distance": "m",
    "speed": "m/s",
    "gps_speed": "m/s",
}
"""The record's channels and their SI units."""

MAGNITUDE_CHANNELS = ("distance", "speed", "gps_speed")
"""The channels whose true values are never below 0 (a speed over ground, a distance from the
trip point): an end of a signal's range at 0 is their floor, not a saturation
(`ingest.can_decode.range_limits`). A signed encoding of one (a forward velocity) may read
below 0; the ends of its range stay limits."""

ROTATION_CHANNELS = ("roll_rate", "roll_angle")
"""The channels whose sign follows the roll: REP 103 in the inputs and on disk, positive in
the direction of the roll (``TestRecord.roll_direction``) inside a record."""


@dataclass(frozen=True)
class Channel:
    """One measured quantity over time.

    Attributes:
        t_s: sample times, s, strictly increasing.
        values: values in the SI unit `unit`.
        unit: SI unit of ``values`` (see `CHANNEL_UNITS`).
        source: where the samples came from (file, message/signal or topic, column).
        flags: `SampleFlag` bits per sample.
        error_sd: the error of one sample (one SD) in `unit` where the data state it (e.g. a
            video analysis's or a digitised graph's reading error), else None.

    Raises:
        IngestError: arrays of different lengths, times not strictly increasing, or an
            error that is not a positive number.
    """

    t_s: FloatArray
    values: FloatArray
    unit: str
    source: str
    flags: FlagArray = field(default_factory=lambda: np.zeros(0, np.uint8))
    error_sd: float | None = None

    def __post_init__(self) -> None:
        if self.error_sd is not None and not (math.isfinite(self.error_sd)
                                              and self.error_sd > 0):
            raise IngestError(f"{self.source}: the error of a sample must be a positive "
                              f"number, got {self.error_sd}")
        t = np.asarray(self.t_s, dtype=np.float64)
        v = np.asarray(self.values, dtype=np.float64)
        flags = (np.zeros(t.shape, np.uint8) if np.size(self.flags) == 0 and t.size
                 else np.asarray(self.flags, dtype=np.uint8))
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "flags", flags)
        if not (t.ndim == v.ndim == flags.ndim == 1 and t.size == v.size == flags.size):
            raise IngestError(f"{self.source}: times, values and flags differ in length "
                              f"({t.size}, {v.size}, {flags.size})")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            i = int(np.argmin(np.diff(t) > 0))
            raise IngestError(f"{self.source}: time is not strictly increasing at sample {i + 1} "
                              f"(t = {t[i + 1]:.6f} s after {t[i]:.6f} s)")

    @property
    def usable(self) -> npt.NDArray[np.bool_]:
        """Samples with no `UNUSABLE` flag."""
        return np.asarray((self.flags & UNUSABLE) == 0, dtype=bool)

    @property
    def clipped_only(self) -> npt.NDArray[np.bool_]:
        """Samples whose one unusable flag is CLIPPED: not values, but bounds (the true value
        was at least that far out), which the streaming estimator weighs as such."""
        return np.asarray((self.flags & UNUSABLE) == SampleFlag.CLIPPED, dtype=bool)

    def count(self, flag: SampleFlag) -> int:
        """How many samples carry ``flag``."""
        return int(np.count_nonzero(self.flags & flag))

    def flag_runs(self, flag: SampleFlag) -> list[tuple[int, int]]:
        """Runs of consecutive samples carrying ``flag``: (first index, index past the last)."""
        marked = (self.flags & flag) != 0
        if not marked.any():
            return []
        edges = np.flatnonzero(np.diff(np.concatenate([[0], marked.astype(np.int8), [0]])))
        return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))

    def flag_ranges(self, flag: SampleFlag) -> list[tuple[float, float, int]]:
        """Runs of samples carrying ``flag``: (first time, last time, count)."""
        return [(float(self.t_s[a]), float(self.t_s[b - 1]), b - a)
                for a, b in self.flag_runs(flag)]

    def with_flags(self, mask: npt.NDArray[np.bool_], flag: SampleFlag) -> Channel:
        """A copy with ``flag`` added where ``mask`` is True."""
        flags = self.flags.copy()
        flags[mask] |= np.uint8(flag)
        return replace(self, flags=flags)

    @property
    def rate_hz(self) -> float:
        """Median sample rate, Hz (0 for fewer than two samples)."""
        return float(1.0 / np.median(np.diff(self.t_s))) if self.t_s.size > 1 else 0.0


@dataclass(frozen=True)
class RollInitiation:
    """The state at roll initiation (end of tire marks); each part None where unknown."""

    t_s: float
    speed_m_s: float | None = None
    roll_rate_rad_s: float | None = None
    roll_angle_rad: float | None = None
    source: str = "given"


@dataclass(frozen=True)
class TestRecord:
    """One rollover test's data (SI units; times on the record's clock).

    Attributes:
        test_id: the test's identifier.
        vehicle: r, k (and H, W) if known.
        surface: e.g. "pavement", "dirt", "pavement/dirt".
        source: what the record was made from (files).
        synthetic: True for data made by a generator, not measured.
        provenance: free-form facts about the data (generator version, Table 3 source, ...).
        roll_initiation: the state at roll initiation, if known.
        first_contact_s: time of first ground contact, if known.
        rest_distance_m: measured distance from the trip point to rest, if known.
        total_roll_rad: measured total roll angle, if known.
        roll_rate, roll_angle, distance, speed, gps_speed: the channels, each optional
            (distance is the CG distance from the trip point; speed the CG speed over ground;
            gps_speed the GPS speed, trustworthy only before trip). Roll rate and roll
            angle are positive in the direction of the roll.
        roll_direction: +1 if the vehicle rolled right side down (REP 103 positive roll),
            −1 if left side down; REP 103 roll rate = roll_direction · roll_rate.
        warnings: what the readers noticed and let through.
        clock_origin_ns: the stamp of t = 0 on the inputs' clock, integer ns (`ingest.clock`):
            the record's times are seconds from it.
    """

    __test__ = False  # not a pytest test class

    test_id: str
    vehicle: Vehicle | None = None
    surface: str | None = None
    source: str = ""
    synthetic: bool = False
    provenance: Mapping[str, str] = field(default_factory=dict)
    roll_initiation: RollInitiation | None = None
    first_contact_s: float | None = None
    rest_distance_m: float | None = None
    total_roll_rad: float | None = None
    roll_rate: Channel | None = None
    roll_angle: Channel | None = None
    distance: Channel | None = None
    speed: Channel | None = None
    gps_speed: Channel | None = None
    roll_direction: int = 1
    warnings: tuple[str, ...] = ()
    clock_origin_ns: int = 0

    def channels(self) -> dict[str, Channel]:
        """The channels present, by name."""
        return {name: ch for name in CHANNEL_UNITS
                if (ch := getattr(self, name)) is not None}

    def with_channels(self, channels: Mapping[str, Channel]) -> TestRecord:
        """A copy with these channels set (by name; the others unchanged).

        Raises:
            IngestError: a name that is not a record channel.
        """
        unknown = set(channels) - set(CHANNEL_UNITS)
        if unknown:
            raise IngestError(f"not record channels: {', '.join(sorted(unknown))}")
        current = self.channels() | dict(channels)
        return replace(self, roll_rate=current.get("roll_rate"),
                       roll_angle=current.get("roll_angle"), distance=current.get("distance"),
                       speed=current.get("speed"), gps_speed=current.get("gps_speed"))


def with_roll_sign(channels: Mapping[str, Channel], sign: int) -> dict[str, Channel]:
    """The channels with those in `ROTATION_CHANNELS` multiplied by ``sign`` (±1): REP 103 to
    the roll direction and back."""
    return {name: replace(ch, values=ch.values * sign) if name in ROTATION_CHANNELS else ch
            for name, ch in channels.items()}
