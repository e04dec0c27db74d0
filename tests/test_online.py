"""The streaming estimator: phases and rest predictions over the sample records; bad input."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fit.model import Phase, RolloverParams, Solution, history, solve
from fit.online import (
    Estimate,
    OnlineConfig,
    OnlineEstimator,
    _at_least_as_wide,
    estimate_record,
    run_record,
)
from fit.units import deg_to_rad
from ingest.mcap_record import read_record
from ingest.record import TestRecord
from ingest.synth.quick import fresh_tests
from rollover_ros.cli import main

BAGS = Path(__file__).resolve().parents[1] / "bags"
# Every test meets every criterion of the node issue: a roll-rate sensor working through the
# roll (S0–S4, A2), roll angles digitised every 0.1 s (O5, T6, O6), quarter-roll video angles
# with a clipped sensor (A1), one that dies before the peak (A8) or none (AN). From roll angles
# alone the rolling phase comes from the full model's posterior (OnlineConfig.full_model); with
# the closed form only, O6 misses the 10 % from half-time (20 %: six angles with 2° of reading
# error over 0.6 s of rolling), reported in docs/online.md.
GOOD = ("S0", "S1", "S2", "S3", "S4", "A2", "O5", "T6", "O6", "A1", "A8", "AN")


def _run(test_id: str, use_given_events: bool = True, full_model: bool = True
         ) -> tuple[list[Estimate], dict[str, float], float, float]:
    record = read_record(BAGS / f"{test_id}.mcap")
    truth = json.loads((BAGS / "truth" / f"{test_id}.json").read_text())["model"]
    assert record.roll_initiation is not None
    assert record.rest_distance_m is not None and record.total_roll_rad is not None
    return (estimate_record(record, use_given_events=use_given_events, full_model=full_model),
            {"t0": record.roll_initiation.t_s, **truth}, record.rest_distance_m,
            record.total_roll_rad)


def _assert_criteria(ests: list[Estimate], truth: dict[str, float], df: float,
                     thf: float) -> None:
    t = np.array([e.t_s for e in ests]) - truth["t0"]
    phase = np.array([int(e.phase) for e in ests])
    changes = np.array([0.0, truth["t1_s"], truth["t2_s"], truth["tf_s"]])
    true_phase = np.select([t < 0, t < changes[1], t < changes[2], t < changes[3]],
                           [Phase.PRE_TRIP, Phase.AIRBORNE, Phase.SLIDING, Phase.ROLLING],
                           Phase.REST)
    far = np.min(np.abs(t[:, None] - changes[None, :]), axis=1) > 0.05
    assert np.mean(phase[far] == true_phase[far]) >= 0.95
    first_rolling = next(i for i, e in enumerate(ests) if e.phase >= Phase.ROLLING)
    assert abs(t[first_rolling] - truth["t2_s"]) <= 0.150
    at = ests[first_rolling]
    assert abs(at.df_m / df - 1) <= 0.25 and abs(at.thetaf_rad / thf - 1) <= 0.25
    for e, te in zip(ests, t, strict=True):
        if te >= 0.5 * truth["tf_s"]:
            assert abs(e.df_m / df - 1) <= 0.10 and abs(e.thetaf_rad / thf - 1) <= 0.10
    after = [e for e, te in zip(ests, t, strict=True) if te >= 0]
    assert np.mean([abs(e.df_m - df) <= e.df_sd_m for e in after]) >= 0.60
    assert np.mean([abs(e.thetaf_rad - thf) <= e.thetaf_sd_rad for e in after]) >= 0.60


@pytest.mark.parametrize("test_id", GOOD)
def test_phases_and_predictions_meet_the_criteria(test_id: str) -> None:
    _assert_criteria(*_run(test_id))


@pytest.mark.parametrize("test_id", ["O5", "T6", "A1", "A8", "AN"])
def test_the_closed_form_alone_meets_the_criteria_on_angle_records_but_o6(test_id: str) -> None:
    # OnlineConfig(full_model=False): the rolling phase from the closed form only (which also
    # runs before the full model takes over and sets the floor of its SDs)
    _assert_criteria(*_run(test_id, full_model=False))


def test_fresh_tests_with_a_sensor_dead_before_the_peak() -> None:
    # bench/online_eval.py --dead-rate: the roll rate ends between first contact and the end
    # of sliding; quarter-roll video angles run on to rest
    for sol, rec in fresh_tests(3, 3, rotation="dead-rate"):
        assert rec.roll_rate is not None and rec.roll_angle is not None
        assert float(sol.t1_s) <= rec.roll_rate.t_s[-1] < float(sol.t2_s)
        assert rec.roll_angle.values[-1] > 0.8 * float(sol.thetaf_rad)


def test_the_full_models_bands_are_at_least_the_closed_forms_on_a_record() -> None:
    # O6, rolling, 0.4 s past the peak (the full model in use): the SDs of θf and df are the
    # closed form's or more; the two runs' draws differ, hence 0.8 at worst (seen 0.95) and
    # the median ≥ 0.97 (seen 1.01). Unwidened, the full model's were about half
    full, _, _, _ = _run("O6")
    closed, _, _, _ = _run("O6", full_model=False)
    ratios = np.array([(e.thetaf_sd_rad / c.thetaf_sd_rad, e.df_sd_m / c.df_sd_m)
                       for e, c in zip(full, closed, strict=True)
                       if e.phase == c.phase == Phase.ROLLING and e.peak_s is not None
                       and e.t_s > e.peak_s + 0.4])
    assert ratios.shape[0] > 100
    assert ratios.min() >= 0.8 and np.median(ratios, axis=0).min() >= 0.97


def test_full_model_draws_are_widened_to_the_closed_forms_spread() -> None:
    # the full model's posterior alone is overconfident: its draws are scaled about their mean
    # to at least the closed form's SD, never narrowed
    rng = np.random.default_rng(1)
    x, w = 10.0 + rng.standard_normal(1000), np.full(1000, 1e-3)
    wide, w_wide = 5.0 + 3.0 * rng.standard_normal(500), rng.uniform(size=500)
    w_wide /= w_wide.sum()

    def stat(v: np.ndarray, wv: np.ndarray) -> tuple[float, float]:
        m = float(np.sum(wv * v))
        return m, float(np.sqrt(np.sum(wv * (v - m) ** 2)))

    out = _at_least_as_wide(x, w, wide, w_wide)
    assert stat(out, w)[0] == pytest.approx(stat(x, w)[0], rel=1e-12)
    assert stat(out, w)[1] == pytest.approx(stat(wide, w_wide)[1], rel=1e-12)
    assert np.array_equal(_at_least_as_wide(wide, w_wide, x, w), wide)


@pytest.mark.parametrize("test_id", ["S0", "S1", "S2", "S3", "A2", "A8", "T6"])
def test_the_criteria_met_when_not_told_the_events(test_id: str) -> None:
    # as the node runs unless given them: roll initiation, first contact and the trip speed
    # (from GPS before trip; T6, digitised angles, from its positions) found by the estimator
    _assert_criteria(*_run(test_id, use_given_events=False))


@pytest.mark.parametrize("test_id", ["O5", "S0", "A1", "A8", "AN"])
def test_phases_only_move_forward(test_id: str) -> None:
    ests = estimate_record(read_record(BAGS / f"{test_id}.mcap"))
    phases = [int(e.phase) for e in ests]
    assert phases == sorted(phases)
    assert phases[-1] == Phase.REST


@pytest.mark.parametrize("test_id", ["A8", "AN"])
def test_rest_from_quarter_roll_angles(test_id: str) -> None:
    # A8's roll rate dies and AN has only quarter-roll video angles: no angle comes after the
    # last quarter roll, so rest is declared once the predicted rest time has passed with less
    # than a quarter roll left, or more than half the draws at rest (A8: 6 ms before the true
    # rest; before, the estimator was left rolling)
    ests, truth, _, _ = _run(test_id)
    rest = next(e for e in ests if e.phase == Phase.REST)
    assert -0.05 <= rest.t_s - truth["t0"] - truth["tf_s"] <= 0.3


def _told(params: RolloverParams, full_model: bool = True) -> OnlineEstimator:
    """An estimator told the vehicle and trip state of ``params`` (roll initiation at 0):
    as a record gives them. ``full_model``: as in `OnlineConfig`."""
    def f(x: object) -> float:
        return float(np.asarray(x))

    return OnlineEstimator(OnlineConfig(
        r_m=f(params.r_m), k_m=f(params.k_m), trip_s=0.0, first_contact_s=f(params.t1_s),
        v0_m_s=f(params.v0_m_s), omega0_rad_s=f(params.omega0_rad_s),
        theta0_rad=f(params.theta0_rad), full_model=full_model))


def test_at_rest_from_quarter_roll_angles_short_of_the_next_step() -> None:
    # the model's roll at exact quarter rolls (the video frame at each crossing), the clock
    # ticking on after the last: it stops 62° past the last step (900°), and no angle at 990°
    # comes. At rest the total roll angle is the draws' (held between the two steps), not the
    # angle carried on along the last roll rate (which put it at 999 ± 2° against the model's
    # 961.7°)
    r, k = 1.1, 0.7
    params = RolloverParams(r_m=r, k_m=k, v0_m_s=15.0, omega0_rad_s=1.5, theta0_rad=0.8,
                            t1_s=0.2, f_s=0.8, h1_m=0.5, h2_m=0.4 * r)
    sol = solve(params)
    tf, thf = float(sol.tf_s), float(sol.thetaf_rad)
    fine = np.arange(0.0, tf, 1e-4)
    theta = np.asarray(history(sol, fine).theta_rad)
    quarter = np.pi / 2
    steps = np.arange(np.ceil(theta[0] / quarter), np.floor(thf / quarter) + 1) * quarter
    times = np.interp(steps, theta, fine)
    est = _told(params)
    for ti, th in zip(times, steps, strict=True):
        est.push_roll_angle(float(ti), float(th))
    for ti in np.arange(times[-1] + 0.01, tf + 0.6, 0.01):
        est.tick(float(ti))
    rest = next(e for e in est.estimates if e.phase == Phase.REST)
    assert abs(rest.t_s - tf) <= 0.1
    final = est.estimates[-1]
    assert steps[-1] <= final.thetaf_rad <= steps[-1] + quarter
    assert abs(final.thetaf_rad / thf - 1) <= 0.005
    assert abs(final.thetaf_rad - thf) <= final.thetaf_sd_rad


def _fresh_video_test(index: int) -> tuple[Solution, TestRecord]:
    """Fresh synthetic test F<index> of ``bench/online_eval.py --fresh N --angles --positions 6
    --seed 3`` (N > index): its model solution and record."""
    return list(fresh_tests(3, index + 1, rotation="angles", positions=6))[-1]


def test_rest_declared_from_quarter_roll_angles_when_the_fit_keeps_it_rolling() -> None:
    # a fresh synthetic test (bench/online_eval.py --fresh 40 --angles --positions 6 --seed 3,
    # F05): the last quarter-roll angle (990°) at 2.73 s, at rest at 1058° at 3.59 s, the rest
    # position at 4.1 s. The mean predicted rest time of draws carried on from the fit stays
    # ahead of the clock; rest is declared once more than half of them are at rest (before, the
    # record ended "rolling" with θf 1088 ± 29°)
    sol, record = _fresh_video_test(5)
    assert record.total_roll_rad is not None
    ests = estimate_record(record)
    rest = next(e for e in ests if e.phase == Phase.REST)
    assert 0.0 <= rest.t_s - float(sol.tf_s) <= 0.35
    assert abs(ests[-1].thetaf_rad / record.total_roll_rad - 1) <= 0.03


def test_a_parabola_through_quarter_roll_angles_on_a_line_is_not_sure_of_itself() -> None:
    # fresh synthetic test F32 (--fresh 40 --angles --positions 6 --seed 3): rolling declared
    # 0.13 s early, then four quarter-roll angles 1/6 s apart lie on a line; the parabola
    # through them claimed α2 = 0 ± 4 deg/s², and θf went to 3.2 times the measured with a
    # ±34° band (80 SDs off). With the residual SD floored by the frames' timing error, the
    # band holds the measured value within 3 SDs throughout
    _, record = _fresh_video_test(32)
    assert record.total_roll_rad is not None
    ests = [e for e in estimate_record(record) if e.t_s > 0]
    assert max(abs(e.thetaf_rad - record.total_roll_rad) / e.thetaf_sd_rad for e in ests) <= 3


@pytest.mark.parametrize("test_id", ["O5", "AN", "A1"])
def test_estimates_at_50_hz_or_more_between_sparse_angles(test_id: str) -> None:
    # digitised angles every 0.1 s, quarter-roll video every 0.1–0.5 s: the estimator moves on
    # with the clock between them (`OnlineEstimator.tick`), an estimate every 10 ms
    ests, truth, _, _ = _run(test_id)
    t = np.array([e.t_s for e in ests]) - truth["t0"]
    during = t[(t > 0) & (t < truth["tf_s"])]
    assert np.max(np.diff(during)) <= 0.02 + 1e-9


def test_video_positions_inform_the_end_of_sliding() -> None:
    # AN: sliding for 2.5 s, quarter-roll angles; its video position at 2.3 s pins the sliding
    # deceleration. Without the positions the prior draws end sliding 0.3 s early (h1/r of the
    # prior) and rolling is declared more than 150 ms from the peak
    record = read_record(BAGS / "AN.mcap")
    truth = json.loads((BAGS / "truth" / "AN.json").read_text())["model"]
    assert record.roll_initiation is not None
    t0 = record.roll_initiation.t_s

    def lag(rec: Any) -> float:
        first = next(e for e in estimate_record(rec) if e.phase >= Phase.ROLLING)
        return float(first.t_s - t0 - truth["t2_s"])

    assert abs(lag(record)) <= 0.150
    assert abs(lag(replace(record, distance=None))) > 0.150


@pytest.mark.parametrize("test_id", ["S0", "S4"])
def test_a_slow_fall_after_the_peak_is_still_seen_within_150_ms(test_id: str) -> None:
    # S0 (two sliding parts) and S4 (h2/r far above the prior): the knot in the integrated roll
    # rate shows the peak before the smoothed roll rate has fallen far
    ests, truth, _, _ = _run(test_id)
    first = next(e for e in ests if e.phase >= Phase.ROLLING)
    assert 0.0 <= first.t_s - truth["t0"] - truth["t2_s"] <= 0.150
    assert first.peak_s is not None
    assert abs(first.peak_s - truth["t0"] - truth["t2_s"]) <= 0.06


@pytest.mark.parametrize("test_id", ["S3", "S4", "O6"])
def test_rest_once_the_predicted_rest_time_has_passed(test_id: str) -> None:
    # rest is declared when the rolling phase's prediction says it has ended and the roll rate
    # is nearly down, without waiting out the 0.3 s hold (which took S4 0.34 s past rest)
    ests, truth, _, _ = _run(test_id)
    rest = next(e for e in ests if e.phase == Phase.REST)
    assert -0.05 <= rest.t_s - truth["t0"] - truth["tf_s"] <= 0.15


@pytest.mark.parametrize("test_id", ["S0", "S4"])
def test_the_rest_distance_stays_put_at_rest(test_id: str) -> None:
    # at rest nothing moves: the predicted df must not drift over the 1.5 s of data after rest
    # (it did by 0.7 m on S0 while ω2 was dated back from the clamped roll rate)
    ests, _, df, _ = _run(test_id)
    at_rest = [e.df_m for e in ests if e.phase == Phase.REST]
    assert len(at_rest) > 100
    assert max(at_rest) - min(at_rest) <= 0.005 * df
    assert abs(at_rest[-1] / df - 1) <= 0.02


@pytest.mark.parametrize("test_id", ["S0", "S1", "S2", "S3", "S4", "A2", "A8"])
def test_roll_initiation_and_contact_detected_from_the_roll_rate(test_id: str) -> None:
    # not told the events (as the node, unless given them): roll initiation once the roll rate
    # has levelled after the tripping ramp, first contact at the knot where it leaves that level
    record = read_record(BAGS / f"{test_id}.mcap")
    truth = json.loads((BAGS / "truth" / f"{test_id}.json").read_text())["model"]
    assert record.roll_initiation is not None
    t0 = record.roll_initiation.t_s
    est = run_record(record, use_given_events=False)
    assert est.trip_s is not None and est.first_contact_s is not None
    assert abs(est.trip_s - t0) <= 0.02
    assert abs(est.first_contact_s - t0 - truth["t1_s"]) <= 0.02
    if test_id in ("S0", "S4"):  # and on these the peak, found after it, as with given events
        first = next(e for e in est.estimates if e.phase >= Phase.ROLLING)
        assert 0.0 <= first.t_s - t0 - truth["t2_s"] <= 0.150


def test_the_peak_of_a_model_roll_rate_with_impact_bursts() -> None:
    # the model's roll rate (its corner at t2 sharp) with an impact burst 0.3 s before the peak
    # and one 0.25 s after: rolling is declared 0–150 ms after t2 and the peak put within 50 ms
    # (the smoothed-rate rule alone takes 290 ms)
    params = RolloverParams(r_m=0.8, k_m=0.9, v0_m_s=18.0, omega0_rad_s=3.0, theta0_rad=0.8,
                            t1_s=0.25, f_s=0.6, h1_m=0.2, h2_m=0.3)
    sol = solve(params)
    t2 = float(sol.t2_s)
    t = np.arange(0.0, float(sol.tf_s), 0.001)
    w = np.array(history(sol, t).omega_rad_s)
    for tb in (t2 - 0.3, t2 + 0.25):
        x = (t - tb) / 0.025
        w += 0.1 * np.interp(tb, t, w) * (-x * np.exp(0.5 - 0.5 * x * x))
    est = OnlineEstimator(OnlineConfig(r_m=0.8, k_m=0.9, trip_s=0.0, first_contact_s=0.25,
                                       v0_m_s=18.0))
    _feed(est, t, w)
    first = next(e for e in est.estimates if e.phase >= Phase.ROLLING)
    assert 0.0 <= first.t_s - t2 <= 0.150
    assert est.peak_s is not None and abs(est.peak_s - t2) <= 0.05


def _feed(est: OnlineEstimator, t: np.ndarray, w: np.ndarray) -> None:
    for ti, wi in zip(t, w, strict=True):
        est.push_roll_rate(float(ti), float(wi))


def test_bad_samples_are_counted_not_fatal() -> None:
    record = read_record(BAGS / "S2.mcap")
    assert record.roll_rate is not None and record.vehicle is not None
    rate = record.roll_rate
    t, w = rate.t_s.copy(), rate.values.copy()
    w[100:110] = np.nan
    t[200], t[201] = t[201], t[200]  # out of order
    t = np.insert(t, 300, t[300])  # a duplicated stamp
    w = np.insert(w, 300, w[300])
    cfg = OnlineConfig(r_m=record.vehicle.r_m, k_m=record.vehicle.k_m, surface="pavement",
                       clip_rad_s=deg_to_rad(327.67))
    est = OnlineEstimator(cfg)
    _feed(est, t, w)
    c = est.counters
    assert c.nonfinite == 10 and c.out_of_order == 1 and c.duplicate == 1
    assert c.clipped > 100  # the 327.67 deg/s limit was told: the peak is above it
    assert est.phase in (Phase.ROLLING, Phase.REST)
    assert np.isfinite(est.estimates[-1].thetaf_rad)


def test_bad_positions_are_counted() -> None:
    est = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.7, trip_s=0.0, v0_m_s=15.0))
    est.push_position(0.5, float("nan"))
    est.push_position(0.5, 7.0)
    est.push_position(0.4, 6.0)  # before the one already taken
    assert est.counters.nonfinite == 1 and est.counters.out_of_order == 1


def test_a_dead_sensor_does_not_stop_it() -> None:
    record = read_record(BAGS / "S1.mcap")
    assert record.roll_rate is not None and record.vehicle is not None
    rate = record.roll_rate
    t, w = rate.t_s, rate.values.copy()
    w[4000:] = w[4000]  # stuck from 4 s on
    est = OnlineEstimator(OnlineConfig(r_m=record.vehicle.r_m, k_m=record.vehicle.k_m))
    _feed(est, t, w)
    assert est.counters.stuck > 1000
    assert est.estimates


def test_estimate_command_writes_an_mcap(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    from rosbags.highlevel import AnyReader

    from ingest import ros_types as rt

    out = tmp_path / "est.mcap"
    assert main(["estimate", str(BAGS / "S3.mcap"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rolling" in text and "× real time" in text
    with AnyReader([out], default_typestore=rt.typestore()) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns["/rollover/estimate"].msgtype == rt.ESTIMATE
        last: Any = None
        for conn, _, raw in reader.messages(connections=[conns["/rollover/estimate"]]):
            last = reader.deserialize(raw, conn.msgtype)
    assert last is not None and last.phase == Phase.REST
    assert last.rest_distance_m == pytest.approx(read_record(BAGS / "S3.mcap").rest_distance_m,
                                                 rel=0.05)


def test_estimate_command_draws_the_predictions(tmp_path: Path) -> None:
    out = tmp_path / "est.png"
    assert main(["estimate", str(BAGS / "S3.mcap"), "-o", str(tmp_path / "est.mcap"),
                 "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))  # written whole: no temporary file left


def test_the_figure_shows_the_predictions_in_paper_units() -> None:
    from fit.online_figures import estimates_figure
    from fit.units import m_to_ft, rad_to_rolls

    record = read_record(BAGS / "S3.mcap")
    ests = estimate_record(record)
    assert record.rest_distance_m is not None and record.total_roll_rad is not None
    fig = estimates_figure(ests, measured_df_m=record.rest_distance_m,
                           measured_thetaf_rad=record.total_roll_rad)
    rate_ax, df_ax, thf_ax = fig.axes
    # the predicted line, the measured value, time from roll initiation
    df_line, measured = df_ax.get_lines()
    df_x, df_y = np.asarray(df_line.get_xdata()), np.asarray(df_line.get_ydata())
    assert df_y[-1] == pytest.approx(m_to_ft(ests[-1].df_m))
    assert np.asarray(measured.get_ydata())[0] == pytest.approx(
        m_to_ft(record.rest_distance_m))
    assert np.asarray(thf_ax.get_lines()[0].get_ydata())[-1] == pytest.approx(
        rad_to_rolls(ests[-1].thetaf_rad))
    assert record.roll_initiation is not None
    assert df_x[-1] == pytest.approx(ests[-1].t_s - record.roll_initiation.t_s, abs=1e-6)
    # before roll initiation there is no prediction to draw
    assert np.isfinite(df_y).all()
    assert np.asarray(rate_ax.get_lines()[0].get_xdata()).size == len(ests)
    with pytest.raises(ValueError, match="no estimates"):
        estimates_figure([])


def test_estimate_command_full_model_by_default_closed_form_on_request(tmp_path: Path) -> None:
    # O6 (digitised angles only): from half-time on θf is within 10 % of the measured by
    # default (the full model's posterior), 20 % off with --closed-form
    from rosbags.highlevel import AnyReader

    from ingest import ros_types as rt

    record = read_record(BAGS / "O6.mcap")
    truth = json.loads((BAGS / "truth" / "O6.json").read_text())["model"]
    assert record.roll_initiation is not None and record.total_roll_rad is not None
    half_s = record.roll_initiation.t_s + 0.5 * truth["tf_s"]
    measured = record.total_roll_rad

    def worst(*extra: str) -> float:
        out = tmp_path / f"o6{len(extra)}.mcap"
        assert main(["estimate", str(BAGS / "O6.mcap"), "-o", str(out), *extra]) == 0
        errors: list[float] = []
        with AnyReader([out], default_typestore=rt.typestore()) as reader:
            conns = [c for c in reader.connections if c.topic == "/rollover/estimate"]
            for conn, _, raw in reader.messages(connections=conns):
                msg: Any = reader.deserialize(raw, conn.msgtype)
                if msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec >= half_s:
                    errors.append(abs(float(msg.total_roll_angle_rad) / measured - 1))
        assert len(errors) > 100
        return max(errors)

    assert worst() <= 0.10
    assert worst("--closed-form") > 0.15


def test_estimate_command_warns_when_it_assumes_the_trip_speed(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # AN has no GPS and one position in its first second: told its trip speed, nothing to warn
    # of; told nothing, 18 m/s is assumed. T6 (no GPS) has positions every 0.25 s: its trip
    # speed comes from them, and the command says so
    assert main(["estimate", str(BAGS / "AN.mcap"), "-o", str(tmp_path / "a.mcap")]) == 0
    assert "assume" not in capsys.readouterr().err
    assert main(["estimate", str(BAGS / "AN.mcap"), "-o", str(tmp_path / "b.mcap"),
                 "--detect-events"]) == 0
    assert "AN: no trip speed" in capsys.readouterr().err
    assert main(["estimate", str(BAGS / "T6.mcap"), "-o", str(tmp_path / "c.mcap"),
                 "--detect-events"]) == 0
    assert "T6: trip speed" in capsys.readouterr().err


def test_trip_from_digitised_angles_and_speed_from_positions() -> None:
    # not told the events: a digitised graph begins at roll initiation, already past 45°, so
    # roll initiation is its first angle (it was the third, 0.2 s late); the positions of the
    # first second then give the trip speed (T6: 11.6 m/s for 13.0; 18 m/s was assumed)
    record = read_record(BAGS / "T6.mcap")
    assert record.roll_initiation is not None and record.roll_initiation.speed_m_s is not None
    t0 = record.roll_initiation.t_s
    est = run_record(record, use_given_events=False)
    assert est.trip_s is not None and abs(est.trip_s - t0) <= 0.01
    v0 = est.trip_speed_from_positions
    assert v0 is not None and abs(v0 / record.roll_initiation.speed_m_s - 1) <= 0.15
    assert not est.trip_speed_assumed


def test_message_definition_copies_agree() -> None:
    root = Path(__file__).resolve().parents[1]
    assert (root / "ros_interfaces" / "rollover_msgs" / "msg" / "RolloverEstimate.msg"
            ).read_text() == (
        root / "rollover_ros" / "msg" / "RolloverEstimate.msg").read_text()


@pytest.mark.parametrize(("full_model", "h2_tol", "thf_tol"), [(False, 0.05, 0.02),
                                                                (True, 0.08, 0.03)])
def test_roll_deceleration_from_digitised_angles_alone(full_model: bool, h2_tol: float,
                                                        thf_tol: float) -> None:
    # the model's roll angle read every 0.1 s without error, nothing else after trip: 1.2 s
    # past the peak the roll deceleration comes from the angles, not the prior (h2/r 0.55 here
    # against the prior's 0.38 ± 0.08, which would put θf 40 % high), and the total roll angle
    # with it. The closed form: from the refit around the peak (its α2 is the model's to
    # 0.1 deg/s², ± 14 deg/s²); h2 3 % low, θf 0.4 % high. The full model's posterior (the
    # default): h2 5 % low, θf 1.8 % high (it allows the angles at least 1° of error, and the
    # prior pulls)
    r, k = 1.0, 0.65
    params = RolloverParams(r_m=r, k_m=k, v0_m_s=14.0, omega0_rad_s=1.4, theta0_rad=0.8,
                            t1_s=0.2, f_s=0.8, h1_m=0.5, h2_m=0.55 * r)
    sol = solve(params)
    t2, thf = float(sol.t2_s), float(sol.thetaf_rad)
    t = np.round(np.arange(0.0, float(sol.tf_s), 0.1), 3)
    theta = np.array(history(sol, t).theta_rad)
    est = _told(params, full_model=full_model)
    for ti, th in zip(t, theta, strict=True):
        if ti > t2 + 1.2:
            break
        est.push_roll_angle(float(ti), float(th))
    last = est.estimates[-1]
    assert last.phase == Phase.ROLLING
    assert abs(last.h2_m / (0.55 * r) - 1) <= h2_tol
    assert abs(last.thetaf_rad / thf - 1) <= thf_tol


def test_priors_can_leave_a_test_out() -> None:
    # bench/online_eval.py --leave-one-out: S4's h2/r (0.57) is the population's largest
    full = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.6, surface="dirt")).priors
    without = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.6, surface="dirt",
                                           prior_leave_out=("S4",))).priors
    assert "S4" in full.tests and "S4" not in without.tests and len(without.tests) == 11
    assert without.h2_over_r.mean == pytest.approx(0.365, abs=0.002)
    assert full.h2_over_r.mean == pytest.approx(0.382, abs=0.002)


@pytest.mark.parametrize("bad", [{"update_s": 0.0}, {"update_s": float("nan")}, {"r_m": -1.0},
                                 {"prior_draws": 10}])
def test_a_config_out_of_range_is_refused(bad: dict[str, Any]) -> None:
    from fit.fitter import FitError

    with pytest.raises(FitError, match=f"online estimator: {next(iter(bad))} must be"):
        OnlineConfig(**{"r_m": 1.0, "k_m": 0.7, **bad})
