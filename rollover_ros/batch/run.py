"""A batch on Dask distributed: every test a task on a cluster's workers (a LocalCluster of
worker processes here, or a running scheduler), retried where a worker dies, the rows
gathered into ``summary.csv`` as they finish; ``--resume`` skips tests whose outputs exist
for the same inputs and version."""

from __future__ import annotations

import csv
import io
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

from fit.present.atomic import write_text_atomic
from fit.present.json_out import rollover_version
from rollover_ros.batch.discover import TestSpec
from rollover_ros.batch.task import ROW_FILE, Row, process

SUMMARY = "summary.csv"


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


def summary_csv(rows: Sequence[Row]) -> str:
    """One line per test: the row's fields, then every fitted quantity (SI) as ``q_<name>``."""
    plain = [f.name for f in fields(Row) if f.name != "quantities"]
    names = sorted({name for row in rows for name in row.quantities})
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(plain + [f"q_{n}" for n in names])
    for row in sorted(rows, key=lambda r: r.test_id):
        values = asdict(row)
        cells = []
        for name in plain:
            v = values[name]
            if v is None:
                cells.append("")
            elif isinstance(v, list | tuple):
                cells.append(" ".join(f"{x:.6g}" for x in v))
            else:
                cells.append(f"{v:.6g}" if isinstance(v, float) else str(v))
        cells += ["" if row.quantities.get(n) is None else f"{row.quantities[n]:.6g}"
                  for n in names]
        writer.writerow(cells)
    return buf.getvalue()


def run_batch(specs: Sequence[TestSpec], out_dir: Path, *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, uncertainty: bool = False,
              estimate: bool = True, say: Callable[[str], object] | None = None,
              step: Callable[[str], object] | None = None) -> list[Row]:
    """Run every test on Dask (``scheduler``: a running one's address; else a LocalCluster of
    ``workers`` processes, default the core count) and write ``out_dir/summary.csv``.

    Each task is retried twice if its worker dies. ``step(test_id)`` is called as each test
    finishes (for progress); ``say`` (default: stderr) is told the dashboard address.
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
                step(spec.test_id)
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
                    step(row.test_id)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    write_text_atomic(out_dir / SUMMARY, summary_csv(rows))
    return sorted(rows, key=lambda r: r.test_id)


def _stderr(text: str) -> None:
    print(text, file=sys.stderr)
