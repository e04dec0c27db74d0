"""Metadata out of its type or physical range is refused with the key and its value named,
never stored: test.yaml, position.csv and --trip-time."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from rollover_ros.cli import main

AN = Path(__file__).resolve().parents[2] / "bags" / "AN"


def _folder(tmp_path: Path, old: str, new: str, name: str = "test.yaml") -> Path:
    folder = tmp_path / "AN"
    shutil.copytree(AN, folder)
    text = (folder / name).read_text(encoding="utf-8")
    assert old in text
    (folder / name).write_text(text.replace(old, new, 1), encoding="utf-8")
    return folder


@pytest.mark.parametrize(("old", "new", "said"), [
    ("rest_distance_ft: 248.9", "rest_distance_ft: -248.9", "rest_distance_ft = -248.9"),
    ("total_roll_rolls: 6.051", "total_roll_rolls: -6", "total_roll_rolls = -6"),
    ("total_roll_rolls: 6.051", "total_roll_rolls: 1.0e+308", "total_roll_rolls = 1e+308"),
    ("speed_mph: 54.0", "speed_mph: -54", "speed_mph = -54"),
    ("surface: pavement/dirt", "surface: ice", "surface = 'ice'"),
    ("k_ft: 2.25", "k_ft: 30", "vehicle k = 9.144 m"),
    ("r_ft: 3.66", "r_ft: 1e18", "vehicle r = 3.048e+17 m"),
])
def test_a_test_yaml_value_out_of_range_is_refused(tmp_path: Path, old: str, new: str,
                                                   said: str,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    folder = _folder(tmp_path, old, new)
    assert main(["inspect", str(folder)]) == 1
    err = capsys.readouterr().err
    assert said in err and "test.yaml" in err and len(err.strip().splitlines()) == 1


def test_provenance_that_is_not_a_mapping_is_refused(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    import yaml

    folder = tmp_path / "AN"
    shutil.copytree(AN, folder)
    meta = yaml.safe_load((folder / "test.yaml").read_text(encoding="utf-8"))
    meta["provenance"] = True
    (folder / "test.yaml").write_text(yaml.safe_dump(meta), encoding="utf-8")
    assert main(["inspect", str(folder)]) == 1
    assert "provenance = True: must be a mapping" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["-52.14", "1e18"])
def test_a_distance_out_of_range_in_position_csv_is_refused(
        tmp_path: Path, bad: str, capsys: pytest.CaptureFixture[str]) -> None:
    folder = _folder(tmp_path, "0.667,52.14", f"0.667,{bad}", "position.csv")
    assert main(["inspect", str(folder)]) == 1
    err = capsys.readouterr().err
    assert "position.csv: line 2: distance_ft" in err and "0–10 km" in err


def test_a_test_yaml_not_in_utf8_is_a_clear_error(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "AN"
    shutil.copytree(AN, folder)
    data = (folder / "test.yaml").read_bytes()
    (folder / "test.yaml").write_bytes(data[:100] + b"\xfd" + data[101:])
    assert main(["inspect", str(folder)]) == 1
    assert "test.yaml: not UTF-8 text" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["nan", "inf", "1e308"])
def test_a_trip_time_that_is_not_finite_is_a_usage_error(
        bad: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["ingest", str(AN), "--trip-time", bad, "-o", str(tmp_path / "x.mcap")])
    assert exc.value.code == 2
    assert "--trip-time" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
