"""The `rollover` command line: help, table3, model, errors without tracebacks."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fit.present.json_out import rollover_version
from rollover_ros.cli import main


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_help_explains_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for word in ("table3", "model", "SI inside", "9.80665", "32.2 ft/s²"):
        assert word in text
    for sub, words in (("table3", ["--from-paper", "--csv", "ft, s, mph"]),
                       ("model", ["--v0-mph", "--v0-m-s", "--split-s", "--history", "--g"])):
        with pytest.raises(SystemExit):
            main([sub, "--help"])
        text = capsys.readouterr().out
        for word in words:
            assert word in text, (sub, word)


def test_table3_from_paper_prints_published_and_model(capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    status, out, _ = run(capsys, "table3", "--from-paper")
    assert status == 0
    df = next(line for line in out.splitlines() if line.startswith("df (ft)"))
    assert df.split()[2:5] == ["90", "65", "69"]
    assert "Ave ± SD" in out and "Cells outside tolerance: 4 of" in out
    assert "! O6 θ1" in out


def test_table3_csv_to_file_is_complete(capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    target = tmp_path / "t3.csv"
    status, _, err = run(capsys, "table3", "--from-paper", "--csv", str(target))
    assert status == 0 and "wrote" in err
    rows = list(csv.DictReader(target.open(encoding="utf-8")))
    assert [r["test_id"] for r in rows][:3] == ["O5", "O6", "T6"]
    assert float(rows[3]["t2_s"]) == pytest.approx(1.78, abs=1e-5)
    assert list(tmp_path.iterdir()) == [target]  # no temporary file left


def test_table3_without_records_says_what_to_do(capsys: pytest.CaptureFixture[str],
                                                tmp_path: Path) -> None:
    status, _, err = run(capsys, "table3", "--bags", str(tmp_path))
    assert status == 1 and "no record for test O5" in err and "rollover synth" in err


def test_model_from_a_test_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(capsys, "model", "--test", "o5", "--json")
    assert status == 0
    res = json.loads(out)["quantities"]
    assert res["df"]["paper_unit"] == "ft" and res["df"]["paper"] == pytest.approx(90, rel=0.03)
    assert res["df"]["si"] == pytest.approx(res["df"]["paper"] * 0.3048, rel=1e-12)
    assert res["thetaf"]["paper"] == pytest.approx(3.5, rel=0.03)


def test_model_override_and_history(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out_csv = tmp_path / "h.csv"
    status, out, _ = run(capsys, "model", "--test", "S0", "--v0-m-s", "16",
                         "--history", str(out_csv), "--dt", "0.05")
    assert status == 0 and "split at" in out
    rows = list(csv.DictReader(out_csv.open(encoding="utf-8")))
    assert rows[0]["phase"] == "airborne" and rows[-1]["phase"] == "rest"
    assert float(rows[0]["v_m_s"]) == 16.0
    assert {(r["synthetic"], r["rollover_version"]) for r in rows} == {("true", rollover_version())}


def test_model_errors_are_messages(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(capsys, "model", "--test", "O5", "--h2-ft", "0")
    assert status == 1 and "h2 <= 0: the vehicle never stops rolling" in err
    status, _, err = run(capsys, "model", "--r-ft", "3")
    assert status == 1 and "missing inputs" in err and "--v0-mph" in err
    status, _, err = run(capsys, "model", "--test", "ZZ")
    assert status == 1 and "no test 'ZZ'" in err
    status, _, err = run(capsys, "model", "--test", "O5", "--h1-ft", "1", "2")
    assert status == 1 and "need 1 split time" in err


def test_installed_console_script() -> None:
    exe = shutil.which("rollover", path=str(Path(sys.executable).parent))
    assert exe is not None, "the rollover console script is not installed in this venv"
    out = subprocess.run([exe, "model", "--test", "A1"], capture_output=True, text=True,
                         check=True)
    assert "rest distance from trip" in out.stdout


def test_model_plot_writes_a_png(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    target = tmp_path / "s0.png"
    status, _, err = run(capsys, "model", "--test", "S0", "--plot", str(target))
    assert status == 0 and "wrote" in err
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(tmp_path.iterdir()) == [target]


def test_bad_numbers_are_reported_in_the_unit_given(capsys: pytest.CaptureFixture[str],
                                                     tmp_path: Path) -> None:
    vehicle = ["--rolls", "2", "--r-ft", "3.3", "--k-ft", "2.1", "--surface", "dirt"]
    status, _, err = run(capsys, "speed", "--distance-ft", "-5", *vehicle)
    assert status == 1 and "the rest distance must be > 0, got -5 ft" in err
    status, _, err = run(capsys, "speed", "--distance-m", "nan", *vehicle)
    assert status == 1 and "the rest distance must be > 0, got nan m" in err
    with pytest.raises(SystemExit) as info:  # the option's range: a usage error
        main(["estimate", str(Path(__file__).parents[2] / "bags" / "S3.mcap"), "-o",
              str(tmp_path / "e.mcap"), "--update-s", "0"])
    assert info.value.code == 2 and "'0': must be 0.001–1 s" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_estimate_says_why_no_estimate_came(capsys: pytest.CaptureFixture[str],
                                           tmp_path: Path) -> None:
    # S1 with its roll-rate sensor flagged stuck throughout and no other channel: no sample
    # reaches the estimator, and the error says so by channel, writing nothing
    from dataclasses import replace

    import numpy as np

    from ingest.mcap_record import read_record, write_record
    from ingest.record import SampleFlag

    s1 = read_record(Path(__file__).resolve().parents[2] / "bags" / "S1.mcap")
    assert s1.roll_rate is not None
    dead = replace(s1.roll_rate, flags=np.full_like(s1.roll_rate.flags, SampleFlag.STUCK))
    record = tmp_path / "dead.mcap"
    write_record(replace(s1, roll_rate=dead, roll_angle=None, distance=None, gps_speed=None),
                 record)
    status, _, err = run(capsys, "estimate", str(record), "-o", str(tmp_path / "e.mcap"))
    assert status == 1
    assert (f"S1: the estimator produced no estimate: no usable sample (roll rate 0 of "
            f"{s1.roll_rate.t_s.size} usable; 'rollover inspect' says why the others are "
            "flagged)") in err
    assert not (tmp_path / "e.mcap").exists()


def test_node_parameter_without_a_value_is_a_usage_error(
        capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["node", "-p", "r_m"])
    assert info.value.code == 2 and "'r_m': use NAME=VALUE" in capsys.readouterr().err


def test_the_phase_line_of_estimate_and_node() -> None:
    from rollover_ros.estimate_msg import phase_line

    assert phase_line(-3.0, 0, float("nan"), float("nan"), float("nan"), float("nan")) == (
        "  -3.000 s  pre-trip  no prediction yet")
    # 30.48 m = 100 ft, 4π rad = 2 rolls
    assert phase_line(1.25, 3, 30.48, 3.048, 4 * 3.141592653589793, 3.141592653589793) == (
        "  +1.250 s  rolling   predicted df   100.0 ±  10.0 ft, θf  2.00 ± 0.50 rolls")


def _stderr_on_a_terminal(args: list[str]) -> str:
    """What a command writes to stderr when stderr is a terminal (a pty of 120 columns)."""
    import fcntl
    import os
    import pty
    import struct
    import subprocess
    import sys
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    code = "import sys; from rollover_ros.cli import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.DEVNULL,
                            stderr=slave)
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        out += chunk
    assert proc.wait(timeout=120) == 0
    return out.decode(errors="replace")


def test_progress_is_shown_on_a_terminal_only(capsys: pytest.CaptureFixture[str]) -> None:
    bags = str(Path(__file__).resolve().parents[2] / "bags")
    text = _stderr_on_a_terminal(["table3", "--bags", bags])
    assert "fitting Table 3" in text and "/12 [" in text
    assert main(["table3", "--bags", bags]) == 0
    assert "fitting Table 3" not in capsys.readouterr().err  # not a terminal: no bar


def test_quiet_and_verbose_set_what_goes_to_stderr(capsys: pytest.CaptureFixture[str],
                                                   tmp_path: Path) -> None:
    out_csv = str(tmp_path / "h.csv")
    status, out, err = run(capsys, "model", "--test", "O5", "--history", out_csv)
    assert status == 0 and err == f"wrote {out_csv}\n" and "θf" in out
    status, out, err = run(capsys, "model", "--test", "O5", "--history", out_csv, "-q")
    assert status == 0 and err == "" and "θf" in out  # the result stays on stdout
    # errors are said however quiet; a warning at -q, not at -qq
    status, _, err = run(capsys, "model", "--test", "ZZ", "-qq")
    assert status == 1 and err.startswith("rollover model: error: no test 'ZZ'")
    from dataclasses import replace

    from ingest.mcap_record import read_record, write_record

    bags = Path(__file__).resolve().parents[2] / "bags"
    s1 = read_record(bags / "S1.mcap")  # told no trip speed, and no GPS or positions
    blind = tmp_path / "blind.mcap"
    write_record(replace(s1, roll_initiation=None, gps_speed=None, distance=None), blind)
    for flags, said in ((["-q"], True), (["-qq"], False)):
        status, _, err = run(capsys, "estimate", str(blind), "-o", str(tmp_path / "e.mcap"),
                             *flags)
        assert status == 0 and ("rollover estimate: warning: S1: no trip speed" in err) == said
        assert "wrote" not in err
    for command in ("table3", "fit", "speed", "estimate", "node", "replay", "model", "ingest",
                    "inspect", "synth", "batch"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = capsys.readouterr().out
        assert "-q, --quiet" in text and "-v, --verbose" in text, command


def test_long_commands_show_progress_on_a_terminal_only(tmp_path: Path) -> None:
    bags = Path(__file__).resolve().parents[2] / "bags"
    shown = _stderr_on_a_terminal(["estimate", str(bags / "S1.mcap"), "-o",
                                   str(tmp_path / "e.mcap")])
    assert "estimating S1" in shown and "k samples" in shown
    quiet = _stderr_on_a_terminal(["estimate", str(bags / "S1.mcap"), "-o",
                                   str(tmp_path / "e.mcap"), "-q"])
    assert "estimating" not in quiet and "wrote" not in quiet
    synth = _stderr_on_a_terminal(["synth", "--out", str(tmp_path / "bags"), "O5",
                                   "--no-figures"])
    assert "synthetic tests" in synth and "O5" in synth
    # not a terminal: no bar (the tests' own stderr is a pipe)
    done = subprocess.run([sys.executable, "-m", "rollover_ros", "estimate",
                           str(bags / "S1.mcap"), "-o", str(tmp_path / "e.mcap")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "estimating" not in done.stderr


def test_estimate_updates_at_the_estimators_own_interval_by_default() -> None:
    from fit.online import UPDATE_S
    from rollover_ros.cli import build_parser

    args = build_parser().parse_args(["estimate", "x.mcap", "-o", "y.mcap"])
    assert args.update_s == UPDATE_S
    args = build_parser().parse_args(["estimate", "x.mcap", "-o", "y.mcap", "--update-s", "0.02"])
    assert args.update_s == 0.02


def test_estimate_takes_the_rolling_shape_asked_for(capsys: pytest.CaptureFixture[str],
                                                     tmp_path: Path) -> None:
    # S3 is made with the paper's constant deceleration: with that prior θf is near the
    # measured total when rolling is declared; with the physics bodies' (the default) it is
    # higher (the paper's rolling time at q < 1 rolls further); at rest both give the
    # measured total
    from fit.online import ROLLING_SHAPES

    s3 = str(Path(__file__).resolve().parents[2] / "bags" / "S3.mcap")
    then, last = {}, {}
    for shape in ROLLING_SHAPES:  # every one the estimator has, through the command line
        status, out, _ = run(capsys, "estimate", s3, "-o", str(tmp_path / f"{shape}.mcap"),
                             "--json", "--rolling-shape", shape)
        data = json.loads(out)
        assert status == 0 and data["rolling_shape"] == shape
        rolling = next(c for c in data["phase_changes"] if c["phase"] == "rolling")
        then[shape] = rolling["thetaf_rad"] / data["measured"]["thetaf_rad"] - 1
        last[shape] = data["last"]["thetaf_rad"] / data["measured"]["thetaf_rad"] - 1
        # the rest time: when the roll rate fell under 10 deg/s, not the last update's
        rest = next(c for c in data["phase_changes"] if c["phase"] == "rest")
        assert data["last"]["tf_s"] <= rest["t_s"] - 0.5 < data["last"]["t_s"] - 0.5
        assert 0.0 < data["last"]["tf_sd_s"] < 0.2
    assert abs(then["paper"]) < 0.15 and then["physics"] > then["paper"] + 0.1
    assert abs(last["physics"]) < 0.01 and abs(last["paper"]) < 0.01
    with pytest.raises(SystemExit) as info:  # a shape it does not know: argparse's usage
        main(["estimate", s3, "-o", str(tmp_path / "x.mcap"), "--rolling-shape", "cylinder"])
    assert info.value.code == 2 and "invalid choice: 'cylinder'" in capsys.readouterr().err


def test_estimate_prints_json_without_writing_a_file(capsys: pytest.CaptureFixture[str],
                                                    tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    # --json (or --plot) is somewhere for the estimates to go: no -o needed, nothing written;
    # with none of -o, --json, --plot, --live the command says what it needs, reading nothing
    s3 = str(Path(__file__).resolve().parents[2] / "bags" / "S3.mcap")
    monkeypatch.chdir(tmp_path)
    status, out, _ = run(capsys, "estimate", s3, "--json")
    data = json.loads(out)
    assert status == 0 and data["phase_changes"][-1]["phase"] == "rest"
    assert abs(data["last"]["thetaf_rad"] / data["measured"]["thetaf_rad"] - 1) < 0.01
    assert list(tmp_path.iterdir()) == []
    status, out, err = run(capsys, "estimate", str(tmp_path / "absent.mcap"))
    assert status == 1 and out == ""
    assert ("say where the estimates go: -o OUT.mcap, --json, --plot OUT.png, or play them "
            "live: --live --foxglove [PORT]") in err


def test_estimate_tells_a_start_over_apart_from_the_skipped_samples(
        capsys: pytest.CaptureFixture[str]) -> None:
    # a start over and a resync count events, not samples: neither is among the skipped
    # samples of the summary or of the JSON, and a start over has its own line
    from ingest.mcap_record import read_record
    from ingest.replay import run_record
    from rollover_ros.commands.estimate import _json, _print_summary

    record = read_record(Path(__file__).resolve().parents[2] / "bags" / "S1.mcap")
    est = run_record(record)
    est.counters.outlier, est.counters.resync, est.counters.restart = 3, 2, 1
    _print_summary(record, est.estimates, est, 1.0)
    lines = capsys.readouterr().out.splitlines()
    assert "  skipped samples: outlier 3" in lines
    assert "  started over 1 time(s): the stamps went back and stayed back" in lines
    assert not any("at the data's end" in line for line in lines)  # S1 ends at rest
    out = json.loads(_json(record, est.estimates, est, 1.0, "physics"))
    assert out["skipped"]["outlier"] == 3 and sum(out["skipped"].values()) == 3
    assert out["started_over"] == 1


def test_estimate_says_when_the_data_end_before_rest(capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    from fit.model import Phase
    from ingest.mcap_record import read_record
    from ingest.replay import run_record
    from rollover_ros.commands.estimate import _print_summary

    record = read_record(Path(__file__).resolve().parents[2] / "bags" / "S1.mcap")
    est = run_record(record)
    rolling = [e for e in est.estimates if e.phase == Phase.ROLLING]
    cut = est.estimates[:est.estimates.index(rolling[-1]) + 1]  # up to the last rolling one
    _print_summary(record, cut, est, 1.0)
    assert rolling[-1].trip_s is not None
    assert (f"  rolling at the data's end ({rolling[-1].t_s - rolling[-1].trip_s:+.3f} s): "
            "rest was not declared") in capsys.readouterr().out.splitlines()


@pytest.mark.parametrize("command", ["fit", "estimate"])
def test_fit_and_estimate_say_the_records_warnings(capsys: pytest.CaptureFixture[str],
                                                   command: str) -> None:
    # they print results, not the record: what the record warns of goes to stderr
    from ingest.mcap_record import read_record

    s1 = Path(__file__).resolve().parents[2] / "bags" / "S1.mcap"
    warnings = read_record(s1).warnings
    assert warnings  # its GPS epochs without a fix
    extra = ["--json"] if command == "estimate" else []
    status, _, err = run(capsys, command, str(s1), *extra)
    assert status == 0
    assert all(f"rollover {command}: warning: {w}\n" in err for w in warnings), err
    status, _, err = run(capsys, command, str(s1), *extra, "-qq")
    assert status == 0 and "warning" not in err
