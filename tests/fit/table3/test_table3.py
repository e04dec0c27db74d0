"""Table 3 of the paper recomputed from its printed inputs: every derived cell checked."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from fit.model.paper import columns, published_ave_sd, published_tests
from fit.present.json_out import rollover_version
from fit.present.table3_report import format_table, outside_tolerance, table_csv
from fit.table3.recompute import DERIVED, Reproduction, ave_sd, reproduce, reproduce_all

REFERENCE = Path(__file__).resolve().parents[4] / "shared" / "reference"

# Cells the 3 % rule rejects at the printed inputs, each reachable within the inputs' rounding
# (see docs/table3.md): θ1 = θ0 + ω0·t1 depends on printed inputs alone, the two t2/tf ratios
# combine a t2 and a tf that are each within 1.1 %.
KNOWN_OUTSIDE = {("O6", "theta1_rolls"), ("AN", "theta1_rolls"), ("S1", "t2_over_tf"),
                 ("S3", "t2_over_tf")}

# The rule: 3 % (5 % for S0), or the printed value's rounding where larger: d1 is
# printed in whole feet, θ1, h/r and the ratios to 0.01.
ROUNDING_ALLOWANCE = {"d1_ft": 0.5, "theta1_rolls": 0.005, "h1_over_r": 0.005,
                      "h1b_over_r": 0.005, "h2_over_r": 0.005, "t2_over_tf": 0.005,
                      "theta2_over_thetaf": 0.005, "d2_over_df": 0.005}

REPS = reproduce_all()


def test_twelve_tests_in_the_papers_order() -> None:
    assert [r.test.test_id for r in REPS] == ["O5", "O6", "T6", "S0", "S1", "S2", "S3", "S4",
                                              "A1", "A2", "A8", "AN"]


@pytest.mark.parametrize("rep", REPS, ids=lambda r: r.test.test_id)
def test_every_derived_cell_within_tolerance(rep: Reproduction) -> None:
    rel = 0.05 if rep.test.two_part_sliding else 0.03
    checked = {c.quantity.column for c in rep.cells}
    must = {"t2_s", "tf_s", "omega2_deg_s", "v2_mph", "theta1_rolls", "theta2_rolls",
            "thetaf_rolls", "d1_ft", "d2_ft", "df_ft", "a1_g", "a2_g", "a_overall_g",
            "alpha1_deg_s2", "alpha2_deg_s2", "t2_over_tf", "theta2_over_thetaf", "d2_over_df"}
    assert must <= checked
    for cell in rep.cells:
        diff = abs(cell.computed - cell.published)
        allowance = ROUNDING_ALLOWANCE.get(cell.quantity.column, 0.0)
        within = diff <= max(rel * abs(cell.published), allowance)
        key = (rep.test.test_id, cell.quantity.column)
        if key in KNOWN_OUTSIDE:
            assert not within, f"{key} is now within tolerance: update KNOWN_OUTSIDE and docs"
            assert cell.within_rounding, f"{key}: not even the inputs' rounding reaches it"
        else:
            assert within, (f"{key}: printed {cell.printed}, computed {cell.computed:.4f} "
                            f"({100 * cell.rel_diff:+.2f} %)")
        assert within == cell.within_tolerance


def test_outside_tolerance_is_exactly_the_known_cells() -> None:
    assert {(c.test_id, c.quantity.column) for c in outside_tolerance(REPS)} == KNOWN_OUTSIDE


def test_s0_split_time_and_second_part() -> None:
    s0 = next(r for r in REPS if r.test.test_id == "S0")
    assert s0.split_s is not None
    assert 1.05 < s0.split_s < 1.15  # MODEL_NOTES: "near 1.10 s"
    assert s0.computed("t2_s") == pytest.approx(1.78, abs=1e-6)
    assert s0.computed("omega2_deg_s") == pytest.approx(338, rel=0.01)
    assert s0.computed("alpha1b_deg_s2") == pytest.approx(512, rel=0.05)
    assert s0.computed("alpha1_deg_s2") == pytest.approx(-273, rel=0.05)


def test_single_segment_tests_within_three_percent_where_printed_well() -> None:
    # MODEL_NOTES: the 11 single-segment tests reproduce within 2.7 % in the rows not
    # dominated by rounding (θ1, d1, h/r and the ratios are printed to too few digits)
    coarse = {"theta1_rolls", "d1_ft", "h1_over_r", "h2_over_r", "t2_over_tf",
              "theta2_over_thetaf", "d2_over_df"}
    worst = max(abs(c.rel_diff) for r in REPS if not r.test.two_part_sliding
                for c in r.cells if c.quantity.column not in coarse)
    assert worst < 0.027


def test_o6_theta1_is_reported_as_a_paper_inconsistency() -> None:
    text = format_table(REPS, ave_sd(REPS))
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("! O6 θ1"))
    assert "printed 0.16 rolls, model 0.170 rolls" in line
    assert "θ1 = θ0 + ω0·t1 depends on printed inputs only" in text


def test_ave_sd_matches_the_printed_column() -> None:
    rows = {a.column: a for a in ave_sd(REPS)}
    assert set(rows) == set(published_ave_sd())
    assert rows["h1_ft"].n == 11 and "S0" not in rows["h1_ft"].tests
    assert rows["alpha1_deg_s2"].n == 11
    assert rows["df_ft"].n == 12
    for a in rows.values():
        tol_mean = max(0.03 * abs(a.published_mean.value), a.published_mean.half_digit)
        tol_sd = max(0.1 * a.published_sd.value, 2 * a.published_sd.half_digit)
        assert abs(a.mean - a.published_mean.value) <= tol_mean, a
        assert abs(a.sd - a.published_sd.value) <= tol_sd, a


def test_csv_has_the_reference_columns_and_computed_values() -> None:
    rows = list(csv.DictReader(io.StringIO(table_csv(REPS))))
    assert len(rows) == 12
    assert tuple(rows[0]) == (*columns(), "synthetic", "rollover_version")
    assert {(r["synthetic"], r["rollover_version"]) for r in rows} == {
        ("false", rollover_version())}
    o5 = rows[0]
    assert o5["test_id"] == "O5" and o5["v0_mph"] == "32" and o5["R2_rot"] == "0.82"
    assert float(o5["df_ft"]) == pytest.approx(REPS[0].computed("df_ft"), rel=1e-5)
    assert o5["df_ft"] != "90"  # computed, not copied
    assert rows[1]["h1b_ft"] == "NA"


@pytest.mark.skipif(not REFERENCE.is_dir(), reason="shared/reference not beside the clone")
def test_packaged_copy_equals_the_reference_csv() -> None:
    ref = list(csv.DictReader((REFERENCE / "table2_table3.csv").open(encoding="utf-8")))
    ours = [t.texts for t in published_tests()]
    assert [dict(r) for r in ref] == [dict(t) for t in ours]
    ref_ave = {r["quantity"]: (r["mean"], r["sd"]) for r in
               csv.DictReader((REFERENCE / "table3_ave_sd.csv").open(encoding="utf-8"))}
    assert ref_ave == {k: (m.text, s.text) for k, (m, s) in published_ave_sd().items()}


def test_every_derived_quantity_is_a_reference_column() -> None:
    assert {q.column for q in DERIVED} <= set(columns())


def test_reproduce_is_deterministic() -> None:
    a, b = reproduce(published_tests()[3]), reproduce(published_tests()[3])
    assert [c.computed for c in a.cells] == [c.computed for c in b.cells]


def test_the_csv_with_intervals_has_lo90_and_hi90_columns() -> None:
    from ingest.fit_setup import fit_bags

    bags = Path(__file__).resolve().parents[3] / "bags"
    fitted = fit_bags(bags, uncertainty=True, replicates=40, tests=["S1", "S0"])
    reps = [f.reproduction for f in fitted]
    plain = list(csv.DictReader(io.StringIO(table_csv(reps))))
    banded = list(csv.DictReader(io.StringIO(table_csv(reps, intervals=True,
                                                        synthetic=True))))
    assert "f_s_lo90" not in plain[0]
    for row in banded:
        for col in ("f_s", "h2_ft", "df_ft", "t2_s"):
            lo, value, hi = (float(row[f"{col}_lo90"]), float(row[col]),
                             float(row[f"{col}_hi90"]))
            assert lo <= value <= hi and lo < hi, (row["test_id"], col)
        assert "R2_rot_lo90" not in row
    s0, s1 = sorted(banded, key=lambda r: r["test_id"])
    assert s0["h1b_ft_lo90"] != "" and s1["h1b_ft_lo90"] == ""  # only S0 slides in two parts
    # the columns before the intervals are the plain table's
    paper = [k for k in plain[0] if k not in ("synthetic", "rollover_version")]
    assert [{k: r[k] for k in paper} for r in banded] == [{k: r[k] for k in paper}
                                                          for r in plain]
    assert {r["synthetic"] for r in banded} == {"true"}
