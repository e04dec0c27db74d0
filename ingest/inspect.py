"""What a record or a raw input holds, in words: `describe_record`."""

from __future__ import annotations

from collections.abc import Callable

from fit.model.units import m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from ingest.clock import ABSOLUTE_CLOCK_S, NS_PER_S, origin_utc
from ingest.events import EventOptions, detect_events
from ingest.record import SampleFlag, TestRecord

_UNIT_SHOW: dict[str, tuple[str, Callable[[float], float]]] = {
    "rad/s": ("deg/s", rad_to_deg), "rad": ("deg", rad_to_deg), "m": ("ft", m_to_ft),
    "m/s": ("mph", m_s_to_mph)}


def _same(x: float) -> float:
    return x


def _opt(value: float | None, fmt: str, convert: Callable[[float], float] = float) -> str:
    """A value converted and formatted, or "unknown"."""
    return "unknown" if value is None else format(convert(value), fmt)


def describe_record(record: TestRecord, events: EventOptions = EventOptions()) -> str:
    """A summary: metadata, channels (samples, rate, duration, range, flags), events."""
    lines = [f"test {record.test_id}" + ("  [SYNTHETIC data]" if record.synthetic else "")]
    if record.vehicle:
        v = record.vehicle
        lines.append(f"  vehicle: {v.name or '?'}  r = {v.r_m:.3f} m ({m_to_ft(v.r_m):.2f} ft), "
                     f"k = {v.k_m:.3f} m ({m_to_ft(v.k_m):.2f} ft)")
    lines.append(f"  surface: {record.surface or 'unknown'}")
    lines.append(f"  source: {record.source}")
    for key, value in sorted(record.provenance.items()):
        lines.append(f"  {key}: {value}")
    side, sign = ("right", "+") if record.roll_direction > 0 else ("left", "-")
    lines.append(f"  rolls {side} side down (REP 103 roll {sign})")
    if record.clock_origin_ns:
        lines.append(f"  clock: t = 0 s is stamp {record.clock_origin_ns} ns"
                     + (f" ({origin_utc(record.clock_origin_ns)})"
                        if record.clock_origin_ns >= ABSOLUTE_CLOCK_S * NS_PER_S else ""))
    ev = detect_events(record, events)
    t0 = ev.roll_initiation_s
    zero = t0 if t0 is not None else 0.0
    lines.append("channels:" + ("  (flag times from roll initiation)" if t0 is not None
                                else "  (flag times on the record's clock)"))
    for name, ch in record.channels().items():
        show_unit, conv = _UNIT_SHOW.get(ch.unit, (ch.unit, _same))
        good = ch.usable
        rng = (f"{conv(float(ch.values[good].min())):.4g} to "
               f"{conv(float(ch.values[good].max())):.4g} {show_unit}" if good.any()
               else "no usable sample")
        lines.append(f"  {name:<11}{ch.t_s.size:>8} samples  {ch.rate_hz:9.1f} Hz  "
                     f"{ch.t_s[-1] - ch.t_s[0]:8.3f} s  {rng}")
        lines.append(f"  {'':<11}from {ch.source}")
        for flag in SampleFlag:
            runs = ch.flag_ranges(flag)
            if runs:
                count = sum(r[2] for r in runs)
                lines.append(f"  {'':<11}! {count} {str(flag.name).lower()} sample(s)"
                             + (f" in {len(runs)} runs" if len(runs) > 1 else "")
                             + f", t = {runs[0][0] - zero:+.3f} to {runs[-1][1] - zero:+.3f} s")
    lines.append("events (s on the record's clock"
                 + (", and from roll initiation)" if t0 is not None else ")") + ":")

    def at(t: float | None) -> str:
        if t is None:
            return "unknown"
        return f"{t:.3f}" + (f"  (t - t0 = {t - t0:+.3f})" if t0 is not None else "")

    lines.append(f"  roll initiation   {at(t0)}  [{ev.roll_initiation_source}]")
    ri = record.roll_initiation
    if ri is not None:
        lines.append(f"    speed {_opt(ri.speed_m_s, '.1f', m_s_to_mph)} mph, "
                     f"roll rate {_opt(ri.roll_rate_rad_s, '.0f', rad_to_deg)} deg/s, "
                     f"roll angle {_opt(ri.roll_angle_rad, '.3f', rad_to_rolls)} rolls")
    lines.append(f"  first contact     {at(ev.first_contact_s)}")
    peak = (f"{rad_to_deg(ev.peak_roll_rate_rad_s):.0f} deg/s" if ev.peak_roll_rate_rad_s
            is not None else "")
    lines.append(f"  peak roll rate    {at(ev.peak_roll_rate_s)}  {peak}"
                 + (f"  ({ev.peak_note})" if ev.peak_note else ""))
    lines.append(f"  rest              {at(ev.rest_s)}  [{ev.rest_source}]")
    lines.append("measured totals:")
    lines.append(f"  rest distance     {_opt(record.rest_distance_m, '.1f', m_to_ft)} ft")
    lines.append(f"  total roll angle  {_opt(record.total_roll_rad, '.3f', rad_to_rolls)} rolls")
    if record.warnings:
        lines.append("warnings:")
        lines += [f"  - {w}" for w in record.warnings]
    return "\n".join(lines)
