"""fit.online.filtering: the particles and the discrepancy filter moved through time and
weighted by each sample."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit.model import RolloverParams, solve
from fit.online import OnlineConfig, Tuning
from fit.online.discrepancy import ANGLE, ANGLE_H, FAST, GAIN, RATE_H, Discrepancy
from fit.online.filtering import Filter
from fit.online.trajectory import Trajectories
from ingest.record import Channel
from ingest.replay import run_record
from ingest.synth.physics_tests import physics_record, physics_test
from tests.fit.online.helpers import G_M_S2, K_M, R_M, TRIP, draw


def _filter(seed: int = 1) -> Filter:
    cfg = OnlineConfig(r_m=R_M, k_m=K_M, g_m_s2=G_M_S2)
    tu = Tuning()
    p = draw(400, seed)
    disc = Discrepancy(tu)
    disc.start(TRIP.theta0_sd, tu.radius_sd_rel * cfg.r_m)
    return Filter(p, disc, cfg, 0.0, np.random.default_rng(seed + 1))


def _angles(f: Filter, t_s: float) -> np.ndarray:
    return np.asarray(f.at(t_s).theta_rad + f.p.disc[:, ANGLE])


def test_an_intervals_samples_are_its_average_roll_rate() -> None:
    # 1 kHz samples of a roll rate stepping between 2 and 6 rad/s from one interval to the
    # next: every particle's filtered angle gains what the interval's samples integrate to
    # (20 or 60 mrad), whatever its own model did, and GAIN is back to 0 at each update;
    # every third interval has lost its first sample, and is still an average (`COVERED`)
    f = _filter()
    for k in range(1, 21):
        rate = 2.0 if k % 2 else 6.0
        before = _angles(f, (k - 1) * 0.01)
        first = 2 if k % 3 == 0 else 1
        samples = [((k - 1) * 0.01 + i * 0.001, rate) for i in range(first, 11)]
        f.rate_interval(k * 0.01, samples)
        gained = _angles(f, k * 0.01) - before
        np.testing.assert_allclose(gained, rate * 0.01, atol=1e-4)
        assert np.all(f.p.disc[:, GAIN] == 0.0)
    # the next samples are screened about the filtered roll rate
    centre, allowance = f.rate_gate
    assert 2.0 < centre < 10.0 and Tuning().rate_jump_rad_s < allowance < np.inf
    # what the samples measured, they measured to about the sensor's noise over their
    # number (1 deg/s / √10), once the particles agree: far under the filtered rate's own
    # SD now, which holds the step the rate may have taken since (FAST's)
    measured = f.measured_sd_rad_s
    assert measured is not None and measured == pytest.approx(np.radians(1.0) / np.sqrt(10),
                                                              rel=0.2)
    assert np.sqrt(f.disc.P[FAST, FAST]) > 10 * measured
    f.rate_interval(0.22, [])  # an interval without samples measured nothing
    assert f.measured_sd_rad_s is None


def test_a_slow_sensors_sample_is_a_point_value() -> None:
    # one sample per interval cannot say what the rate averaged over it: it is taken at its
    # time, and still moves the filtered roll rate toward it
    f = _filter()
    st = f.at(0.01)
    model = float(np.dot(f.p.weights, st.omega_rad_s))
    f.rate_interval(0.01, [(0.01, model + 1.0)])
    centre, _ = f.rate_gate
    assert model + 0.5 < centre < model + 1.0 + 1e-6


def test_clipped_samples_hold_the_roll_rate_at_least_at_the_range_limit() -> None:
    # 0.2 s of samples all clipped at 2 rad/s above what the particles' models roll at:
    # no value, only that bound, at each update; the filtered roll rate, and the gate
    # the next sample meets, come up to the limit
    f = _filter()
    model = float(np.dot(f.p.weights, f.at(0.01).omega_rad_s))
    limit = model + 2.0
    for k in range(1, 21):
        f.rate_interval(k * 0.01, [], [limit] * 10)
        st = f.at(k * 0.01)
    filtered = float(np.dot(f.p.weights, st.omega_rad_s + f.p.disc @ RATE_H))
    assert filtered > limit - 0.1
    assert f.rate_gate[0] == pytest.approx(filtered, abs=1e-9)
    f.rate_interval(0.22, [], [-limit] * 10)  # the other way: at least as far below
    st = f.at(0.22)
    assert float(np.dot(f.p.weights, st.omega_rad_s + f.p.disc @ RATE_H)) < filtered


def test_a_sample_the_screen_refuses_leaves_the_state_as_it_was() -> None:
    f = _filter()
    disc, logw = f.p.disc.copy(), f.p.logw.copy()
    seen: list[tuple[float, float]] = []

    def refuse(centre: float, allowance: float) -> bool:
        seen.append((centre, allowance))
        return False

    assert not f.observe("position", 0.1, 500.0, refuse)
    assert len(seen) == 1 and abs(seen[0][0] - 500.0) > seen[0][1]
    np.testing.assert_array_equal(f.p.logw, logw)
    np.testing.assert_array_equal(f.p.disc, disc)
    # one it lets in moves the filtered angle toward it
    before = float(np.dot(f.p.weights, _angles(f, 0.1)))
    assert f.observe("roll_angle", 0.1, before + 0.05, lambda c, a: True)
    assert float(np.dot(f.p.weights, _angles(f, 0.1))) > before + 0.01


def test_the_interval_to_the_next_step_holds_the_angle_in_it() -> None:
    f = _filter()
    st = f.at(0.3)
    f.advance(0.3)
    angle = float(np.dot(f.p.weights, _angles(f, 0.3)))
    span = (angle - 0.2, angle - 0.1)  # the data say the roll is behind the particles
    f.censor(st, span)
    after = float(np.dot(f.p.weights, _angles(f, 0.3)))
    assert span[0] - 0.02 < after < span[1] + 0.02


def test_a_step_is_judged_by_the_filter_without_the_censoring() -> None:
    # the censoring holds the roll short of a step the video missed; the next step that
    # comes is judged against the roll the particles make without that hold
    f = _filter()
    st = f.at(0.3)
    f.advance(0.3)
    angle = float(np.dot(f.p.weights, _angles(f, 0.3)))
    f.censor(st, (-np.inf, angle - 0.5))
    held = float(np.dot(f.p.weights, _angles(f, 0.3)))
    assert f.p.disc_free is not None
    free = float(np.dot(f.p.weights, f.at(0.3).theta_rad + f.p.disc_free @ ANGLE_H))
    assert held < angle - 0.45 and free > held + 0.3
    seen: list[float] = []

    def refuse(centre: float, allowance: float) -> bool:
        seen.append(centre)
        return False

    assert not f.observe("roll_angle", 0.3, free + 100.0, refuse)
    assert seen == [pytest.approx(free, abs=1e-9)]


def test_steps_missed_by_the_video_do_not_shut_out_the_later_ones() -> None:
    # P1001 as quarter-roll video with three steps in a row taken out (an occluded
    # three-quarter roll): every later step is still used, and the roll ends as it does with
    # them all
    record = physics_record(physics_test(1001), "video")
    angles = record.roll_angle
    assert angles is not None
    gone = np.zeros(angles.t_s.size, dtype=bool)
    gone[angles.t_s.size // 3: angles.t_s.size // 3 + 3] = True
    kept = Channel(angles.t_s[~gone], angles.values[~gone], angles.unit, angles.source,
                   angles.flags[~gone], angles.error_sd)
    missed = replace(record, roll_angle=kept)
    whole, holed = run_record(record), run_record(missed)
    assert holed.counters.outlier == 0 and holed.counters.total() == whole.counters.total()
    assert holed.estimates[-1].thetaf_rad == pytest.approx(whole.estimates[-1].thetaf_rad,
                                                           rel=0.005)
    assert holed.estimates[-1].df_m == pytest.approx(whole.estimates[-1].df_m, rel=0.01)


def test_one_wrong_position_let_in_does_not_shut_out_the_right_ones() -> None:
    # P1005 with the roll-rate sensor and six video positions, one more read 24 m short just
    # before the second: the gate lets it in (the prediction is still wide), and the true
    # positions after it, far from the state it left, agree with each other in how far
    # off they are: taken, and df ends where the whole record's does
    record = physics_record(physics_test(1005), "rate")
    d = record.distance
    assert d is not None
    i = 1
    wrong = Channel(np.insert(d.t_s, i, d.t_s[i] - 1e-4), np.insert(d.values, i, d.values[i] - 24),
                    d.unit, d.source, np.insert(d.flags, i, 0), d.error_sd)
    whole, misread = run_record(record), run_record(replace(record, distance=wrong))
    assert misread.counters.resync == 1 and misread.counters.outlier == 1
    assert misread.estimates[-1].df_m == pytest.approx(whole.estimates[-1].df_m, rel=0.01)


def _shape_after_rolling(q_true: float) -> tuple[float, float]:
    """The particles' weighted mean of the rolling shape q after 1 kHz roll rates of a
    model roll of shape ``q_true`` up to 70 % of its rolling time, and its prior mean."""
    cfg = OnlineConfig(r_m=R_M, k_m=K_M, g_m_s2=G_M_S2)
    tu = Tuning()
    p = draw(400, 5, shape=(tu.shape_median, tu.shape_sd_log))
    prior = float(np.mean(p.traj.q))
    disc = Discrepancy(tu)
    disc.start(TRIP.theta0_sd, tu.radius_sd_rel * cfg.r_m)
    f = Filter(p, disc, cfg, 0.0, np.random.default_rng(6))
    one = np.ones(1)
    sol = solve(RolloverParams(r_m=R_M, k_m=K_M, v0_m_s=18.0 * one, omega0_rad_s=4.0 * one,
                               theta0_rad=1.0 * one, t1_s=0.25 * one, f_s=0.9 * one,
                               h1_m=0.4 * one, h2_m=0.45 * one, g_m_s2=G_M_S2))
    truth = Trajectories.of(sol, q_true * one)
    end = float(sol.t2_s[0] + 0.7 * (sol.tf_s[0] - sol.t2_s[0]))
    for k in range(1, int(end / 0.01)):
        times = (k - 1) * 0.01 + 0.001 * np.arange(1, 11)
        f.rate_interval(k * 0.01, [(t, float(truth.at(t).omega_rad_s[0])) for t in times])
    return float(np.dot(f.p.weights, f.p.traj.q)), prior


def test_the_roll_rates_weigh_the_rolling_shape() -> None:
    # the same roll with the paper's constant deceleration (q = 1) and with a roll rate that
    # holds up, then falls ever faster (q = 0.45): by 70 % of the rolling time the particles'
    # shapes have moved apart, the constant deceleration's up toward 1. Only a little (0.66
    # and 0.74 from a prior mean of 0.64): before the end a power law of another q and another
    # rolling time, with the discrepancy's deceleration walk, follows the roll rate nearly as
    # well
    steep, prior = _shape_after_rolling(0.45)
    straight, _ = _shape_after_rolling(1.0)
    assert prior < straight
    assert straight - steep > 0.04
    assert abs(steep - prior) < 0.1 and abs(straight - prior) < 0.15
