"""fit.online.screen: the gates every sample passes."""

from __future__ import annotations

import math

from fit.online.screen import Counters, Screen


def _screen(clip: float | None = None) -> Screen:
    return Screen(max_gap_s=2.0, resync_samples=5, resync_s=0.3, stuck_s=0.05,
                  clip_rad_s=clip)


def _take(scr: Screen, stream: str, t: float, value: float = 0.0) -> bool:
    if scr.check_time(stream, t, value):
        scr.commit(stream, t)
        return True
    return False


def test_nan_out_of_order_and_duplicate_stamps_are_counted_and_skipped() -> None:
    scr = _screen()
    assert _take(scr, "roll_rate", 1.0)
    assert not _take(scr, "roll_rate", 1.001, math.nan)
    assert not _take(scr, "roll_rate", math.inf)
    assert not _take(scr, "roll_rate", 1.0)
    assert not _take(scr, "roll_rate", 0.5)
    c = scr.counters
    assert (c.nonfinite, c.duplicate, c.out_of_order) == (2, 1, 1)
    assert scr.clock_s == 1.0  # nothing skipped moved the clock


def test_streams_keep_their_own_order() -> None:
    scr = _screen()
    assert _take(scr, "roll_rate", 1.0)
    assert _take(scr, "position", 0.9)  # a sparse stream may lag the clock
    assert not _take(scr, "position", 0.8)


def test_a_far_future_stamp_is_skipped_and_the_clock_stays() -> None:
    scr = _screen()
    assert _take(scr, "roll_rate", 10.0)
    assert not _take(scr, "roll_rate", 2.0**31 - 1)
    assert scr.counters.time_jump == 1 and scr.clock_s == 10.0
    assert _take(scr, "roll_rate", 10.001)  # the next good sample is taken


def test_a_run_of_consistent_stamps_ahead_is_taken_as_the_clock_moving_on() -> None:
    scr = _screen()
    assert _take(scr, "roll_rate", 10.0)
    results = [_take(scr, "roll_rate", 100.0 + 0.001 * i) for i in range(6)]
    assert results == [False] * 4 + [True, True]
    assert scr.counters.time_jump == 4 and scr.counters.resync == 1
    assert scr.clock_s > 100.0


def test_a_run_of_stamps_that_went_back_is_the_source_starting_over() -> None:
    # a bag played again: its stamps go back 10 s and stay back
    scr = _screen()
    for i in range(11):
        assert _take(scr, "roll_rate", 10.0 + 0.001 * i)
    results = [scr.check_time("roll_rate", 0.001 * i) for i in range(5)]
    assert results == [False] * 4 + [True] and scr.started_over
    assert scr.counters.time_jump == 4 and scr.counters.restart == 1
    scr.forget()
    assert not scr.started_over and scr.clock_s == -math.inf
    assert _take(scr, "roll_rate", 0.004) and scr.counters.restart == 1  # counters kept


def test_stamps_a_little_back_or_broken_runs_do_not_start_over() -> None:
    scr = _screen()
    assert _take(scr, "roll_rate", 10.0)
    assert not any(_take(scr, "roll_rate", 9.0 + 0.001 * i) for i in range(10))  # 1 s back
    assert scr.counters.out_of_order == 10
    for i in range(10):  # 9.99 s back, but each good sample between breaks the run
        assert not scr.check_time("roll_rate", 0.001 * i)
        assert _take(scr, "roll_rate", 10.01 + 0.001 * i)
    assert not scr.started_over and scr.counters.time_jump == 10


def test_clipped_and_stuck_roll_rates() -> None:
    scr = _screen(clip=5.0)
    assert scr.roll_rate_clipped(5.0) and scr.roll_rate_clipped(-5.2)
    assert not scr.roll_rate_clipped(4.9)
    assert scr.roll_rate_clipped(3.0, flagged=True)  # its source says so
    assert scr.counters.clipped == 3
    dead = [scr.roll_rate_stuck(0.01 * i, 1.25) for i in range(10)]
    assert dead[:6] == [False] * 6 and all(dead[6:])  # longer than 50 ms: stuck
    assert scr.counters.stuck == 4
    assert not scr.roll_rate_stuck(0.2, 1.3)  # it moves again
    assert not _screen().roll_rate_clipped(1e3)  # no range given, none flagged


