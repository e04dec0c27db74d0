"""The fitter: Table 3 recovered from the 12 records, constraints exact, sound on other data."""

from __future__ import annotations

import builtins
import io
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fit.errors import FitError
from fit.inference.uncertainty import bootstrap, f_s
from fit.model import solve
from fit.model.units import m_to_ft
from fit.table3.refit import FittedTest
from ingest.fit_setup import fit_bags, fit_record
from ingest.mcap_record import read_record
from ingest.synth.quick import random_params, synthetic_record
from rollover_ros.cli import main

BAGS = Path(__file__).resolve().parents[3] / "bags"
# the paper's own numbers disagree here: θ1 = θ0 + ω0·t1 from its printed inputs (docs/table3.md)
PAPER_INCONSISTENT = {("O6", "theta1_rolls")}


@pytest.fixture(scope="module")
def fitted() -> list[FittedTest]:
    real_open = builtins.open
    opened: list[str] = []

    def guarded(file: Any, *args: Any, **kwargs: Any) -> Any:
        opened.append(str(file))
        if "truth" in str(file):
            raise AssertionError(f"the fitter opened the generator's truth: {file}")
        return real_open(file, *args, **kwargs)

    builtins.open = guarded
    io.open = guarded
    try:
        result = fit_bags(BAGS)
    finally:
        builtins.open = real_open
        io.open = real_open
    assert any(name.endswith(".mcap") for name in opened)  # the guard saw the reads
    return result


def test_every_test_is_fitted(fitted: list[FittedTest]) -> None:
    assert [f.test.test_id for f in fitted] == ["O5", "O6", "T6", "S0", "S1", "S2", "S3", "S4",
                                                "A1", "A2", "A8", "AN"]
    assert [f.fit.point.segments for f in fitted] == [1, 1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1]


@pytest.mark.parametrize("test_id", ["O5", "O6", "T6", "S0", "S1", "S2", "S3", "S4", "A1",
                                     "A2", "A8", "AN"])
def test_table3_is_recovered(fitted: list[FittedTest], test_id: str) -> None:
    f = next(x for x in fitted if x.test.test_id == test_id)
    sol = f.fit.point.solution
    pub = f.test.value
    assert abs(float(np.asarray(sol.params.f_s)) - pub("f_s")) <= 0.05
    h1 = np.ravel(sol.params.h1_segments_m())
    assert abs(m_to_ft(float(h1[0])) - pub("h1_ft")) <= 0.15
    if f.test.two_part_sliding:
        assert abs(m_to_ft(float(h1[1])) - pub("h1b_ft")) <= 0.15
    assert abs(m_to_ft(float(np.asarray(sol.params.h2_m))) - pub("h2_ft")) <= 0.15
    assert f.fit.point.r2_trans is not None and f.fit.point.r2_rot is not None
    assert f.fit.point.r2_trans >= pub("R2_trans") - 0.05
    assert f.fit.point.r2_rot >= pub("R2_rot") - 0.05
    derived = [c for c in f.reproduction.cells if c.quantity.column.endswith(
        ("_s", "_g", "_deg_s", "_deg_s2", "_rolls", "_mph", "_ft", "_tf", "_thetaf", "_df"))
        and c.quantity.column not in ("h1_ft", "h1b_ft", "h2_ft")]
    assert len(derived) >= 18
    for cell in derived:
        key = (test_id, cell.quantity.column)
        if key in PAPER_INCONSISTENT:
            assert not cell.within_tolerance
            continue
        within = abs(cell.rel_diff) <= 0.05 or abs(cell.computed - cell.published) <= max(
            cell.quantity.allowance, 0.005 if "." in cell.printed else 0.5)
        assert within, f"{key}: printed {cell.printed}, fitted {cell.computed:.4g}"


def test_constraints_are_met_exactly(fitted: list[FittedTest]) -> None:
    for f in fitted:
        sol, x = f.fit.point.solution, f.fit.setup.inputs
        assert float(sol.df_m) == pytest.approx(float(x.df_m), rel=1e-10)
        assert float(sol.thetaf_rad) == pytest.approx(float(x.thetaf_rad), rel=1e-10)


def test_the_bilinear_model_beats_constant_deceleration(fitted: list[FittedTest]) -> None:
    for f in fitted:
        p = f.fit.point
        assert f.fit.baseline_r2_rot is not None and p.r2_rot is not None
        assert p.r2_rot > f.fit.baseline_r2_rot + 0.3, f.test.test_id
        assert f.fit.baseline_r2_trans is not None and p.r2_trans is not None
        # with only 3 positions (S4) a constant deceleration can pass as close: the rotation
        # is what tells the models apart; on the mean of the two R² the bilinear model wins
        assert p.objective > 0.5 * (f.fit.baseline_r2_trans + f.fit.baseline_r2_rot) + 0.1


