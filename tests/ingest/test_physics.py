"""ingest.synth.physics and physics_tests: the rigid-body rollovers the estimator is validated
on (an independent source), and `rollover synth --physics`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fit.model.units import deg_to_rad
from ingest.errors import IngestError
from ingest.mcap_record import read_record
from ingest.record import SampleFlag
from ingest.synth.physics import STILL_RATE_RAD_S, STILL_SPEED_M_S
from ingest.synth.physics_tests import (
    CHECK_SEEDS,
    CLIP_SHARE,
    DEAD_AT,
    DEV_SEEDS,
    EVAL_SEEDS,
    FAULT_KINDS,
    FRESH_SEEDS,
    KINDS,
    SPLITS,
    other_future,
    physics_record,
    physics_test,
)
from rollover_ros.cli import main


def test_a_seed_gives_the_same_test_every_time() -> None:
    a, b = physics_test(1003), physics_test(1003)
    assert a.truth == b.truth
    assert np.array_equal(a.roll_rate.values, b.roll_rate.values)
    assert physics_test(1004).truth != a.truth


def test_the_rest_position_is_the_one_measured_on_the_ground() -> None:
    # P1011's CG ends 0.75 m short of an earlier video reading (rocking back, and the
    # reading's error): the last position is still the rest position, not the larger reading
    test = physics_test(1011)
    pos = test.positions
    rest = float(np.interp(pos.t_s[-1], test.motion.t_s, test.motion.d_m))
    assert pos.values[-1] == pytest.approx(rest, abs=1e-9)
    assert pos.values[:-1].max() > rest + 0.5
    assert np.all(np.diff(pos.values[:-1]) >= 0)  # the video readings as a rising curve


def test_the_splits_do_not_overlap() -> None:
    splits = [set(seeds) for seeds in SPLITS.values()]
    assert len(splits) == 4
    assert sum(len(s) for s in splits) == len(set().union(*splits)) == 4 * 40
    assert SPLITS["eval"] == EVAL_SEEDS and SPLITS["fresh"] == FRESH_SEEDS
    assert not set(DEV_SEEDS) & set(EVAL_SEEDS) and not set(CHECK_SEEDS) & set(FRESH_SEEDS)


@pytest.mark.parametrize("seed", [1000, 1005, 2003])
def test_a_run_rolls_and_comes_to_rest_losing_energy(seed: int) -> None:
    test = physics_test(seed)
    run, case = test.run, test.case
    assert (run.theta_rad[-1] - run.theta_rad[0]) / (2 * np.pi) >= 1.0
    assert 0.0 < run.first_contact_s < 1.0 and run.first_contact_s <= test.peak_s
    assert run.rest_s < run.t_s[-1]
    after = run.t_s > run.rest_s
    assert np.all(np.abs(run.omega_rad_s[after]) < STILL_RATE_RAD_S)
    assert np.all(np.abs(run.v_m_s[after]) < STILL_SPEED_M_S)
    m, g = case.mass_kg, 9.80665
    energy = (0.5 * m * run.v_m_s**2 + 0.5 * m * case.k_m**2 * run.omega_rad_s**2
              + m * g * run.height_m)
    assert energy[-1] < 0.05 * energy[0]
    # the roll rate is a staircase: most 1 ms steps are small, a few are impacts
    steps = np.abs(np.diff(run.omega_rad_s[run.t_s < run.rest_s]))
    assert np.median(steps) < 0.01 and steps.max() > 0.5
    assert test.truth["df_m"] == pytest.approx(run.d_m[-1])


def test_the_records_of_each_input_kind() -> None:
    test = physics_test(1001)
    for kind in KINDS:
        rec = physics_record(test, kind)
        assert rec.synthetic and "physics engine" in rec.provenance["note"]
        assert rec.total_roll_rad == pytest.approx(test.run.theta_rad[-1])
        assert rec.rest_distance_m == pytest.approx(test.run.d_m[-1])
        assert (rec.roll_rate is not None) == (kind == "rate")
        assert (rec.roll_angle is not None) == (kind != "rate")
        assert rec.distance is not None and rec.gps_speed is not None
        assert rec.gps_speed.t_s.max() < 0  # GPS before trip only
    video = physics_record(test, "video").roll_angle
    assert video is not None
    quarters = video.values / (np.pi / 2)
    assert quarters == pytest.approx(np.round(quarters), abs=1e-9)  # quarter-roll steps
    assert video.error_sd is None  # a quarter-roll step's error is its timing
    digitised = physics_record(test, "digitised")
    assert digitised.roll_angle is not None and digitised.distance is not None
    # the instruments' reading errors are stated, as a video analysis's test.yaml states them
    assert digitised.roll_angle.error_sd == pytest.approx(deg_to_rad(2.0))
    assert digitised.distance.error_sd == pytest.approx(0.1)
    rate = physics_record(test, "rate").distance
    assert rate is not None and rate.error_sd == pytest.approx(0.3)


def test_the_records_with_a_failing_sensor() -> None:
    test = physics_test(1001)
    whole = physics_record(test, "rate").roll_rate
    assert whole is not None and not whole.flags.any()
    video = physics_record(test, "video").roll_angle
    assert video is not None
    for kind in FAULT_KINDS:  # the sensor beside quarter-roll video and the positions
        rec = physics_record(test, kind)
        assert rec.roll_rate is not None and rec.distance is not None
        if kind == "clipped-only":
            assert rec.roll_angle is None
            both = physics_record(test, "clipped").roll_rate
            assert both is not None and np.array_equal(rec.roll_rate.values, both.values)
        else:
            assert rec.roll_angle is not None
            assert np.array_equal(rec.roll_angle.values, video.values)
    clipped = physics_record(test, "clipped").roll_rate
    assert clipped is not None
    limit = CLIP_SHARE * np.max(np.abs(whole.values[whole.t_s >= 0]))
    flagged = clipped.flags == SampleFlag.CLIPPED
    assert 500 < flagged.sum() < whole.t_s.size // 2
    assert np.abs(clipped.values[flagged]) == pytest.approx(limit)
    assert np.all(np.abs(whole.values[flagged]) >= limit)
    assert np.array_equal(clipped.values[~flagged], whole.values[~flagged])
    dead = physics_record(test, "dead").roll_rate
    assert dead is not None
    stuck = dead.flags == SampleFlag.STUCK
    first = int(np.argmax(stuck))
    assert dead.t_s[first] == pytest.approx(DEAD_AT * test.run.rest_s, abs=1e-3)
    assert stuck[first:].all() and not stuck[:first].any()
    assert np.all(dead.values[first:] == whole.values[first - 1])
    with pytest.raises(IngestError, match="unknown input kind 'radar'; one of rate, video, "
                                          "digitised, clipped, dead, clipped-only"):
        physics_record(test, "radar")


def test_digitised_angles_show_the_rocking_back() -> None:
    # P1030 stops on an edge and rocks back by about 40°: the digitised graph shows it (it
    # is read as it is, with a 2° reading error, not as a rising curve)
    test = physics_test(1030)
    angles = test.digitised_angles
    assert angles.values.max() - angles.values[-1] > deg_to_rad(30.0)
    assert angles.values[-1] == pytest.approx(test.run.theta_rad[-1], abs=deg_to_rad(8.0))


def test_synth_physics_writes_files_our_ingest_reads_back(tmp_path: Path) -> None:
    assert main(["synth", "--physics", "--n", "1", "--seed", "1002", "--out",
                 str(tmp_path)]) == 0
    test = physics_test(1002)
    truth = json.loads((tmp_path / "truth" / "P1002.json").read_text())
    assert truth["rest_s"] == pytest.approx(test.run.rest_s)
    assert "SYNTHETIC" in truth["note"]
    for kind in KINDS:
        rec = read_record(tmp_path / f"P1002-{kind}.mcap")
        mem = physics_record(test, kind)
        assert rec.synthetic and rec.total_roll_rad == pytest.approx(mem.total_roll_rad,
                                                                     abs=1e-3)
        assert rec.roll_initiation is not None and mem.roll_initiation is not None
        t0 = rec.roll_initiation.t_s
        if kind == "rate":
            assert rec.roll_rate is not None and mem.roll_rate is not None
            assert rec.roll_rate.t_s - t0 == pytest.approx(mem.roll_rate.t_s, abs=1e-5)
            assert rec.roll_rate.values * rec.roll_direction == pytest.approx(
                mem.roll_rate.values, abs=deg_to_rad(0.05) + 1e-9)
        else:
            assert rec.roll_angle is not None and mem.roll_angle is not None
            assert rec.roll_angle.values == pytest.approx(mem.roll_angle.values,
                                                          abs=deg_to_rad(0.01))
            stated = mem.roll_angle.error_sd
            assert rec.roll_angle.error_sd == (None if stated is None
                                               else pytest.approx(stated, rel=1e-4))
        assert rec.distance is not None and mem.distance is not None
        assert rec.distance.values == pytest.approx(mem.distance.values, abs=0.01)
        assert rec.distance.error_sd == pytest.approx(mem.distance.error_sd, rel=1e-4)
    assert main(["synth", "--physics", "--n", "0", "--out", str(tmp_path)]) == 1


def test_another_future_is_the_same_run_until_it_branches_and_then_its_own() -> None:
    test = physics_test(1001)
    run = test.run
    half = 0.5 * run.rest_s
    before = run.t_s < half
    same = other_future(1001, half, 0)
    assert np.array_equal(same.theta_rad[: before.sum()], run.theta_rad[before])
    assert np.array_equal(same.d_m[: before.sum()], run.d_m[before])
    # from then on other friction draws (a rolling vehicle barely slips: the end moves
    # little), and with the state perturbed by 5 % a roll of its own
    after = ~before
    n = min(len(same.t_s), len(run.t_s))
    assert not np.array_equal(same.omega_rad_s[:n][after[:n]], run.omega_rad_s[:n][after[:n]])
    bumped = other_future(1001, half, 0, perturb_rel=0.05)
    assert np.array_equal(bumped.theta_rad[: before.sum()], run.theta_rad[before])
    i = int(before.sum())
    step = bumped.omega_rad_s[i + 1] / run.omega_rad_s[i + 1] - 1
    assert 0.001 < abs(step) < 0.25
    # the test's own run is not changed by the branching machinery
    assert np.array_equal(physics_test(1001).run.theta_rad, run.theta_rad)
