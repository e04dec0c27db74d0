"""A test record replayed through the streaming estimator (`fit.online`) as if it were
arriving live: the offline run behind ``rollover estimate`` and the evaluations. It lives
here, above `fit`, because it reads records; the estimator itself takes plain numbers."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from fit.model.paper import first_surface
from fit.online import UPDATE_S, Estimate, OnlineConfig, OnlineError, OnlineEstimator, Tuning
from ingest.record import TestRecord

STREAMS = ("gps_speed", "roll_angle", "roll_rate", "distance", "roll_rate_clipped")
"""The streams `run_record` feeds, by the number it passes to an observer: the last, the roll
rates the record flags clipped and for nothing else (each a bound on the true roll rate,
`fit.online.OnlineEstimator.push_roll_rate`)."""
Observer = Callable[[OnlineEstimator, float, int, float], object]


def record_config(record: TestRecord, *, use_given_events: bool = True,
                  update_s: float = UPDATE_S, prior_leave_out: tuple[str, ...] = (),
                  tuning: Tuning | None = None, seed: int = 0) -> OnlineConfig:
    """The estimator's configuration for a test record (`run_record`'s arguments).

    Raises:
        OnlineError: the record has no vehicle or no rotation data.
    """
    if record.vehicle is None:
        raise OnlineError(f"{record.test_id}: the record has no vehicle (r, k); give it in "
                          "test.yaml (see the README's video-analysis schema)")
    if record.roll_rate is None and record.roll_angle is None:
        has = [name.replace("_", " ") for name in record.channels()]
        raise OnlineError(f"{record.test_id}: no roll rate or roll angle to estimate from (the "
                          f"record has {', '.join(has) or 'no channel'}; add the roll-rate "
                          "log, a CAN log with --dbc, or roll angles)")
    ri = record.roll_initiation if use_given_events else None
    surface = first_surface(record.surface or "pavement")
    return OnlineConfig(
        r_m=record.vehicle.r_m, k_m=record.vehicle.k_m,
        surface=surface if surface in ("pavement", "dirt") else "pavement",
        trip_s=ri.t_s if ri else None,
        first_contact_s=record.first_contact_s if use_given_events else None,
        v0_m_s=ri.speed_m_s if ri else None,
        omega0_rad_s=(abs(ri.roll_rate_rad_s) if ri and ri.roll_rate_rad_s is not None
                      else None),
        theta0_rad=(abs(ri.roll_angle_rad) if ri and ri.roll_angle_rad is not None else None),
        position_sd_m=record.distance.error_sd if record.distance is not None else None,
        angle_sd_rad=record.roll_angle.error_sd if record.roll_angle is not None else None,
        update_s=update_s, prior_leave_out=prior_leave_out, seed=seed,
        tuning=tuning if tuning is not None else Tuning())


def record_samples(record: TestRecord) -> list[tuple[float, int, float]]:
    """A test record's usable samples in time order, and its roll rates flagged clipped
    (for nothing else), as (time s, stream, value): the stream by its number in `STREAMS`,
    the value SI, the roll rates in the roll direction."""
    streams = [(0, record.gps_speed), (1, record.roll_angle), (2, record.roll_rate),
               (3, record.distance)]
    if record.roll_rate is not None:
        streams.append((4, record.roll_rate))
    times, kinds, values = [], [], []
    for kind, ch in streams:
        if ch is not None:
            good = ch.usable if kind != 4 else ch.clipped_only
            times.append(ch.t_s[good])
            values.append(ch.values[good] * (record.roll_direction if kind in (2, 4) else 1))
            kinds.append(np.full(int(good.sum()), kind))
    if not times:
        return []
    t_all = np.concatenate(times)
    order = np.lexsort((np.concatenate(kinds), t_all))
    return list(zip(t_all[order].tolist(), np.concatenate(kinds)[order].tolist(),
                    np.concatenate(values)[order].tolist(), strict=True))


def pushers(est: OnlineEstimator) -> dict[int, Callable[[float, float], object]]:
    """The estimator's push for each stream, by its number in `STREAMS`."""
    return {0: est.push_gps_speed, 1: est.push_roll_angle, 2: est.push_roll_rate,
            3: est.push_position, 4: lambda t, v: est.push_roll_rate(t, v, clipped=True)}


def run_record(record: TestRecord, *, use_given_events: bool = True, update_s: float = UPDATE_S,
               prior_leave_out: tuple[str, ...] = (), tuning: Tuning | None = None,
               seed: int = 0, observe: Observer | None = None) -> OnlineEstimator:
    """Run the estimator over a test record's usable samples in time order (and its roll
    rates flagged clipped, as bounds: `record_samples`) and return it (its
    ``estimates``, ``counters``, ``trip_speed_assumed``). ``use_given_events``: tell it the
    record's roll initiation (its time, and the trip speed, roll rate and roll angle there)
    and first contact where the record has them (else it finds them itself). Every channel
    goes in (roll rate, roll angle, positions, GPS speed; the positions' and roll angles'
    errors where the channels state them); between samples more than
    ``update_s`` apart the estimator is ticked every ``update_s``, and at the last stamp (so
    that the update due then, which waits for a later sample, is made). ``observe``, if given, is
    called after every sample and tick with the estimator, the time (s), the stream (`STREAMS`;
    -1 for a tick) and the value (SI, roll direction +).

    Raises:
        OnlineError: the record has no vehicle or no rotation data.
    """
    est = OnlineEstimator(record_config(
        record, use_given_events=use_given_events, update_s=update_s,
        prior_leave_out=prior_leave_out, tuning=tuning, seed=seed))
    samples = record_samples(record)
    push = pushers(est)
    last = samples[0][0] if samples else 0.0
    for t, kind, value in samples:
        if t - last > update_s:  # between sparse samples the clock moves on (to just
            # short of the next sample: the update at its time waits for it)
            for tick in np.arange(last + update_s, t - 1e-6, update_s):
                est.tick(float(tick))
                if observe is not None:
                    observe(est, float(tick), -1, math.nan)
        last = t
        push[kind](t, value)
        if observe is not None:
            observe(est, t, kind, value)
    if samples:  # the record ends: the clock reaches its last stamp (that update is due)
        est.tick(last)
        if observe is not None:
            observe(est, last, -1, math.nan)
    return est


def estimate_record(record: TestRecord, **kwargs: Any) -> list[Estimate]:
    """The estimates of `run_record` (same arguments; raises the same)."""
    return run_record(record, **kwargs).estimates
