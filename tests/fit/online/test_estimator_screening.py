"""fit.online.estimator with the screen (fit.online.screen): bad samples, runs of them, a
source that starts over."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from fit.model import Phase
from fit.online import Estimate, OnlineConfig, OnlineEstimator
from ingest.events import measured_roll_angle
from ingest.mcap_record import read_record
from ingest.record import Channel
from ingest.replay import run_record
from ingest.synth.physics_tests import physics_record, physics_test
from tests.fit.online.helpers import BAGS, by_time, run_rates


def _changes(ests: list[Estimate]) -> list[tuple[float, Phase]]:
    """The times (s) and new phases of the published phase's changes."""
    return [(e.t_s, e.phase) for prev, e in itertools.pairwise(ests) if e.phase != prev.phase]


@pytest.mark.parametrize("bad", ["1e30", "nan", "far-future", "out-of-order", "duplicate"])
def test_a_bad_sample_does_not_move_the_estimates_beyond_one_update(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator], bad: str) -> None:
    cfg, t, w, ref = clean
    assert cfg.trip_s is not None and cfg.first_contact_s is not None
    i = int(np.searchsorted(t, cfg.first_contact_s + 0.2))  # during sliding
    t2, w2 = t.copy(), w.copy()
    if bad == "1e30":
        w2[i] = 1e30
    elif bad == "nan":
        w2[i] = np.nan
    elif bad == "far-future":
        t2[i] = 2.0**31 - 1
    elif bad == "out-of-order":
        t2[i], t2[i + 1] = t2[i + 1], t2[i]
    else:
        t2, w2 = np.insert(t2, i, t2[i]), np.insert(w2, i, w2[i])
    est = run_rates(cfg, t2, w2)
    assert est.counters.total() == 1
    after = [e for e in est.estimates if e.t_s > t[i] + cfg.update_s + 1e-6]
    ref_at = by_time(ref.estimates)
    assert len(after) > 100 and all(e.t_s in ref_at for e in after)
    for e in after:
        r = ref_at[e.t_s]
        assert max(np.abs(np.subtract(e.phase_probability, r.phase_probability))) <= 0.01
        assert abs(e.thetaf_rad - r.thetaf_rad) <= 0.05 * r.thetaf_sd_rad + 1e-9
        assert abs(e.df_m - r.df_m) <= 0.05 * r.df_sd_m + 1e-9
    # the published phases change alike: a change whose lead is at the hysteresis margin
    # may come an update later
    mine, theirs = _changes(after), _changes([ref_at[e.t_s] for e in after])
    assert [ph for _, ph in mine] == [ph for _, ph in theirs]
    assert all(abs(a - b) <= cfg.update_s + 1e-6
               for (a, _), (b, _) in zip(mine, theirs, strict=True))
    assert all(np.isfinite(e.thetaf_rad) and e.thetaf_rad < 100 for e in est.estimates
               if e.phase != Phase.PRE_TRIP)


