"""Trip-speed reconstruction: calibration on Table 3, physical checks, invalid evidence."""

from __future__ import annotations

import json

import pytest

from fit.errors import SpeedError
from fit.inference.speed import Evidence, estimate, validate
from fit.model.paper import published_tests
from fit.model.priors import Priors
from fit.model.units import ft_to_m, rolls_to_rad
from rollover_ros.cli import main

DIRT = Priors.from_tests(published_tests(), "dirt")
R_M, K_M = ft_to_m(3.6), ft_to_m(2.25)


def test_leave_one_out_coverage_on_table3() -> None:
    rows = validate()
    assert len(rows) == 12
    assert sum(v.covered for v in rows) >= 10
    for v in rows:
        lo, hi = v.estimate.interval_m_s
        assert lo < v.estimate.median_m_s < hi
        assert v.estimate.effective_draws > 50


def test_more_distance_at_the_same_rolls_means_more_speed() -> None:
    medians = [estimate(Evidence(distance_m=d, thetaf_rad=rolls_to_rad(4.0), r_m=R_M,
                                 k_m=K_M), DIRT, seed=1).median_m_s for d in (35.0, 45.0, 60.0)]
    assert medians[0] < medians[1] < medians[2]


def test_weaker_evidence_gives_a_wider_interval() -> None:
    with_rolls = estimate(Evidence(distance_m=45.0, thetaf_rad=rolls_to_rad(4.0), r_m=R_M,
                                   k_m=K_M), DIRT)
    without = estimate(Evidence(distance_m=45.0, r_m=R_M, k_m=K_M), DIRT)
    width = [e.interval_m_s[1] - e.interval_m_s[0] for e in (with_rolls, without)]
    assert width[1] > width[0]


def test_seed_makes_it_reproducible() -> None:
    ev = Evidence(distance_m=45.0, thetaf_rad=rolls_to_rad(4.0), r_m=R_M, k_m=K_M)
    a, b = estimate(ev, DIRT, seed=5), estimate(ev, DIRT, seed=5)
    assert (a.median_m_s, a.interval_m_s) == (b.median_m_s, b.interval_m_s)


@pytest.mark.parametrize(("evidence", "message"), [
    (Evidence(distance_m=-10.0, r_m=R_M, k_m=K_M), "rest distance must be > 0"),
    (Evidence(distance_m=40.0, thetaf_rad=0.0, r_m=R_M, k_m=K_M), "number of rolls must be > 0"),
    (Evidence(distance_m=10.0, thetaf_rad=rolls_to_rad(20.0), r_m=R_M, k_m=K_M),
     "outside what the Table 3 population can do"),
])
def test_invalid_evidence_gets_a_message(evidence: Evidence, message: str) -> None:
    with pytest.raises(SpeedError, match=message):
        estimate(evidence, DIRT, draws=50_000)


def test_unknown_surface() -> None:
    with pytest.raises(SpeedError, match="unknown surface 'ice'"):
        Priors.from_tests(published_tests(), "ice")


def test_speed_command(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["speed", "--distance-ft", "150", "--rolls", "4.5", "--r-ft", "3.6", "--k-ft",
            "2.25", "--surface", "dirt"]
    assert main([*args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 30 < out["v0_median_mph"] < 60
    assert out["v0_interval90_mph"][0] < out["v0_median_mph"] < out["v0_interval90_mph"][1]
    assert set(out["sensitivity_median_m_s"]) == {"f_s", "h1/r", "h2/r", "ω0", "θ0", "t1"}
    assert main([*args[:-2], "--surface", "ice"]) == 1
    assert "unknown surface" in capsys.readouterr().err
    assert main(["speed", "--distance-ft", "150", "--surface", "dirt", "--k-ft", "2"]) == 1
    assert "give the vehicle" in capsys.readouterr().err
    assert main(["speed", "--distance-ft", "150", "--rolls", "0", "--r-ft", "3.6",
                 "--k-ft", "2.25", "--surface", "dirt"]) == 1
    assert "number of rolls must be > 0" in capsys.readouterr().err
