"""Events of a rollover in a test record: roll initiation, peak roll rate, rest.

Roll initiation (end of tire marks) is best given (``test.yaml``, ``--trip-time``). Otherwise
it is detected as the first time the roll angle reaches `EventOptions.trip_angle_rad` (45° by
default, below every θ0 of the paper's Table 3, 0.13-0.25 rolls), from the roll-angle channel or
the roll rate integrated from the start of the data (the vehicle level at the start).
The peak roll rate is the largest CFC 60 filtered roll rate (raw where the rate is too low for
the filter); rest is the first time after the peak the roll rate stays below `rest_rate_rad_s`
for `rest_hold_s` and its trend over that time does not carry it above (`_still_start`), else
the time the roll angle or distance reaches its final value.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.model.units import deg_to_rad
from fit.online.rate_still import line_still_probability
from ingest.cfc import cfc_filter
from ingest.errors import IngestError
from ingest.record import Channel, SampleFlag, TestRecord

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class EventOptions:
    """Thresholds of event detection (SI)."""

    trip_angle_rad: float = deg_to_rad(45.0)
    rest_rate_rad_s: float = deg_to_rad(10.0)
    rest_hold_s: float = 0.5
    settle_angle_rad: float = deg_to_rad(2.0)
    settle_distance_m: float = 0.05


@dataclass(frozen=True)
class Events:
    """Event times on the record's clock (None where not known) and how each was found."""

    roll_initiation_s: float | None
    roll_initiation_source: str
    first_contact_s: float | None
    peak_roll_rate_s: float | None
    peak_roll_rate_rad_s: float | None
    peak_note: str
    rest_s: float | None
    rest_source: str


def integrated_angle(rate: Channel, until_s: float | None = None) -> FloatArray | None:
    """Roll angle from the roll rate integrated from its first sample (rad; the vehicle level
    then), up to ``until_s`` (default: the last sample), or None if any sample in that span is
    unusable (an integral through bad samples would be wrong)."""
    span = rate.t_s <= (rate.t_s[-1] if until_s is None else until_s)
    if span.sum() < 2 or not rate.usable[span].all():
        return None
    return running_integral(rate.values[span], rate.t_s[span])


def running_integral(y: FloatArray, t: FloatArray) -> FloatArray:
    """The trapezoidal integral of ``y`` over ``t`` from the first sample to each sample (0 at
    the first): scipy.integrate.cumulative_trapezoid with ``initial=0``, whose import (0.5 s
    here) would be most of an ingest's start-up."""
    out = np.zeros(y.shape, dtype=np.float64)
    np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t), out=out[1:])
    return out


def smoothed_rate(rate: Channel) -> FloatArray:
    """CFC 60 filtered roll rate (usable samples only, interpolated over the others), or the
    raw usable values where the sample rate is too low for CFC 60."""
    good = rate.usable
    if good.sum() < 3:
        return np.where(good, rate.values, np.nan)
    x = np.interp(rate.t_s, rate.t_s[good], rate.values[good])
    dt = float(np.median(np.diff(rate.t_s)))
    try:
        return cfc_filter(x, dt, 60)
    except IngestError:
        return x


def detect_trip(record: TestRecord, options: EventOptions = EventOptions()
                ) -> tuple[float, str] | None:
    """Detected roll initiation time and how it was found, or None."""
    if record.roll_angle is not None:
        ch = record.roll_angle
        good = ch.usable
        above = np.flatnonzero(good & (ch.values - ch.values[good][0] >= options.trip_angle_rad))
        if above.size:
            return float(ch.t_s[above[0]]), (f"detected: roll angle reached "
                                             f"{np.degrees(options.trip_angle_rad):.0f} deg")
    if record.roll_rate is not None:
        theta = integrated_angle(record.roll_rate)
        if theta is not None:
            above = np.flatnonzero(theta >= options.trip_angle_rad)
            if above.size:
                return float(record.roll_rate.t_s[above[0]]), (
                    f"detected: integrated roll rate reached "
                    f"{np.degrees(options.trip_angle_rad):.0f} deg")
    return None


