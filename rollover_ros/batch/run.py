"""A batch on Dask distributed: every test a task on a cluster's workers (a LocalCluster of
worker processes here, or a running scheduler), retried where a worker dies; the rows, once
all have finished, into ``summary.csv``, ``summary.parquet`` and ``index.html``. ``--resume``
skips tests whose outputs exist for the same inputs and version."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

from fit.present.atomic import write_text_atomic
from fit.present.json_out import rollover_version
from rollover_ros.batch.discover import TestSpec
from rollover_ros.batch.task import ROW_FILE, Row, process

SUMMARY = "summary.csv"
SUMMARY_PARQUET = "summary.parquet"
INDEX = "index.html"


def done_before(spec: TestSpec, out_dir: Path) -> Row | None:
    """The test's row from an earlier run, if it ran on the same inputs and version."""
    path = out_dir / spec.test_id / ROW_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        row = Row(**{f.name: data[f.name] for f in fields(Row) if f.name in data})
    except (OSError, ValueError, TypeError, KeyError):
        return None
    same = (row.input_hash == spec.input_hash() and row.rollover_version == rollover_version())
    return row if same else None


def run_batch(specs: Sequence[TestSpec], out_dir: Path, *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, uncertainty: bool = False,
              estimate: bool = True, say: Callable[[str], object] | None = None,
              step: Callable[[str, bool], object] | None = None) -> list[Row]:
    """Run every test on Dask (``scheduler``: a running one's address; else a LocalCluster of
    ``workers`` processes, default the core count) and write the programme's files
    (`write_outputs`).

    Each task is retried twice if its worker dies. ``step(test_id, failed)`` is called as each
    test finishes (for progress); ``say`` (default: stderr) is told the dashboard address.
    """
    from dask.distributed import Client, LocalCluster, as_completed

    out_dir.mkdir(parents=True, exist_ok=True)
    rows: list[Row] = []
    todo = []
    for spec in specs:
        earlier = done_before(spec, out_dir) if resume else None
        if earlier is not None:
            rows.append(earlier)
            if step is not None:
                step(spec.test_id, earlier.status == "error")
        else:
            todo.append(spec)
    if todo:
        cluster: Any = None
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address="127.0.0.1:0", host="127.0.0.1")
        client = Client(scheduler if scheduler is not None else cluster)
        try:
            if client.dashboard_link:
                (say or _stderr)(f"Dask dashboard: {client.dashboard_link}")
            futures = [client.submit(process, spec, str(out_dir), uncertainty, estimate,
                                     key=f"test-{spec.test_id}", retries=2, pure=False)
                       for spec in todo]
            for future in as_completed(futures):
                row: Row = future.result()
                rows.append(row)
                if step is not None:
                    step(row.test_id, row.status == "error")
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    write_outputs(rows, out_dir)
    return sorted(rows, key=lambda r: r.test_id)


def write_outputs(rows: Sequence[Row], out_dir: Path) -> None:
    """The programme's files: summary.csv, summary.parquet, index.html (each whole)."""
    from rollover_ros.batch.index import programme_index
    from rollover_ros.batch.summary import summary_csv, write_summary_parquet

    write_text_atomic(out_dir / SUMMARY, summary_csv(rows))
    write_summary_parquet(rows, out_dir / SUMMARY_PARQUET)
    write_text_atomic(out_dir / INDEX, programme_index(rows))


def _stderr(text: str) -> None:
    logging.getLogger("rollover").info(text)