def test_a_record_played_again_is_estimated_again(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # the stamps start over (a bag played in a loop): so does the estimator, as new
    cfg, t, w, ref = clean
    est = run_rates(cfg, np.concatenate([t, t]), np.concatenate([w, w]))
    assert est.counters.restart == 1 and est.counters.time_jump == 19
    again = est.estimates[len(ref.estimates):]
    assert again[-1] == ref.estimates[-1] and len(again) >= len(ref.estimates) - 1


def test_a_run_of_refused_roll_rates_that_is_taken_keeps_the_roll_it_measured() -> None:
    # P4001 (second evaluation split, rate), particles drawn with seed 1: 19 roll rates of an
    # impact step are refused (the predictive distribution had not stepped), the 20th takes
    # their run; the 19 are used then too, so that at rest θf is the integrated total
    # within 0.1 % (0.19 % low, 2 SDs below it, were they lost) and never 2 SDs below the
    # angle measured so far
    rec = physics_record(physics_test(4001), "rate")
    est = run_record(rec, seed=1)
    assert (est.counters.outlier, est.counters.resync) == (19, 1)
    assert rec.roll_initiation is not None
    measured = measured_roll_angle(rec)
    after = [e for e in est.estimates if e.t_s > rec.roll_initiation.t_s]
    angle = measured(np.array([e.t_s for e in after]) - rec.roll_initiation.t_s)
    assert all(e.thetaf_rad + 2 * e.thetaf_sd_rad >= a for e, a in zip(after, angle, strict=True))
    assert after[-1].phase == Phase.REST
    assert after[-1].thetaf_rad == pytest.approx(float(angle[-1]), rel=0.001)


def _burst(stream: str, kind: str) -> tuple[str, Channel]:
    """P1003's ``kind`` record with 1e30 in ``stream`` from 2 s on (the roll): 30 roll rates
    or roll angles in a row, or two positions 0.33 s apart (enough to take a run of values
    as far off as each other, were they possible)."""
    rec = physics_record(physics_test(1003), kind)
    ch = getattr(rec, stream)
    assert ch is not None
    i = int(np.searchsorted(ch.t_s, 2.0))
    if stream == "distance":
        t = np.insert(ch.t_s, i, [ch.t_s[i] - 0.35, ch.t_s[i] - 0.02])
        return stream, Channel(t, np.insert(ch.values, i, [1e30, 1e30]), ch.unit, ch.source,
                               np.insert(ch.flags, i, [0, 0]), ch.error_sd)
    values = ch.values.copy()
    values[i:i + 30] = 1e30
    return stream, replace(ch, values=values)


@pytest.mark.parametrize(("stream", "kind", "n"), [("roll_rate", "rate", 30),
                                                   ("distance", "rate", 2),
                                                   ("roll_angle", "digitised", 30)])
def test_a_burst_of_impossible_values_is_never_taken(stream: str, kind: str, n: int) -> None:
    # values beyond what a vehicle can do (fit.online.config.MAX_SPEED_M_S) are skipped
    # however many agree: the estimates end as the clean record's (within its angles' own
    # scatter: 30 digitised angles are lost)
    rec = physics_record(physics_test(1003), kind)
    name, bad = _burst(stream, kind)
    whole, burst = run_record(rec), run_record(rec.with_channels({name: bad}))
    assert burst.counters.impossible == n and burst.counters.total() == n
    assert burst.counters.resync == 0
    assert burst.estimates[-1].thetaf_rad == pytest.approx(whole.estimates[-1].thetaf_rad,
                                                           rel=1e-4)
    assert burst.estimates[-1].df_m == pytest.approx(whole.estimates[-1].df_m, rel=1e-4)
    assert all(abs(e.thetaf_rad) < 100 and 0 <= e.df_m < 200 for e in burst.estimates
               if e.phase != Phase.PRE_TRIP)


def test_a_stale_roll_rate_repeated_is_not_taken(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # 30 ms of one wrong roll rate (40 rad/s, possible, far off; under the 50 ms a stuck
    # sensor takes) during sliding: refused, never taken as the state being off
    cfg, t, w, ref = clean
    assert cfg.first_contact_s is not None
    i = int(np.searchsorted(t, cfg.first_contact_s + 0.2))
    w2 = w.copy()
    w2[i:i + 30] = 40.0
    est = run_rates(cfg, t, w2)
    assert est.counters.outlier == 30 and est.counters.resync == 0
    assert est.estimates[-1].thetaf_rad == pytest.approx(ref.estimates[-1].thetaf_rad,
                                                         rel=1e-3)


def test_a_wild_first_gps_speed_is_let_go_when_the_stream_resyncs() -> None:
    # S3's GPS from 1.5 s before trip (inside the 2 s the trip speed is averaged over), its
    # first speed 140 m/s: nothing came before it to judge it by, the true ones after it are
    # refused until a run of them resyncs the gate; then what was taken before the run (the
    # wild speed) is let go and the run taken: the trip speed is the clean record's, less
    # the one true speed the wild one replaced (52.4 m/s for 13.4 were it kept)
    rec = read_record(BAGS / "S3.mcap")
    gps, trip = rec.gps_speed, rec.roll_initiation
    assert gps is not None and trip is not None
    keep = gps.t_s >= trip.t_s - 1.5
    clean_gps = replace(gps, t_s=gps.t_s[keep], values=gps.values[keep], flags=gps.flags[keep])
    wild = clean_gps.values.copy()
    wild[0] = 140.0
    runs = [run_record(rec.with_channels({"gps_speed": g}), use_given_events=False)
            for g in (clean_gps, replace(clean_gps, values=wild))]
    assert (runs[1].counters.resync, runs[0].counters.total()) == (1, 0)
    first = [next(e for e in r.estimates if e.phase != Phase.PRE_TRIP) for r in runs]
    assert first[1].speed_m_s == pytest.approx(first[0].speed_m_s, rel=1e-3)
