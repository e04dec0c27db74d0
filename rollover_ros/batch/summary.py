"""The programme's summary table, a row per test: ``summary.csv`` (text, 6 significant
digits) and ``summary.parquet`` (typed columns, full precision; pyarrow). Both have the same
columns: the row's fields, then every fitted quantity in SI as ``q_<name>`` (with
``--uncertainty`` its 90 % interval beside it, ``q_<name>_lo90`` and ``q_<name>_hi90``); the
90 % trip-speed interval as two columns ``..._low`` and ``..._high``."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

from fit.present.atomic import atomic_output
from rollover_ros.batch.task import Row

_PAIR = "trip_speed_interval90_m_s"


def columns(rows: Sequence[Row]) -> dict[str, list[Any]]:
    """Column name → the values of the rows sorted by test id (None where unknown)."""
    plain = [f.name for f in fields(Row) if f.name not in ("quantities", "intervals", _PAIR)]
    names = sorted({name for row in rows for name in row.quantities})
    ordered = sorted(rows, key=lambda r: r.test_id)
    out: dict[str, list[Any]] = {}
    for name in plain:
        out[name] = [getattr(r, name) for r in ordered]
        if name == "trip_speed_estimate_m_s":  # its interval beside it
            for i, end in enumerate(("low", "high")):
                out[f"{_PAIR}_{end}"] = [None if r.trip_speed_interval90_m_s is None
                                         else float(r.trip_speed_interval90_m_s[i])
                                         for r in ordered]
    banded = {name for row in rows for name in row.intervals}
    for name in names:
        out[f"q_{name}"] = [r.quantities.get(name) for r in ordered]
        if name in banded:
            for i, end in enumerate(("lo90", "hi90")):
                out[f"q_{name}_{end}"] = [r.intervals[name][i] if name in r.intervals else None
                                          for r in ordered]
    return out


def _cell(v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def summary_csv(rows: Sequence[Row]) -> str:
    """The summary as CSV text."""
    cols = columns(rows)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for i in range(len(rows)):
        writer.writerow([_cell(values[i]) for values in cols.values()])
    return buf.getvalue()


def write_summary_parquet(rows: Sequence[Row], path: Path) -> None:
    """The summary as Parquet (strings, booleans, float64; null where unknown), written
    atomically. Raises OSError."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    types = {f.name: f.type for f in fields(Row)}
    arrays = {}
    for name, values in columns(rows).items():
        kind = str(types.get(name, "float | None"))
        if kind.startswith("str"):
            arrays[name] = pa.array(values, type=pa.string())
        elif kind.startswith("bool"):
            arrays[name] = pa.array(values, type=pa.bool_())
        else:
            arrays[name] = pa.array(values, type=pa.float64())
    table = pa.table(arrays)
    with atomic_output(path) as tmp:
        pq.write_table(table, str(tmp))
