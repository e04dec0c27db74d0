"""ingest.replay and ``rollover estimate``: records through the estimator, its MCAP and
figure; the priors; the message definition."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fit.model import Phase
from fit.model.units import deg_to_rad
from fit.online import UPDATE_S, OnlineConfig, OnlineError, OnlineEstimator
from ingest import ros_types as rt
from ingest.mcap_record import read_record
from ingest.replay import estimate_record, run_record
from rollover_ros.cli import main

ROOT = Path(__file__).resolve().parents[2]
BAGS = ROOT / "bags"


def test_estimate_command_writes_an_mcap(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    from rosbags.highlevel import AnyReader

    from ingest import ros_types as rt

    out = tmp_path / "est.mcap"
    assert main(["estimate", str(BAGS / "S3.mcap"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rolling" in text and "× real time" in text and "(P 1.00)" in text
    with AnyReader([out], default_typestore=rt.typestore()) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns["/rollover/estimate"].msgtype == rt.ESTIMATE
        last: Any = None
        for conn, _, raw in reader.messages(connections=[conns["/rollover/estimate"]]):
            last = reader.deserialize(raw, conn.msgtype)
    assert last is not None and last.phase == Phase.REST
    assert last.phase_probability[Phase.REST] == pytest.approx(1.0, abs=0.01)
    assert last.rest_distance_m == pytest.approx(read_record(BAGS / "S3.mcap").rest_distance_m,
                                                 rel=0.05)
    # the estimates file is also the record it ran on: its channels and metadata
    source, back = read_record(BAGS / "S3.mcap"), read_record(out)
    assert (back.test_id, back.surface, back.vehicle, back.synthetic) == (
        source.test_id, source.surface, source.vehicle, source.synthetic)
    assert back.channels().keys() == source.channels().keys()
    for name, ch in source.channels().items():
        np.testing.assert_array_equal(back.channels()[name].values, ch.values)
        np.testing.assert_array_equal(back.channels()[name].flags, ch.flags)


def test_estimate_command_draws_the_predictions(tmp_path: Path) -> None:
    out = tmp_path / "est.png"
    assert main(["estimate", str(BAGS / "S3.mcap"), "-o", str(tmp_path / "est.mcap"),
                 "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))  # written whole: no temporary file left


def test_the_figure_shows_the_predictions_in_paper_units() -> None:
    from fit.model.units import m_to_ft, rad_to_rolls
    from fit.present.online_figures import estimates_figure

    record = read_record(BAGS / "S3.mcap")
    ests = estimate_record(record)
    assert record.rest_distance_m is not None and record.total_roll_rad is not None
    fig = estimates_figure(ests, measured_df_m=record.rest_distance_m,
                           measured_thetaf_rad=record.total_roll_rad)
    rate_ax, df_ax, thf_ax = fig.axes
    df_line, measured = df_ax.get_lines()
    df_x, df_y = np.asarray(df_line.get_xdata()), np.asarray(df_line.get_ydata())
    assert df_y[-1] == pytest.approx(m_to_ft(ests[-1].df_m))
    assert np.asarray(measured.get_ydata())[0] == pytest.approx(
        m_to_ft(record.rest_distance_m))
    assert np.asarray(thf_ax.get_lines()[0].get_ydata())[-1] == pytest.approx(
        rad_to_rolls(ests[-1].thetaf_rad))
    assert record.roll_initiation is not None
    assert df_x[-1] == pytest.approx(ests[-1].t_s - record.roll_initiation.t_s, abs=1e-6)
    assert np.isfinite(df_y).all()  # before roll initiation there is no prediction to draw
    assert np.asarray(rate_ax.get_lines()[0].get_xdata()).size == len(ests)
    with pytest.raises(ValueError, match="no estimates"):
        estimates_figure([])


@pytest.mark.parametrize("test_id", ["O5", "AN", "A1"])
def test_estimates_every_update_between_sparse_angles(test_id: str) -> None:
    # digitised angles every 0.1 s, quarter-roll video every 0.1–0.5 s: the clock moves on
    # between them (`OnlineEstimator.tick`), an estimate every update (`UPDATE_S`) from roll
    # initiation
    rec = read_record(BAGS / f"{test_id}.mcap")
    assert rec.roll_initiation is not None
    t = np.array([e.t_s for e in estimate_record(rec) if e.phase != Phase.PRE_TRIP])
    assert np.allclose(np.diff(t), UPDATE_S, atol=1e-6)
    assert t[0] == pytest.approx(rec.roll_initiation.t_s + UPDATE_S, abs=1e-6)
    # up to the record's last sample: the update due then is made at the end
    last = max(float(ch.t_s[-1]) for ch in (rec.roll_rate, rec.roll_angle, rec.distance)
               if ch is not None)
    assert t[-1] == pytest.approx(rec.roll_initiation.t_s
                                  + np.floor((last - rec.roll_initiation.t_s) / UPDATE_S + 1e-6)
                                  * UPDATE_S, abs=1e-6)


def test_trip_from_digitised_angles_and_speed_from_positions(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    # not told the events: a digitised graph begins at roll initiation, already past 45°;
    # the trip speed comes from the positions (T6: no GPS)
    record = read_record(BAGS / "T6.mcap")
    assert record.roll_initiation is not None and record.roll_initiation.speed_m_s is not None
    est = run_record(record, use_given_events=False)
    assert est.trip_s is not None and abs(est.trip_s - record.roll_initiation.t_s) <= 0.01
    v0 = est.trip_speed_from_positions
    assert v0 is not None and abs(v0 / record.roll_initiation.speed_m_s - 1) <= 0.15
    assert not est.trip_speed_assumed
    assert main(["estimate", str(BAGS / "T6.mcap"), "-o", str(tmp_path / "t6.mcap"),
                 "--detect-events"]) == 0
    assert "T6: trip speed" in capsys.readouterr().err
    # without the positions nothing tells the trip speed: the prior's is assumed, and said
    blind = run_record(replace(record, distance=None), use_given_events=False)
    assert blind.trip_speed_assumed and blind.trip_speed_from_positions is None


def test_bad_samples_are_counted_not_fatal() -> None:
    record = read_record(BAGS / "S2.mcap")
    assert record.roll_rate is not None and record.vehicle is not None
    rate = record.roll_rate
    t, w = rate.t_s.copy(), rate.values.copy()
    w[100:110] = np.nan
    t[200], t[201] = t[201], t[200]  # out of order
    t = np.insert(t, 300, t[300])  # a duplicated stamp
    w = np.insert(w, 300, w[300])
    est = OnlineEstimator(OnlineConfig(r_m=record.vehicle.r_m, k_m=record.vehicle.k_m,
                                       clip_rad_s=deg_to_rad(327.67)))
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        est.push_roll_rate(ti, wi)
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
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        est.push_roll_rate(ti, wi)
    assert est.counters.stuck > 1000
    assert est.estimates and np.isfinite(est.estimates[-1].thetaf_rad)


def test_a_record_without_a_vehicle_or_rotation_is_refused() -> None:
    record = read_record(BAGS / "S3.mcap")
    with pytest.raises(OnlineError, match=r"no vehicle \(r, k\); give it in test.yaml"):
        run_record(replace(record, vehicle=None))
    with pytest.raises(OnlineError, match=r"no roll rate or roll angle .*the record has "
                       r"distance, gps speed; add"):
        run_record(replace(record, roll_rate=None, roll_angle=None))


def test_priors_can_leave_a_test_out() -> None:
    # S4's h2/r (0.57) is the population's largest
    full = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.6, surface="dirt")).priors
    without = OnlineEstimator(OnlineConfig(r_m=1.0, k_m=0.6, surface="dirt",
                                           prior_leave_out=("S4",))).priors
    assert "S4" in full.tests and "S4" not in without.tests and len(without.tests) == 11
    assert without.h2_over_r.mean == pytest.approx(0.365, abs=0.002)
    assert full.h2_over_r.mean == pytest.approx(0.382, abs=0.002)


def test_message_definition_copies_agree() -> None:
    package = sorted(p.name for p in (ROOT / "ros_interfaces" / "rollover_msgs" / "msg").iterdir())
    assert package == sorted(p.name for p in (ROOT / "rollover_ros" / "msg").iterdir()) == \
        sorted(f"{t.rsplit('/', 1)[-1]}.msg" for t in rt.ROLLOVER_MSGS)
    for name in package:
        assert (ROOT / "ros_interfaces" / "rollover_msgs" / "msg" / name).read_text() == \
            (ROOT / "rollover_ros" / "msg" / name).read_text(), name
