"""``rollover batch`` on a real Dask LocalCluster: every test a row, failures as rows, results
as ``rollover fit`` gives them, the Parquet summary, the reports and the index (rendered in a
headless Chromium), an interrupted batch resumed with every test exactly once, a killed
worker's tasks run again."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from ingest.errors import IngestError
from rollover_ros.batch.discover import discover
from rollover_ros.batch.report import paper_column
from rollover_ros.batch.run import INDEX, SUMMARY, SUMMARY_PARQUET, run_batch
from rollover_ros.batch.task import REPORT_FILE, Row
from rollover_ros.cli import main
from tests.terminal import as_in_a_terminal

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


@dataclass(frozen=True)
class Batch:
    programme: Path
    out: Path
    rows: list[Row]
    said: list[str]


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory) -> Batch:
    """One 2-worker batch over bags/ plus two broken inputs, shared by the tests below."""
    root = tmp_path_factory.mktemp("batch")
    programme = _programme(root / "programme")
    said: list[str] = []
    rows = run_batch(discover([programme]), root / "out", workers=2, say=said.append)
    return Batch(programme, root / "out", rows, said)


def test_a_two_worker_batch_gives_every_row_and_fit_json_as_rollover_fit(
        batch: Batch, capsys: pytest.CaptureFixture[str]) -> None:
    out, programme = batch.out, batch.programme
    assert any("Dask dashboard: http://127.0.0.1:" in s for s in batch.said)
    summary = _summary(out)
    assert [r["test_id"] for r in summary] == sorted(
        [p.stem for p in BAGS.glob("*.mcap")] + ["X1", "X2"])
    status = {r["test_id"]: r["status"] for r in summary}
    assert sorted(k for k, v in status.items() if v == "error") == ["X1", "X2"]
    assert sum(v == "ok" for v in status.values()) == 12
    errors = {r.test_id: r.message for r in batch.rows if r.status == "error"}
    assert "X1.mcap" in errors["X1"] and "no channel to write" in errors["X2"]
    # each fit.json is what `rollover fit --json` prints for the same record, test by test
    for test_id in sorted(p.stem for p in BAGS.glob("*.mcap")):
        assert main(["fit", str(programme / f"{test_id}.mcap"), "--json"]) == 0
        by_fit = json.loads(capsys.readouterr().out)
        by_batch = json.loads((out / test_id / "fit.json").read_text(encoding="utf-8"))
        assert by_batch == by_fit, test_id
    s1 = next(r for r in summary if r["test_id"] == "S1")
    assert abs(float(s1["estimate_rest_df_error"])) < 0.05
    assert float(s1["trip_speed_measured_m_s"]) > 0 and s1["synthetic"] == "True"
    assert s1["surface"] == "pavement/dirt"


def test_the_parquet_summary_holds_the_csv_rows_at_full_precision(batch: Batch) -> None:
    import pyarrow.parquet as pq

    table = pq.read_table(batch.out / SUMMARY_PARQUET).to_pylist()
    summary = _summary(batch.out)
    assert [r["test_id"] for r in table] == [r["test_id"] for r in summary]
    assert list(table[0]) == list(summary[0])  # the same columns, in the same order
    by_id = {r.test_id: r for r in batch.rows}
    for got, text in zip(table, summary, strict=True):
        row = by_id[got["test_id"]]
        assert got["status"] == text["status"] and got["synthetic"] is row.synthetic
        assert got["q_df"] == row.quantities.get("df")  # not rounded
        if text["q_df"]:
            assert float(text["q_df"]) == pytest.approx(got["q_df"], rel=1e-5)
        interval = row.trip_speed_interval90_m_s
        assert (got["trip_speed_interval90_m_s_low"], got["trip_speed_interval90_m_s_high"]) \
            == (tuple(interval) if interval else (None, None))


def test_every_test_has_its_report_and_the_index_links_them(batch: Batch) -> None:
    index = (batch.out / INDEX).read_text(encoding="utf-8")
    for row in batch.rows:
        assert f'<a href="{row.test_id}/{REPORT_FILE}">{row.test_id}</a>' in index
        page = (batch.out / row.test_id / REPORT_FILE).read_text(encoding="utf-8")
        assert f"Rollover test {row.test_id}" in page
    assert index.count("data:image/png;base64,") == 2  # the two across-test figures
    s1 = (batch.out / "S1" / REPORT_FILE).read_text(encoding="utf-8")
    assert s1.count("data:image/png;base64,") == 2 and "SYNTHETIC data" in s1
    fitted = json.loads((batch.out / "S1" / "fit.json").read_text(encoding="utf-8"))
    df_ft = fitted["quantities"]["df"]["paper"]
    assert f"<td class=\"num\">{df_ft:.4g}</td>" in s1  # the fit table, in ft
    assert "<th>Table 3, S1</th>" in s1 and "156 ± 79" in s1  # the paper's columns
    assert "0x100 RollRate.RollRate" in s1 and "rest distance" in s1  # the record's facts
    x1 = (batch.out / "X1" / REPORT_FILE).read_text(encoding="utf-8")
    assert "error" in x1 and "X1.mcap" in x1 and "Nothing was fitted" in x1
    for name in ("estimates.mcap", "fit.png", "estimates.png", "record.mcap"):
        assert (batch.out / "S1" / name).stat().st_size > 1000, name


def test_a_fit_at_the_end_of_the_f_s_range_is_atypical(tmp_path: Path) -> None:
    # a test made with f_s = 4 fits well (R² near 1) at the search range's end, 3: its
    # parameters are the edge's, and the row and the report say the model describes it
    # poorly; the same test made within the range is ok
    from dataclasses import replace

    import numpy as np

    from fit.model import solve
    from ingest.mcap_record import write_record
    from ingest.synth.quick import random_params, synthetic_record
    from rollover_ros.batch.discover import TestSpec
    from rollover_ros.batch.task import process

    rng = np.random.default_rng(100)
    params = random_params(rng)
    status = {}
    for name, f_s in (("EDGE", 4.0), ("INSIDE", float(np.asarray(params.f_s)))):
        record = synthetic_record(solve(replace(params, f_s=f_s)), rng, measured=None,
                                  test_id=name)
        write_record(record, tmp_path / f"{name}.mcap")
        row = process(TestSpec(name, (str(tmp_path / f"{name}.mcap"),)), str(tmp_path / "out"),
                      estimate=False)
        assert row.r2_trans is not None and row.r2_trans > 0.9, name
        status[name] = (row.status, row.message)
    assert status == {"EDGE": ("atypical", "f_s 3 at an end of the fitter's search range"),
                      "INSIDE": ("ok", "")}
    report = (tmp_path / "out" / "EDGE" / REPORT_FILE).read_text(encoding="utf-8")
    assert "f_s = 3 is the upper end of the search range" in report
    assert ("Status atypical (f_s 3 at an end of the fitter&#x27;s search range): the model "
            "describes this test poorly.") in report


def test_an_atypical_fit_says_why() -> None:
    from rollover_ros.batch.task import _atypical

    assert _atypical(0.95, 0.81, False, 1.2) == ""
    assert _atypical(0.79, None, False, 1.2) == "R² translation 0.790 < 0.8"
    assert _atypical(0.99, 0.5, True, 0.05) == (
        "R² rotation 0.500 < 0.8; f_s 0.05 at an end of the fitter's search range")


def test_fitted_quantities_name_their_table3_columns() -> None:
    from fit.model.paper import columns

    got = {key: paper_column(key, unit) for key, unit in (
        ("f_s", ""), ("h1[0]", "ft"), ("h1[1]", "ft"), ("h1_over_r[1]", ""),
        ("alpha1[1]", "deg/s²"), ("alpha2", "deg/s²"), ("thetaf", "rolls"), ("v0", "mph"),
        ("a_overall", "g"), ("d2_over_df", ""))}
    assert got == {"f_s": "f_s", "h1[0]": "h1_ft", "h1[1]": "h1b_ft",
                   "h1_over_r[1]": "h1b_over_r", "alpha1[1]": "alpha1b_deg_s2",
                   "alpha2": "alpha2_deg_s2", "thetaf": "thetaf_rolls", "v0": "v0_mph",
                   "a_overall": "a_overall_g", "d2_over_df": "d2_over_df"}
    assert set(got.values()) <= set(columns())


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI"):
            pytest.fail("no chromium in CI: scripts/browser.sh installs it")
        pytest.skip("no chromium: sudo apt-get install chromium (scripts/browser.sh)")
    return found


def test_the_index_and_a_report_render_in_a_headless_browser(batch: Batch,
                                                               tmp_path: Path) -> None:
    from matplotlib.image import imread

    chromium = _chromium()
    for page, links in ((batch.out / INDEX, 14), (batch.out / "S1" / REPORT_FILE, 0)):
        common = [chromium, "--headless", "--no-sandbox", "--disable-gpu",
                  f"--user-data-dir={tmp_path / 'profile'}", "--hide-scrollbars"]
        dom = subprocess.run([*common, "--dump-dom", page.as_uri()], capture_output=True,
                             text=True, timeout=120, check=True).stdout
        # the page's own check ran in the browser: every embedded figure decoded
        assert 'data-figures-shown="2 of 2"' in dom, page
        assert dom.count("<tr") >= (15 if links else 20) and dom.count("report.html") >= links
        shot = tmp_path / f"{page.parent.name}_{page.stem}.png"
        subprocess.run([*common, "--window-size=1400,2000", f"--screenshot={shot}",
                        page.as_uri()], capture_output=True, timeout=120, check=True)
        pixels = imread(shot)
        assert pixels.shape[:2] == (2000, 1400)
        assert pixels[..., :3].std() > 0.05, "a blank page"  # tables and figures drawn


def test_an_interrupted_batch_resumed_has_every_test_once(tmp_path: Path) -> None:
    programme = tmp_path / "programme"
    programme.mkdir()
    for record in sorted(BAGS.glob("*.mcap"))[:6]:
        shutil.copy(record, programme / record.name)
    out = tmp_path / "out"
    code = "import sys; from rollover_ros.cli import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, "batch", str(programme), "-o",
                             str(out), "--workers", "1", "--no-estimate"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=as_in_a_terminal)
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


def test_uncertainty_puts_each_quantitys_interval_in_the_summary(tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    programme = tmp_path / "programme"
    programme.mkdir()
    shutil.copy(BAGS / "S1.mcap", programme / "S1.mcap")
    rows = run_batch(discover([programme]), tmp_path / "out", workers=1, uncertainty=True,
                     estimate=False)
    assert [r.status for r in rows] == ["ok"]
    fitted = json.loads((tmp_path / "out" / "S1" / "fit.json").read_text(encoding="utf-8"))
    (text,) = _summary(tmp_path / "out")
    (typed,) = pq.read_table(tmp_path / "out" / SUMMARY_PARQUET).to_pylist()
    for name in ("f_s", "h2", "df", "t2"):
        lo, hi = fitted["quantities"][name]["interval90_si"]
        assert typed[f"q_{name}_lo90"] == lo and typed[f"q_{name}_hi90"] == hi
        assert float(text[f"q_{name}_lo90"]) == pytest.approx(lo, rel=1e-5)
        assert lo <= typed[f"q_{name}"] <= hi and lo < hi, name


def test_a_manifests_dbc_is_beside_it_and_the_command_lines_fills_in(tmp_path: Path) -> None:
    from rollover_ros.batch.discover import with_defaults

    manifest = tmp_path / "programme.yaml"
    manifest.write_text("tests:\n  T1: {inputs: [t1/can.log], dbc: dbc/vehicle.dbc, "
                        "map: vehicle.yaml}\n  T2: {inputs: [t2], dbc: rr3k}\n  T3: [t3]\n")
    specs = discover([manifest])
    assert [s.options for s in specs] == [
        {"dbc": str(tmp_path / "dbc" / "vehicle.dbc"), "map": str(tmp_path / "vehicle.yaml")},
        {"dbc": "rr3k"}, {}]
    filled = with_defaults(specs, dbc="oxts", map=None)
    assert [s.options for s in filled] == [specs[0].options, {"dbc": "rr3k"}, {"dbc": "oxts"}]


def test_batch_gives_the_dbc_to_tests_whose_manifest_has_none(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # a manifest of raw inputs (S2's CAN log, GPS and folder) without a dbc: without --dbc
    # the test is an error row that says what to give, with it a fitted row; a DBC it
    # cannot use (a file without its signal map) is refused before any test runs
    import csv

    from rollover_ros.cli import main

    manifest = tmp_path / "programme.yaml"
    s2 = BAGS / "S2"
    manifest.write_text(f"tests:\n  S2: [{s2 / 'can.log'}, {s2 / 'gps.nmea'}, {s2}]\n")
    for flags, status in (([], "error"), (["--dbc", "rr3k"], "ok")):
        out = tmp_path / f"out{len(flags)}"
        code = main(["batch", str(manifest), "-o", str(out), "--workers", "1",
                     "--no-estimate", *flags])
        rows = list(csv.DictReader((out / "summary.csv").open(encoding="utf-8")))
        assert (code, [r["status"] for r in rows]) == (int(status == "error"), [status])
        if status == "error":
            assert "a CAN log needs a DBC" in rows[0]["message"]
    capsys.readouterr()
    assert main(["batch", str(manifest), "-o", str(tmp_path / "x"), "--dbc",
                 str(tmp_path / "vehicle.dbc")]) == 1
    assert capsys.readouterr().err == (f"rollover batch: error: {tmp_path / 'vehicle.dbc'}: no "
                                       "shipped signal map for this DBC; give one with --map "
                                       "(see ingest/dbc/*.yaml for the format)\n")
    assert not (tmp_path / "x").exists()