def test_values_far_from_the_prediction_are_outliers_unless_they_persist() -> None:
    scr = _screen()
    assert scr.admit_value("roll_rate", 1.0, 0.9, 0.5, 0.0)
    assert not scr.admit_value("roll_rate", 1e30, 0.9, 0.5, 0.001)
    assert scr.counters.outlier == 1
    # five rejected values that agree with each other: the state was wrong, not the data
    taken = [scr.admit_value("roll_rate", 20.0 + 0.01 * i, 0.9, 0.5, 0.002 + 0.001 * i)
             for i in range(5)]
    assert taken[:4] == [None] * 4 and taken[4] is not None
    assert scr.counters.resync == 1
    # the run's earlier values come back with the one that took them, in order
    assert taken[4].run == tuple((0.002 + 0.001 * i, 20.0 + 0.01 * i) for i in range(4))
    admitted = scr.admit_value("roll_rate", 20.1, 20.0, 0.5, 0.01)
    assert admitted is not None and admitted.run == ()  # only a run taken brings values
    # one value repeated is one reading, however often it comes (a stale or stuck source)
    assert not any(scr.admit_value("roll_rate", 40.0, 0.9, 0.5, 0.011 + 0.001 * i)
                   for i in range(8))
    # scattered garbage never agrees with itself
    garbage = [scr.admit_value("roll_rate", v, 0.9, 0.5, 0.02 + 0.001 * i)
               for i, v in enumerate((50, -80, 300, -7, 90, 40))]
    assert not any(garbage)


def test_a_sparse_stream_off_by_the_same_twice_over_a_while_is_taken() -> None:
    # positions 1 s apart, each 24 m beyond a prediction that moves on: the second is taken
    # (the state, not the stream, is off); two as far off within 0.3 s are not (a burst)
    scr = _screen()
    assert not scr.admit_value("position", 54.0, 30.0, 12.0, 3.0)
    assert scr.admit_value("position", 66.0, 42.5, 12.0, 4.0)
    assert scr.counters.resync == 1 and scr.counters.outlier == 1
    assert not scr.admit_value("position", 100.0, 70.0, 12.0, 5.0)
    assert not scr.admit_value("position", 101.0, 70.0, 12.0, 5.1)
    # off by different amounts (wild values, not a shifted state): refused however long
    assert not any(scr.admit_value("position", 70.0 + off, 70.0, 12.0, 6.0 + i)
                   for i, off in enumerate((-30.0, 60.0, -90.0, 25.0)))


def test_values_beyond_what_a_vehicle_can_do_are_impossible_and_never_taken() -> None:
    scr = _screen()
    assert scr.possible(-200.0, 200.0) and scr.possible(0.0, 150.0, low=0.0)
    assert not scr.possible(200.1, 200.0) and not scr.possible(-0.1, 150.0, low=0.0)
    assert scr.counters.impossible == 2 and scr.counters.total() == 2
    # not judged by the gate: however many come, no run of them is ever taken
    assert not any(scr.possible(1e30, 200.0) for _ in range(30))
    assert scr.counters.resync == 0 and scr.counters.outlier == 0


def test_the_skipped_samples_leave_out_resyncs_and_start_overs() -> None:
    c = Counters(outlier=2, clipped=3, resync=5, restart=7)
    assert c.skipped() == {"nonfinite": 0, "impossible": 0, "out_of_order": 0, "duplicate": 0,
                           "time_jump": 0, "outlier": 2, "clipped": 3, "stuck": 0,
                           "gps_no_fix": 0}
    assert c.total() == 5