def rest_from_roll_rate(rate: Channel, options: EventOptions = EventOptions()) -> float | None:
    """The rest time the roll rate shows, s on its clock: the first after its peak from which
    it stays under `EventOptions.rest_rate_rad_s` for the hold, its trend too. None where it
    has fewer than 3 usable samples or does not settle (the data end before rest)."""
    if rate.usable.sum() < 3:
        return None
    smooth = smoothed_rate(rate)
    return _settled(rate, smooth, int(np.nanargmax(smooth)), options)


def ends_rolling(rate: Channel | None, options: EventOptions = EventOptions()) -> bool:
    """Whether a roll rate that is live to its end shows the vehicle not yet at rest
    (`rest_from_roll_rate` finds none)."""
    return (rate is not None and rate.usable.sum() >= 3 and bool(rate.usable[-1])
            and rest_from_roll_rate(rate, options) is None)


def _settled(rate: Channel, smooth: FloatArray, peak: int, options: EventOptions
             ) -> float | None:
    """`rest_from_roll_rate` of the smoothed roll rate ``smooth`` peaking at index ``peak``."""
    quiet = np.abs(smooth) < options.rest_rate_rad_s
    dt = float(np.median(np.diff(rate.t_s)))
    hold = max(1, round(options.rest_hold_s / dt))
    if quiet.size < hold:
        return None
    # quiet_from[j]: the `hold` samples from j on are all quiet
    # (a rolling count by cumulative sums: linear in the samples, any hold)
    count = np.concatenate([[0], np.cumsum(quiet, dtype=np.int64)])
    quiet_from = (count[hold:] - count[:-hold]) == hold
    start = _still_start(rate.t_s, smooth, peak + 1 + np.flatnonzero(quiet_from[peak + 1:]),
                         hold, options)
    return None if start is None else float(rate.t_s[start])


def detect_events(record: TestRecord, options: EventOptions = EventOptions()) -> Events:
    """Every event the record holds or its data show."""
    ri = record.roll_initiation
    t0, t0_src = (ri.t_s, ri.source) if ri else (None, "unknown")
    if t0 is None and (found := detect_trip(record, options)):
        t0, t0_src = found
    peak_t = peak_v = None
    peak_note = ""
    rest_t, rest_src = None, "unknown"
    rate = record.roll_rate
    if rate is not None and rate.usable.sum() >= 3:
        smooth = smoothed_rate(rate)
        i = int(np.nanargmax(smooth))
        peak_t, peak_v = float(rate.t_s[i]), float(smooth[i])
        near = np.abs(rate.t_s - peak_t) < 0.05
        if (rate.flags[near] & SampleFlag.CLIPPED).any():
            peak_note = "CLIPPED: the true peak is higher"
        elif not rate.usable[near].all():
            bad = np.flatnonzero(~rate.usable)
            peak_note = (f"uncertain: unusable samples next to it (from "
                         f"{rate.t_s[bad[0]] - (t0 or 0.0):+.3f} s); the true peak may be "
                         "later or higher")
        rest_t = _settled(rate, smooth, i, options)
        if rest_t is not None:
            rest_src = (f"roll rate below {np.degrees(options.rest_rate_rad_s):.0f} deg/s "
                        f"for {options.rest_hold_s:g} s, its trend too")
    for ch, tol, what in ((record.roll_angle, options.settle_angle_rad, "roll angle"),
                          (record.distance, options.settle_distance_m, "distance")):
        if rest_t is None and ch is not None and ch.usable.sum() >= 2:
            good = ch.usable
            final = ch.values[good][-1]
            settled = np.flatnonzero(good & (np.abs(ch.values - final) <= tol))
            rest_t, rest_src = float(ch.t_s[settled[0]]), f"{what} reached its final value"
    return Events(roll_initiation_s=t0, roll_initiation_source=t0_src,
                  first_contact_s=record.first_contact_s, peak_roll_rate_s=peak_t,
                  peak_roll_rate_rad_s=peak_v, peak_note=peak_note, rest_s=rest_t,
                  rest_source=rest_src)


