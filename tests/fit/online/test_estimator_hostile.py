"""fit.online.estimator against hostile samples anywhere in a record, in any number (a
hypothesis test): NaN and infinite values and stamps, values no vehicle can have, stamps far
in the future or the past, duplicated or out of order, GPS speeds without a fix, on every
stream and on the clock's ticks. Each is counted once, and the estimates are exactly those of
the clean record: none of them moves the state or the clock."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fit.online import OnlineEstimator
from ingest.mcap_record import read_record
from ingest.record import TestRecord
from ingest.replay import pushers, record_samples, run_record
from tests.fit.online.helpers import BAGS

Sample = tuple[float, int, float]
"""(stamp s, stream, value): the stream as `ingest.replay.STREAMS` numbers it, -1 a tick,
5 a GPS speed without a fix."""
FAR_FUTURE_S = 2.0**31 - 1
EVERY = ("nan", "inf", "nan_stamp", "huge", "far_future")
"""Hostile on any stream, at any sample."""
OWN = ("duplicate", "out_of_order", "far_past")
"""Hostile on the stream of the sample they follow (whose stamp was taken)."""
CASES = {"S3 (roll rate, positions, GPS; events given)": ("S3", True),
         "S3, events detected": ("S3", False),
         "O6 (digitised angles, positions)": ("O6", True)}


@cache
def _clean(bag: str, given_events: bool) -> tuple[TestRecord, list[Sample], OnlineEstimator]:
    rec = read_record(BAGS / f"{bag}.mcap")
    ref = run_record(rec, use_given_events=given_events)
    assert ref.counters.total() == 0  # every clean sample is taken
    return rec, record_samples(rec), ref


def _hostile(sample: Sample, form: str, stream: int, copies: int, back_s: float
             ) -> list[Sample]:
    """``copies`` hostile samples of ``form`` to follow ``sample``."""
    t, own, value = sample
    if form in OWN:
        stream = own
        stamp = {"duplicate": t, "out_of_order": t - back_s, "far_past": t - 1000.0}[form]
        return [(stamp, stream, value + 0.5)] * copies
    if stream == -1:  # a tick has a stamp only
        form = "nan_stamp" if form in ("nan", "inf", "huge") else form
    stamp, bad = {"nan": (t, math.nan), "inf": (t, -math.inf), "nan_stamp": (math.nan, 1.0),
                  "huge": (t + 1e-6, -1e30 if stream == 0 else 1e30),
                  "far_future": (FAR_FUTURE_S, 1.0)}[form]
    return [(stamp, stream, bad)] * copies


def _drive(rec: TestRecord, given_events: bool, extra: dict[int, list[Sample]]
           ) -> OnlineEstimator:
    """`ingest.replay.run_record` of ``rec``, with ``extra[i]`` pushed right after its
    sample i (`ingest.replay.record_samples`' order, which it feeds)."""
    fed = 0
    push: dict[int, Callable[[float, float], object]] = {}

    def observe(est: OnlineEstimator, _t: float, stream: int, _value: float) -> None:
        nonlocal fed
        if stream < 0:  # a tick
            return
        if not push:
            push.update({**pushers(est), -1: lambda t, _v: est.tick(t),
                         5: lambda t, v: est.push_gps_speed(t, v, fix=False)})
        for t, kind, value in extra.get(fed, ()):
            push[kind](t, value)
        fed += 1

    return run_record(rec, use_given_events=given_events, observe=observe)


_injection = st.tuples(st.floats(0.0, 1.0), st.sampled_from(EVERY + OWN),
                       st.sampled_from((-1, 0, 1, 2, 3, 5)), st.integers(1, 25),
                       st.floats(1e-6, 1.9))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=st.sampled_from(sorted(CASES)), injections=st.lists(_injection, min_size=1,
                                                               max_size=12))
def test_hostile_samples_are_counted_and_leave_the_estimates_as_they_were(
        case: str, injections: list[tuple[float, str, int, int, float]]) -> None:
    bag, given_events = CASES[case]
    rec, samples, ref = _clean(bag, given_events)
    extra: dict[int, list[Sample]] = {}
    for where, form, stream, copies, back_s in injections:
        i = 1 + int(where * (len(samples) - 2))  # after the clock is set by the first
        extra.setdefault(i, []).extend(_hostile(samples[i], form, stream, copies, back_s))
    est = _drive(rec, given_events, extra)
    assert est.counters.total() == sum(len(v) for v in extra.values())
    assert est.counters.resync == 0 and est.counters.restart == 0
    assert est.estimates == ref.estimates


def test_the_replay_feeds_the_samples_in_record_samples_order() -> None:
    # the injections above follow sample i of `record_samples`: run_record feeds them so
    for bag, given_events in CASES.values():
        rec, samples, _ = _clean(bag, given_events)
        seen: list[Sample] = []

        def note(_est: OnlineEstimator, t: float, stream: int, value: float,
                 seen: list[Sample] = seen) -> None:
            if stream >= 0:
                seen.append((t, stream, value))

        run_record(rec, use_given_events=given_events, observe=note)
        assert seen == samples
