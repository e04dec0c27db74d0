"""``rollover batch`` on a real Dask LocalCluster: every test a row, failures as rows, results
as ``rollover fit`` gives them, an interrupted batch resumed with every test exactly once."""

from __future__ import annotations

import csv
import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ingest.errors import IngestError
from rollover_ros.batch.discover import discover
from rollover_ros.batch.run import SUMMARY, run_batch
from rollover_ros.cli import main

BAGS = Path(__file__).resolve().parents[2] / "bags"


def _programme(folder: Path) -> Path:
    """bags/'s 12 records plus a corrupt record and a test folder without data."""
    folder.mkdir()
    for record in BAGS.glob("*.mcap"):
        shutil.copy(record, folder / record.name)
    (folder / "X1.mcap").write_bytes(b"not an mcap file")
    (folder / "X2").mkdir()
    (folder / "X2" / "test.yaml").write_text("test_id: X2\nsynthetic: true\n")
    return folder


def _summary(out: Path) -> list[dict[str, str]]:
    with (out / SUMMARY).open(encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_discover_finds_records_and_test_folders_once(tmp_path: Path) -> None:
    ids = [s.test_id for s in discover([BAGS])]
    assert ids == sorted(p.stem for p in BAGS.glob("*.mcap"))  # bags/S1/ made S1.mcap
    with pytest.raises(IngestError, match="given twice"):
        discover([BAGS / "S1.mcap", BAGS / "S1"])
    manifest = tmp_path / "programme.yaml"
    manifest.write_text(f"tests:\n  T1: [{BAGS / 'S1.mcap'}]\n  T2: {{inputs: [{BAGS / 'S3'}],"
                        " dbc: rr3k}\n")
    specs = discover([manifest])
    assert [(s.test_id, s.options) for s in specs] == [("T1", {}), ("T2", {"dbc": "rr3k"})]


def test_a_two_worker_batch_gives_every_row_and_fit_json_as_rollover_fit(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    programme = _programme(tmp_path / "programme")
    out = tmp_path / "out"
    rows = run_batch(discover([programme]), out, workers=2)
    assert "Dask dashboard: http://127.0.0.1:" in capsys.readouterr().err
    summary = _summary(out)
    assert [r["test_id"] for r in summary] == sorted(
        [p.stem for p in BAGS.glob("*.mcap")] + ["X1", "X2"])
    status = {r["test_id"]: r["status"] for r in summary}
    assert sorted(k for k, v in status.items() if v == "error") == ["X1", "X2"]
    assert sum(v == "ok" for v in status.values()) == 12
    errors = {r.test_id: r.message for r in rows if r.status == "error"}
    assert "X1.mcap" in errors["X1"] and "no data file" in errors["X2"]
    # each fit.json is what `rollover fit --json` prints for the same record
    for test_id in ("S1", "O6", "S0"):
        assert main(["fit", str(programme / f"{test_id}.mcap"), "--json"]) == 0
        by_fit = json.loads(capsys.readouterr().out)
        by_batch = json.loads((out / test_id / "fit.json").read_text(encoding="utf-8"))
        assert by_batch == by_fit, test_id
    s1 = next(r for r in summary if r["test_id"] == "S1")
    assert abs(float(s1["estimate_rest_df_error"])) < 0.05
    assert float(s1["trip_speed_measured_m_s"]) > 0 and s1["synthetic"] == "True"


def test_an_interrupted_batch_resumed_has_every_test_once(tmp_path: Path) -> None:
    programme = tmp_path / "programme"
    programme.mkdir()
    for record in sorted(BAGS.glob("*.mcap"))[:6]:
        shutil.copy(record, programme / record.name)
    out = tmp_path / "out"
    code = "import sys; from rollover_ros.cli import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, "batch", str(programme), "-o",
                             str(out), "--workers", "1", "--no-estimate"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(list(out.glob("*/row.json"))) < 2 and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert not (out / SUMMARY).exists()  # interrupted before the end: no summary
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("*/row.json")}
    assert 2 <= len(done) < 6
    rows = run_batch(discover([programme]), out, workers=1, resume=True, estimate=False)
    summary = _summary(out)
    assert [r["test_id"] for r in summary] == [p.stem for p in sorted(programme.glob("*"))]
    assert all(r.status == "ok" for r in rows)
    # the tests done before the interruption were not run again
    for test_id, mtime in done.items():
        assert (out / test_id / "row.json").stat().st_mtime_ns == mtime, test_id


def test_a_worker_killed_mid_batch_loses_no_row(tmp_path: Path) -> None:
    # a running cluster (as --scheduler uses one); one of its worker processes is killed
    # while tests run on it: its tasks run again elsewhere and the batch has every row
    import os
    import threading

    from dask.distributed import Client, LocalCluster

    programme = tmp_path / "programme"
    programme.mkdir()
    for record in BAGS.glob("*.mcap"):
        shutil.copy(record, programme / record.name)
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, host="127.0.0.1") as cluster, \
            Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        result: list[object] = []
        batch = threading.Thread(target=lambda: result.append(run_batch(
            discover([programme]), out, scheduler=cluster.scheduler_address, estimate=False)))
        batch.start()
        deadline = time.monotonic() + 120
        while not list(out.glob("*/row.json")) and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(pids[0], signal.SIGKILL)
        batch.join(timeout=300)
    assert not batch.is_alive() and result
    summary = _summary(out)
    assert [r["test_id"] for r in summary] == sorted(p.stem for p in BAGS.glob("*.mcap"))
    assert all(r["status"] == "ok" for r in summary)