CHUNK_SAMPLES = 1 << 19
"""At most this many samples (candidate starts × the hold) judged at once: about 4 MB an
array."""


def _still_start(t: FloatArray, rate: FloatArray, starts: npt.NDArray[np.intp], hold: int,
                 options: EventOptions) -> int | None:
    """The first of ``starts`` (sample indices from which the roll rate stays under the rest
    rate for ``hold`` samples) whose trend keeps the vehicle still: the line through those
    samples, carried the hold on from the last, more likely than not under the rest rate
    (`fit.online.rate_still.line_still_probability`, as the streaming estimator judges it).
    A vehicle that rocks back through a roll rate of 0, which gravity carries on, is not at
    rest though its roll rate stays under the rest rate for longer than the hold."""
    if starts.size == 0:
        return None
    if hold < 3:  # too few samples for a line: the roll rate alone
        return int(starts[0])
    t_win = np.lib.stride_tricks.sliding_window_view(t, hold)
    w_win = np.lib.stride_tricks.sliding_window_view(rate, hold)
    lo, rows = 0, 16  # most records are still at the first start: few rows first
    while lo < starts.size:
        idx = starts[lo:lo + rows]
        lo += idx.size
        rows = min(2 * rows, max(1, CHUNK_SAMPLES // hold))
        u = t_win[idx] - t_win[idx, -1:]  # about the hold's last sample
        w = w_win[idx]
        mean_u, mean_w = u.mean(axis=1), w.mean(axis=1)
        uc, wc = u - mean_u[:, None], w - mean_w[:, None]
        sxx = np.maximum((uc * uc).sum(axis=1), 1e-300)
        p = line_still_probability(hold, mean_u, mean_w, sxx, (uc * wc).sum(axis=1),
                                   (wc * wc).sum(axis=1), options.rest_hold_s,
                                   options.rest_rate_rad_s)
        still = np.flatnonzero(np.asarray(p) >= 0.5)
        if still.size:
            return int(idx[still[0]])
    return None


def measured_roll_angle(rec: TestRecord) -> Callable[[FloatArray], FloatArray]:
    """The roll angle measured by each time (s from roll initiation, rad, roll direction +):
    the usable roll rate integrated from the angle at roll initiation, or the latest roll
    angle sampled (with its reading error: a vehicle that rocks back has a smaller angle
    than the largest it reached). For scoring an estimator against what it had seen.

    Raises:
        IngestError: the record has no roll initiation, or no roll rate or roll angle.
    """
    if rec.roll_initiation is None:
        raise IngestError(f"{rec.test_id}: no roll initiation to measure the roll from")
    start = rec.roll_initiation.roll_angle_rad or 0.0
    if rec.roll_rate is not None:
        rate = rec.roll_rate
        after = (rate.t_s >= rec.roll_initiation.t_s) & rate.usable
        t = rate.t_s[after] - rec.roll_initiation.t_s
        angle = start + running_integral(rate.values[after] * rec.roll_direction, t)
        return lambda x: np.asarray(np.interp(x, t, angle))
    if rec.roll_angle is None:
        raise IngestError(f"{rec.test_id}: no roll rate or roll angle to measure the roll from")
    t_a = rec.roll_angle.t_s - rec.roll_initiation.t_s
    a = rec.roll_angle.values

    def sampled(x: FloatArray) -> FloatArray:
        i = np.searchsorted(t_a, x, side="right") - 1
        return np.asarray(np.where(i >= 0, a[np.maximum(i, 0)], start))

    return sampled
