"""Every ``--json`` output parses with a strict parser (NaN and Infinity rejected) and names
the rollover version; data-derived ones say whether the data are synthetic."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from rollover_ros.cli import main

BAGS = Path(__file__).resolve().parents[2] / "bags"


def _refuse(constant: str) -> Any:
    raise ValueError(f"not strict JSON: {constant}")


@pytest.mark.parametrize("args", [
    ["speed", "--distance-ft", "150", "--rolls", "4.5", "--r-ft", "3.6", "--k-ft", "2.25",
     "--surface", "dirt", "--json"],
    ["model", "--test", "S0", "--json"],
    ["fit", str(BAGS / "A1.mcap"), "--json"],
    ["inspect", str(BAGS / "A1.mcap"), "--json"],
    ["inspect", str(BAGS / "S1" / "can.asc"), "--json"],
    ["ingest", str(BAGS / "AN"), "-o", "{tmp}/an.mcap", "--json"],
    ["estimate", str(BAGS / "O5.mcap"), "-o", "{tmp}/o5.mcap", "--json"],
    ["table3", "--bags", str(BAGS), "--json"],
    ["table3", "--from-paper", "--json"],
    ["speed", "--validate", "--draws", "100000", "--json"],
])
def test_json_outputs_are_strict(args: list[str], capsys: pytest.CaptureFixture[str],
                                 tmp_path: Path) -> None:
    assert main([a.replace("{tmp}", str(tmp_path)) for a in args]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=_refuse)
    assert doc["rollover_version"] not in ("", None)
    if args[0] in ("fit", "estimate") or args[:2] == ["table3", "--bags"]:
        assert doc["synthetic"] is True
    if args[0] == "table3":
        cells = doc["tests"]["S1"]
        assert cells and all(c["lo90"] is None for c in cells.values())  # none asked for


def test_the_speed_json_has_null_where_a_tenth_has_too_few_draws(
        capsys: pytest.CaptureFixture[str]) -> None:
    # this scene's ω0 has no draws in its highest tenth: that median is unknown, not NaN
    assert main(["speed", "--distance-ft", "150", "--rolls", "4.5", "--r-ft", "3.6", "--k-ft",
                 "2.25", "--surface", "dirt", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=_refuse)
    assert None in doc["sensitivity_median_m_s"]["ω0"]


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    out = capsys.readouterr().out.split()
    assert out[0] == "rollover" and out[1][0].isdigit()