def test_clipped_and_failed_sensors_fall_back_to_roll_angles(fitted: list[FittedTest]) -> None:
    for test_id in ("A1", "A8"):
        f = next(x for x in fitted if x.test.test_id == test_id)
        assert f.fit.setup.rot is not None and f.fit.setup.rot.kind == "roll_angle"
        assert any("roll rate not used" in n for n in f.fit.notes)


def test_a_split_is_suggested_for_s0_only(fitted: list[FittedTest]) -> None:
    for f in fitted:
        split = any("one sliding segment does not describe the data" in n for n in f.fit.notes)
        assert split == (f.test.test_id == "S0")


@pytest.mark.parametrize("seed", range(6))
def test_records_made_with_other_parameters_are_fitted(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    params = random_params(rng)
    sol = solve(params)
    rotation = ["rate", "angles"][seed % 2]
    record = synthetic_record(sol, rng, rotation=rotation, positions=3 + seed, measured=None)
    fit = fit_record(record, g_m_s2=params.g_m_s2)
    got = fit.point.solution
    assert fit.point.r2_rot is not None and fit.point.r2_rot > 0.9
    assert fit.point.r2_trans is not None and fit.point.r2_trans > 0.9
    assert float(np.asarray(got.params.f_s)) == pytest.approx(float(np.asarray(params.f_s)),
                                                              abs=0.08)
    assert float(np.asarray(got.params.h2_m)) == pytest.approx(float(np.asarray(params.h2_m)),
                                                               abs=0.05)


def test_an_f_s_at_the_end_of_the_search_range_is_said() -> None:
    # a test made with f_s = 4, beyond the range searched (0.05–3): the fit stops at 3, and
    # says that its parameters are the range's edge; one made within it says nothing of it
    rng = np.random.default_rng(100)
    params = random_params(rng)
    for f_true, edge in ((4.0, True), (float(np.asarray(params.f_s)), False)):
        sol = solve(replace(params, f_s=f_true))
        record = synthetic_record(sol, rng, rotation="rate", measured=None)
        fit = fit_record(record, g_m_s2=params.g_m_s2)
        said = [n for n in fit.notes if "end of the search range" in n]
        assert bool(said) == edge == fit.point.f_s_at_edge, f_true
        if edge:
            assert float(np.asarray(fit.point.params.f_s)) == pytest.approx(3.0, abs=1e-3)
            assert said == ["f_s = 3 is the upper end of the search range (0.05–3): the data "
                            "would take it further, so these parameters are the range's edge, "
                            "not the data's optimum (the model does not describe this test "
                            "well)"]


def test_one_kind_of_data_only() -> None:
    rng = np.random.default_rng(7)
    sol = solve(random_params(rng))
    only_positions = fit_record(synthetic_record(sol, rng, rotation="none", positions=4,
                                                 measured=None))
    assert only_positions.point.r2_rot is None and only_positions.point.r2_trans is not None
    only_angles = fit_record(synthetic_record(sol, rng, rotation="angles", positions=0,
                                              measured=None))
    assert only_angles.point.r2_trans is None and only_angles.point.r2_rot is not None
    assert only_angles.point.r2_rot > 0.99


def test_what_the_fit_lacks_is_named() -> None:
    rng = np.random.default_rng(8)
    sol = solve(random_params(rng))
    record = synthetic_record(sol, rng, rotation="none", positions=0, measured=None)
    with pytest.raises(FitError, match="nothing to fit"):
        fit_record(record)
    full = synthetic_record(sol, rng, measured=None)
    assert full.roll_initiation is not None
    with pytest.raises(FitError, match=r"no speed at roll initiation \(v0\)"):
        fit_record(replace(full, roll_initiation=replace(full.roll_initiation,
                                                         speed_m_s=None)))
    with pytest.raises(FitError, match=r"no first ground contact time \(t1\)"):
        fit_record(replace(full, first_contact_s=None))
    with pytest.raises(FitError, match="leave no slip for the sliding phase"):
        fit_record(replace(full, rest_distance_m=0.5 * float(np.asarray(full.rest_distance_m))))


def test_bootstrap_is_reproducible_and_brackets_the_fit(fitted: list[FittedTest]) -> None:
    f = next(x for x in fitted if x.test.test_id == "S2")
    s = f.fit.setup
    a = bootstrap(s.inputs, s.trans, s.rot, f.fit.point, replicates=60, seed=3)
    b = bootstrap(s.inputs, s.trans, s.rot, f.fit.point, replicates=60, seed=3)
    assert a.interval(f_s) == b.interval(f_s)
    lo, hi = a.interval(f_s)
    point = float(np.asarray(f.fit.point.params.f_s))
    assert lo < point < hi and hi - lo < 0.5
    assert a.failed == 0


def test_fit_command(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["fit", str(BAGS / "S2.mcap"), "--json", "--g", "paper"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["test_id"] == "S2" and out["segments"] == 1
    assert out["quantities"]["f_s"]["si"] == pytest.approx(0.61, abs=0.05)
    assert out["quantities"]["df"]["paper_unit"] == "ft"
    plot = tmp_path / "fit.png"
    assert main(["fit", str(BAGS / "A1.mcap"), "--plot", str(plot)]) == 0
    text = capsys.readouterr().out
    assert "SYNTHETIC" in text and "roll rate not used" in text and "R² rotation" in text
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_table3_command_csv_and_figures(capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    assert main(["table3", "--csv", "-"]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert rows[0].startswith("test_id,vehicle") and len(rows) == 13
    assert main(["table3", "--figures", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "reproduced by fitting the test records" in text
    assert "Cells outside tolerance: 1 of" in text  # O6 θ1, the paper's own inconsistency
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "accelerations.png" in names and "surfaces.png" in names and "fit_S0.png" in names


def test_intervals_cover_the_truth_on_fresh_synthetic_records() -> None:
    """A small version of bench/coverage.py (200 trials there: 94 %, 93.5 %, 95 %)."""
    from fit.inference.uncertainty import h1_m, h2_m

    rng = np.random.default_rng(99)
    names = {"f_s": f_s, "h1": h1_m(0), "h2": h2_m}
    hits = dict.fromkeys(names, 0)
    widths = []
    trials, fitted = 30, 0
    for trial in range(trials):
        params = random_params(rng)
        sol = solve(params)
        record = synthetic_record(sol, rng, rotation="rate" if trial % 2 else "angles")
        try:
            tf = fit_record(record, segments=1, g_m_s2=params.g_m_s2)
        except FitError:  # measured totals that no parameter set meets: said, not guessed
            continue
        fitted += 1
        s = tf.setup
        iv = bootstrap(s.inputs, s.trans, s.rot, tf.point, replicates=100, seed=trial)
        for name, get in names.items():
            lo, hi = iv.interval(get)
            hits[name] += lo <= float(np.ravel(get(sol))[0]) <= hi
        lo, hi = iv.interval(f_s)
        widths.append(hi - lo)
    assert fitted >= 0.9 * trials
    for name, count in hits.items():
        assert count >= 0.75 * fitted, (name, count, fitted)
    assert float(np.median(widths)) < 0.6  # informative, not merely wide


def test_a_subset_of_a_solution_is_the_solution_of_the_subset() -> None:
    # fit.model.take_solution (the streaming estimator's position weights): the same numbers as
    # solving the chosen parameter sets again, two-part sliding included
    from dataclasses import fields

    from fit.model import RolloverParams, flatten, take, take_solution

    n = 7
    params = RolloverParams(r_m=1.0, k_m=0.6, v0_m_s=np.linspace(12.0, 20.0, n),
                            omega0_rad_s=1.5, theta0_rad=0.8, t1_s=0.2,
                            f_s=np.linspace(0.3, 1.2, n),
                            h1_m=np.stack([np.linspace(0.1, 0.6, n), np.full(n, 0.3)], axis=1),
                            h2_m=np.linspace(-0.1, 0.5, n), split_s=np.full((n, 1), 0.5))
    sol = solve(params, invalid="mask")
    idx = np.flatnonzero(sol.valid)[::-1]
    assert 0 < idx.size < n  # h2 ≤ 0 is outside the model: some sets are masked
    got = take_solution(sol, idx)
    want = solve(take(flatten(params, sol.shape), idx))
    for f in fields(want):
        if f.name != "params":
            assert np.array_equal(np.asarray(getattr(got, f.name)),
                                  np.asarray(getattr(want, f.name))), f.name
    assert np.array_equal(np.asarray(got.params.h1_m), np.asarray(want.params.h1_m))


def test_a_fit_carries_its_optimizers_success_and_message() -> None:
    # as scipy.optimize results do: the bags' fits converge (S0 with two sliding segments,
    # by differential evolution; the others by the bounded scalar search)
    for test_id in ("S3", "S0"):
        fit = fit_record(read_record(BAGS / f"{test_id}.mcap"))
        assert fit.point.success and fit.point.message
        assert not any("did not converge" in n for n in fit.point.notes)
