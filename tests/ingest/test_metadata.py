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


@pytest.mark.parametrize(("key", "value", "said"), [
    ("sign", "abc", "roll_rate.sign = 'abc': must be 1 or -1"),
    ("status_ok", "zero", "roll_rate.status_ok = 'zero': must be a whole number"),
    ("status_ok", "[0.5]", "roll_rate.status_ok = [0.5]: must be a whole number"),
    ("message", "0xZZ", "roll_rate.message = '0xZZ': not a frame id"),
])
def test_a_signal_map_value_of_the_wrong_type_is_refused(
        tmp_path: Path, key: str, value: str, said: str,
        capsys: pytest.CaptureFixture[str]) -> None:
    shipped = Path(__file__).resolve().parents[2] / "ingest" / "dbc"
    shutil.copy(shipped / "rollover_rr3k.dbc", tmp_path)
    lines = []
    for line in (shipped / "rollover_rr3k.yaml").read_text(encoding="utf-8").splitlines():
        lines.append(f"  {key}: {value}" if line.strip().startswith(f"{key}:") else line)
    (tmp_path / "map.yaml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    log = AN.parent / "S2" / "can.log"
    assert main(["inspect", str(log), "--map", str(tmp_path / "map.yaml")]) == 1
    assert said in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["speed", "--distance-ft", "150", "--rolls", "4", "--r-ft", "3.6", "--k-ft", "2.2",
     "--surface", "dirt", "--draws", "1e9"],
    ["model", "--test", "S3", "--history", "x.csv", "--dt", "1e-9"],
    ["estimate", str(AN), "-o", "x.mcap", "--update-s", "1e-7"],
])
def test_options_that_would_exhaust_memory_or_time_are_refused(
        argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "must be" in err and ("1000–5e+06" in err or "0.0001–1 s" in err or "0.001–1 s" in err)
