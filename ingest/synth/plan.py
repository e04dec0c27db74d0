"""Which instruments each of the paper's 12 tests had, and in which file formats we write them.

After the paper's Methods and figure captions: the 1980s dolly tests (O5, O6, T6) survive as
digitised graphs only; the steer tests S0-S4 had a roll-rate sensor, video positions and GPS
before trip (S4's translational data sparse); the A tests' trip speeds come from the airborne
phase (their GPS ends before trip), A1's roll-rate sensor (OxTS layout) clipped and A8's failed
early, both with video roll angles; AN (real world) is tabular video analysis. The raw formats
vary so that every reader is exercised.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

RateSensor = Literal["rr3k", "oxts"]
CanFormat = Literal[".blf", ".asc", ".log", ".trc", "sqlite-bag", "mcap-bag"]


@dataclass(frozen=True)
class TestPlan:
    """The instruments and formats of one synthetic test.

    Attributes:
        test_id: the paper's test ID.
        sensor: the roll-rate sensor on CAN, or None.
        can_format: how its frames are stored.
        sensor_fails_after_s: the sensor fails this long after first contact (A8).
        gps: "full" (10 Hz NMEA to the end, meaningless after trip), "pre-trip" (ends 1 s
            before trip), "bag" (NavSatFix + TwistStamped in the bag), or None.
        positions: number of video CG positions between trip and rest (0: none).
        digitized: positions and roll angles read off published graphs (O, T tests).
        video_roll_angles: roll angles from video at quarter-roll steps.
        given_trip_state: test.yaml gives speed, roll rate and roll angle at roll initiation
            (published or from video); else they come from the instruments.
        given_trip_speed: test.yaml gives the trip speed (from the airborne phase).
    """

    __test__ = False

    test_id: str
    sensor: RateSensor | None = None
    can_format: CanFormat | None = None
    sensor_fails_after_s: float | None = None
    gps: Literal["full", "pre-trip", "bag"] | None = None
    positions: int = 0
    digitized: bool = False
    video_roll_angles: bool = False
    given_trip_state: bool = False
    given_trip_speed: bool = False


PLANS: tuple[TestPlan, ...] = (
    TestPlan("O5", digitized=True, given_trip_state=True),
    TestPlan("O6", digitized=True, given_trip_state=True),
    TestPlan("T6", digitized=True, given_trip_state=True),
    TestPlan("S0", sensor="rr3k", can_format=".blf", gps="full", positions=7),
    TestPlan("S1", sensor="rr3k", can_format=".asc", gps="full", positions=8),
    TestPlan("S2", sensor="rr3k", can_format=".log", gps="full", positions=6),
    TestPlan("S3", sensor="rr3k", can_format="sqlite-bag", gps="bag", positions=6),
    TestPlan("S4", sensor="rr3k", can_format=".trc", gps="full", positions=3),
    TestPlan("A1", sensor="oxts", can_format=".blf", positions=6, video_roll_angles=True,
             given_trip_state=True),
    TestPlan("A2", sensor="rr3k", can_format="mcap-bag", gps="pre-trip", positions=6,
             given_trip_speed=True),
    TestPlan("A8", sensor="rr3k", can_format=".log", sensor_fails_after_s=0.3,
             gps="pre-trip", positions=6, video_roll_angles=True, given_trip_speed=True),
    TestPlan("AN", positions=6, video_roll_angles=True, given_trip_state=True),
)
"""The 12 tests, in the paper's order."""
