"""fit.online.estimator: the roll direction, rest and its time, the bands, rest that is not
absorbing, the angle kinds (the screening: test_estimator_screening.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit.model import Phase, RolloverParams, Solution, history, solve
from fit.online import Estimate, OnlineConfig, OnlineError, OnlineEstimator, Tuning
from ingest.events import measured_roll_angle
from ingest.replay import run_record
from ingest.synth.physics_tests import physics_record, physics_test
from tests.fit.online.helpers import by_time, run_rates


def _model_roll() -> Solution:
    """The model's roll of a 1 m, 0.65 m vehicle tripped at 14 m/s, 3 rad/s, 1 rad; first
    contact at 0.2 s (what `_told` tells the estimator)."""
    return solve(RolloverParams(r_m=1.0, k_m=0.65, v0_m_s=14.0, omega0_rad_s=3.0,
                                theta0_rad=1.0, t1_s=0.2, f_s=0.8, h1_m=0.4, h2_m=0.4))


def _told() -> OnlineConfig:
    """The estimator told the vehicle, trip state and first contact of `_model_roll`."""
    return OnlineConfig(r_m=1.0, k_m=0.65, trip_s=0.0, first_contact_s=0.2, v0_m_s=14.0,
                        omega0_rad_s=3.0, theta0_rad=1.0)


def test_the_roll_direction_is_found_from_the_data(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # the same roll to the left: REP 103 roll rates negative; the same estimates
    cfg, t, w, ref = clean
    mirrored = run_rates(cfg, t, -w)
    assert [e.thetaf_rad for e in mirrored.estimates] == pytest.approx(
        [e.thetaf_rad for e in ref.estimates], rel=1e-9, nan_ok=True)


def test_at_rest_the_total_roll_is_the_integrated_roll_rate(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    cfg, t, w, ref = clean
    assert cfg.trip_s is not None and cfg.theta0_rad is not None
    after = t >= cfg.trip_s
    measured = cfg.theta0_rad + float(np.trapezoid(w[after], t[after]))
    rest = [e for e in ref.estimates if e.phase == Phase.REST]
    assert len(rest) > 50
    for e in rest:
        assert abs(e.thetaf_rad - measured) <= 0.005 * measured
        assert e.thetaf_sd_rad <= 0.01 * measured


def test_at_rest_the_rest_time_is_when_the_roll_rate_fell_under_the_rest_rate(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # as ingest.events marks rest: the last moment over 10 deg/s (here the last sensor
    # sample over it, to within 20 ms), the same at every update at rest,
    # and at least the 0.5 s hold before rest was declared; before rest, later than now
    cfg, t, w, ref = clean
    rest = [e for e in ref.estimates if e.phase == Phase.REST]
    assert len(rest) > 25
    last_over = float(t[np.abs(w) >= cfg.tuning.rest_rate_rad_s][-1])
    assert {e.tf_s for e in rest} == {rest[0].tf_s}
    assert rest[0].tf_s == pytest.approx(last_over, abs=0.02)
    assert rest[0].tf_s <= rest[0].t_s - cfg.tuning.rest_hold_s
    assert all(0.0 < e.tf_sd_s < 0.2 for e in rest)
    rolling = [e for e in ref.estimates if e.phase == Phase.ROLLING]
    assert all(e.tf_s >= e.t_s for e in rolling)

def test_the_rest_time_and_its_sd_do_not_depend_on_the_update_interval(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # the filtered roll rate's own SD grows with the interval (the step it may take since
    # the samples: 7 deg/s at 10 ms, 10 at 20 ms, near the 10 deg/s rest rate); the rest
    # time is judged with the SD of what the samples measured and the rest band instead
    cfg, t, w, ref = clean
    assert cfg.update_s == 0.02
    fast = run_rates(replace(cfg, update_s=0.01), t, w)
    rest20 = [e for e in ref.estimates if e.phase == Phase.REST]
    rest10 = [e for e in fast.estimates if e.phase == Phase.REST]
    assert len(rest10) > 50
    assert rest20[-1].tf_s == pytest.approx(rest10[-1].tf_s, abs=0.02)
    assert rest20[-1].tf_sd_s == pytest.approx(rest10[-1].tf_sd_s, abs=0.02)
    assert all(0.0 < e.tf_sd_s < 0.2 for e in rest10)


def test_until_rest_is_declared_the_bands_hold_the_settling_and_are_scaled(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # the same run without the settling term and at band scale 1: every estimate is the same
    # but for θf's and df's SDs, which before rest have the settling's SDs added in quadrature
    # and are then scaled by the band scale (to 1e-9 rel), and at rest are the same
    cfg, t, w, _ = clean
    tun = replace(cfg.tuning, band_scale=0.7)
    ref = run_rates(replace(cfg, tuning=tun), t, w)
    bare = run_rates(replace(cfg, tuning=replace(tun, settle_sd_rad=0.0, settle_sd_m=0.0,
                                            band_scale=1.0)), t, w)
    assert len(bare.estimates) == len(ref.estimates)
    moving = at_rest = 0
    for a, b in zip(ref.estimates, bare.estimates, strict=True):
        assert (a.t_s, a.phase, a.thetaf_rad, a.df_m) == (b.t_s, b.phase, b.thetaf_rad, b.df_m)
        if a.trip_s is None or a.t_s < a.trip_s:
            continue
        if a.phase == Phase.REST:
            at_rest += 1
            assert (a.thetaf_sd_rad, a.df_sd_m) == (b.thetaf_sd_rad, b.df_sd_m)
        else:
            moving += 1
            assert a.thetaf_sd_rad == pytest.approx(
                0.7 * np.hypot(b.thetaf_sd_rad, tun.settle_sd_rad), rel=1e-9)
            assert a.df_sd_m == pytest.approx(0.7 * np.hypot(b.df_sd_m, tun.settle_sd_m),
                                              rel=1e-9)
    assert moving > 100 and at_rest > 50


def test_on_a_tumbling_body_the_roll_angle_is_the_integrated_roll_rate() -> None:
    # a physics rollover (impacts: a staircase roll rate, seven video positions that the model's
    # distance misses by metres): the filtered roll angle stays on the integrated sensor
    # within 0.01 rad (0.6°) all the way, and at rest θf is that total within 0.5 %
    rec = physics_record(physics_test(1032), "rate")
    est = run_record(rec)
    measured = measured_roll_angle(rec)
    assert rec.roll_initiation is not None
    after = [e for e in est.estimates if e.t_s > rec.roll_initiation.t_s]
    t = np.array([e.t_s for e in after]) - rec.roll_initiation.t_s
    angle = np.array([e.roll_angle_rad for e in after])
    assert np.max(np.abs(angle - measured(t))) < 0.01
    total = float(measured(t[-1:])[0])
    assert after[-1].phase == Phase.REST
    assert abs(after[-1].thetaf_rad - total) < 0.005 * total


def test_the_distance_stays_uncertain_while_the_roll_goes_on_past_the_models_rest() -> None:
    # the model's roll to rest, then 2 s more (a sensor with 1 deg/s of noise): still, or
    # creeping on at 1 rad/s (data the particles' models, already at rest, do not make).
    # Still, df's SD stays as it was once rest is declared; creeping on, the vehicle moves
    # and the distance discrepancy walks
    sol = _model_roll()
    tf = float(sol.tf_s)
    t = np.arange(0.0, tf, 0.001)
    w = np.asarray(history(sol, t).omega_rad_s)
    t_more = np.arange(tf, tf + 2.0, 0.001)
    noise = np.random.default_rng(3).normal(0.0, np.radians(1.0), t.size + t_more.size)
    ests = {}
    for rate in (0.0, 1.0):
        est = OnlineEstimator(_told())
        for ti, wi in zip(np.concatenate([t, t_more]).tolist(),
                          (np.concatenate([w, np.full(t_more.size, rate)]) + noise).tolist(),
                          strict=True):
            est.push_roll_rate(ti, wi)
        ests[rate] = [e for e in est.estimates if e.t_s >= tf]
    still = [e for e in ests[0.0] if e.phase == Phase.REST]
    assert still and still[0].t_s < tf + 1.0
    assert still[-1].df_sd_m == pytest.approx(still[0].df_sd_m, rel=0.05)
    # creeping, never at rest: by at least the random walk's own 1.7 s (more: the roll still
    # to come is uncertain), in the published SDs (the particles' times the band scale)
    moving = ests[1.0]
    assert all(e.phase != Phase.REST for e in moving)
    then = min(moving, key=lambda e: abs(e.t_s - (tf + 0.3)))
    tun = Tuning()
    assert (moving[-1].df_sd_m ** 2 - then.df_sd_m ** 2
            > 1.7 * (tun.band_scale * tun.distance_walk_m) ** 2)


def test_rest_is_not_absorbing() -> None:
    # the model's roll to rest, 1 s at rest, then a roll of 4 rad/s decelerating to rest
    # again (a sensor with 1 deg/s of noise): the label goes back to rolling, and θf follows
    # the roll angle up
    sol = _model_roll()
    tf = float(sol.tf_s)
    t = np.arange(0.0, tf + 1.0, 0.001)
    w = np.asarray(history(sol, t).omega_rad_s)
    t_more = np.arange(tf + 1.0, tf + 3.5, 0.001)
    w_more = np.maximum(4.0 - 2.5 * (t_more - t_more[0]), 0.0)
    noise = np.random.default_rng(2).normal(0.0, np.radians(1.0), t.size + t_more.size)
    est = OnlineEstimator(_told())
    for ti, wi in zip(np.concatenate([t, t_more]).tolist(),
                      (np.concatenate([w, w_more]) + noise).tolist(), strict=True):
        est.push_roll_rate(ti, wi)
    phases = [(e.t_s, e.phase) for e in est.estimates]
    first_rest = next(ts for ts, p in phases if p == Phase.REST)
    assert first_rest < tf + 1.0
    resumed = next(ts for ts, p in phases if p == Phase.ROLLING and ts > first_rest)
    assert resumed - (tf + 1.0) <= 0.1
    assert est.estimates[-1].phase == Phase.REST
    total = 1.0 + float(np.trapezoid(np.concatenate([w, w_more]), np.concatenate([t, t_more])))
    assert est.estimates[-1].thetaf_rad == pytest.approx(total, rel=0.01)


def test_before_roll_initiation_there_is_no_prediction() -> None:
    est = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.65))
    out = [e for i in range(50) for e in est.push_roll_rate(0.01 * i, 0.05)]
    assert out and all(e.phase == Phase.PRE_TRIP and np.isnan(e.thetaf_rad) for e in out)
    assert est.trip_speed_assumed


@pytest.mark.parametrize("bad", [{"update_s": 0.0}, {"update_s": float("nan")}, {"r_m": -1.0},
                                 {"tuning": Tuning(particles=10)}, {"position_sd_m": 0.0},
                                 {"angle_sd_rad": float("nan")},
                                 {"tuning": Tuning(likelihood_power=0.0)},
                                 {"tuning": Tuning(likelihood_power=1.5)},
                                 {"tuning": Tuning(settle_sd_rad=-0.1)},
                                 {"tuning": Tuning(settle_sd_m=float("inf"))},
                                 {"tuning": Tuning(band_scale=0.0)},
                                 {"tuning": Tuning(max_gap_s=0.0)}])
def test_a_config_out_of_range_is_refused(bad: dict[str, object]) -> None:
    with pytest.raises(OnlineError, match="online estimator: "):
        OnlineConfig(**{"r_m": 1.0, "k_m": 0.7, **bad})  # type: ignore[arg-type]


def _angle_run(t: np.ndarray, theta: np.ndarray,
               config: OnlineConfig | None = None) -> OnlineEstimator:
    """The estimator over roll angles alone (the clock ticked between them, as a replay
    does), for the model motion of `test_rest_is_not_absorbing` (told ``config``, else
    `_told`)."""
    est = OnlineEstimator(config or _told())
    last = 0.0
    for ti, thi in zip(t.tolist(), theta.tolist(), strict=True):
        for tick in np.arange(last + 0.01, ti - 1e-6, 0.01):
            est.tick(float(tick))
        est.push_roll_angle(ti, thi)
        last = ti
    return est


def test_from_angles_rest_waits_for_the_angles_to_stop() -> None:
    # the model's roll to rest, then 1.5 s more at 30 deg/s (a slow tip-over the model did
    # not predict), then still: read every 0.1 s with 2° errors. Rest is not declared while
    # the angles still climb, and is once they have stopped
    sol = _model_roll()
    tf = float(sol.tf_s)
    t = np.round(np.arange(0.1, tf + 3.5, 0.1), 3)
    theta = np.asarray(history(sol, np.minimum(t, tf)).theta_rad)
    theta = theta + np.radians(30.0) * np.clip(t - tf, 0.0, 1.5)
    theta = theta + np.random.default_rng(3).normal(0.0, np.radians(2.0), t.size)
    est = _angle_run(t, theta)
    first_rest = next(e.t_s for e in est.estimates if e.phase == Phase.REST)
    assert tf + 1.5 <= first_rest <= tf + 2.6


def test_an_estimate_uses_the_samples_stamped_at_its_time() -> None:
    # two runs over the model's roll angles every 0.1 s that differ only in the angle stamped
    # at 1.0 s (20° more in one): the estimates at 1.0 s differ by most of it; before, not
    sol = _model_roll()
    t = np.round(np.arange(0.1, 2.0, 0.1), 3)
    theta = np.asarray(history(sol, t).theta_rad)
    bumped = theta.copy()
    bumped[np.flatnonzero(t == 1.0)] += np.radians(20.0)
    a, b = by_time(_angle_run(t, theta).estimates), by_time(_angle_run(t, bumped).estimates)
    at = min(a, key=lambda ts: abs(ts - 1.0))
    before = min(a, key=lambda ts: abs(ts - 0.99))
    assert np.degrees(b[at].roll_angle_rad - a[at].roll_angle_rad) > 10.0
    assert b[before].roll_angle_rad == a[before].roll_angle_rad


def test_a_vehicle_creeping_on_an_edge_is_not_at_rest() -> None:
    # the model's roll to rest, then 0.8 s creeping on at 8 deg/s (under the 10 deg/s that
    # marks rest, over the sensor's rest rate), then rocking back at 20 deg/s for 0.5 s, then
    # still: rest is declared only after the rocking
    sol = _model_roll()
    tf = float(sol.tf_s)
    t = np.arange(0.0, tf + 3.0, 0.001)
    w = np.asarray(history(sol, np.minimum(t, tf)).omega_rad_s)
    w = np.where((t >= tf) & (t < tf + 0.8), np.radians(8.0), w)
    w = np.where((t >= tf + 0.8) & (t < tf + 1.3), np.radians(-20.0), w)
    w = w + np.random.default_rng(4).normal(0.0, np.radians(1.0), t.size)
    est = OnlineEstimator(_told())
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        est.push_roll_rate(ti, wi)
    first_rest = next(e.t_s for e in est.estimates if e.phase == Phase.REST)
    assert tf + 1.3 + 0.5 - 0.02 <= first_rest <= tf + 1.3 + 0.7


def test_a_vehicle_rocking_back_through_zero_is_not_at_rest() -> None:
    # the model's roll to rest, then, instead of stopping, a rock back at 10 deg/s² for
    # 0.9 s (the roll rate under the sensor's 7 deg/s rest rate for the first 0.7 s, longer
    # than the hold), landing again by 1.2 s, then still: rest is declared only after it
    sol = _model_roll()
    tf = float(sol.tf_s)
    t = np.arange(0.0, tf + 3.0, 0.001)
    w = np.asarray(history(sol, np.minimum(t, tf)).omega_rad_s)
    tau = t - tf
    w = np.where((tau >= 0) & (tau < 0.9), np.radians(-10.0) * tau, w)
    w = np.where((tau >= 0.9) & (tau < 1.2), np.radians(-9.0) * (1.2 - tau) / 0.3, w)
    w = w + np.random.default_rng(6).normal(0.0, np.radians(1.0), t.size)
    est = OnlineEstimator(_told())
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        est.push_roll_rate(ti, wi)
    first_rest = next(e.t_s for e in est.estimates if e.phase == Phase.REST)
    assert tf + 1.2 <= first_rest <= tf + 1.2 + 0.7
    rest = next(e for e in est.estimates if e.phase == Phase.REST)
    assert sum(rest.phase_probability) == pytest.approx(1.0, abs=1e-12)


def test_a_stated_position_error_is_the_one_used() -> None:
    # the model's roll read as angles every 0.1 s to 2 s, then one position 1 m ahead of the
    # model's: told it is good to 0.05 m, the distance estimate moves nearly all the way to
    # it (the share of the way from the estimate without it); told 1 m, under half; told
    # nothing, as told the 0.3 m taken where none is stated
    sol = _model_roll()
    t = np.round(np.arange(0.1, 2.05, 0.1), 3)
    theta = np.asarray(history(sol, t).theta_rad)
    d_ahead = float(np.asarray(history(sol, np.array([2.0])).d_m)[0]) + 1.0

    def moved(stated: float | None) -> float:
        at = []
        for position in (False, True):
            est = _angle_run(t, theta, replace(_told(), position_sd_m=stated))
            if position:
                est.push_position(2.0, d_ahead)
            est.tick(2.0)
            at.append(by_time(est.estimates)[2.0].distance_m)
        return (at[1] - at[0]) / (d_ahead - at[0])

    tight, loose, default = moved(0.05), moved(1.0), moved(None)
    assert 0.8 < tight <= 1.0 and 0.0 < loose < 0.6 and loose < default < tight
    assert default == pytest.approx(moved(Tuning().position_sd_m), abs=1e-12)


def test_the_rolling_shapes_a_user_can_choose() -> None:
    from fit.online import ROLLING_SHAPES, rolling_shape

    assert rolling_shape("physics") == Tuning()
    paper = rolling_shape("paper", replace(Tuning(), particles=200))
    assert (paper.shape_median, paper.shape_sd_log, paper.particles) == (1.0, 0.0, 200)
    assert set(ROLLING_SHAPES) == {"physics", "paper"}
    with pytest.raises(OnlineError, match="rolling shape 'cylinder' is not one of physics"):
        rolling_shape("cylinder")


def test_an_estimator_that_keeps_no_estimates_returns_the_same_ones(
        clean: tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]) -> None:
    # the node's: what each push returns is what a keeping estimator keeps, and nothing grows
    cfg, t, w, kept = clean
    live = OnlineEstimator(cfg, keep_estimates=False)
    returned: list[Estimate] = []
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        returned += live.push_roll_rate(ti, wi)
    assert live.estimates == []
    assert len(returned) == len(kept.estimates) > 100
    assert [repr(e) for e in returned] == [repr(e) for e in kept.estimates]  # NaN as NaN
    assert any(e.phase == Phase.REST for e in returned)
