"""One test of a batch, as a worker runs it: ingest → fit → the streaming estimator → the
trip-speed check, every output written whole into the test's folder (the record, ``fit.json``,
the estimates MCAP, figures, ``report.html``, ``row.json``), and its summary row.

A test that fails gets its error in its row (status ``error``); the batch goes on.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from fit.errors import RolloverError
from fit.present.atomic import write_text_atomic
from fit.present.json_out import dumps, rollover_version
from rollover_ros.batch.discover import TestSpec

ROW_FILE = "row.json"
"""Each test folder's row: what `--resume` reads back."""
REPORT_FILE = "report.html"
FIT_FIGURE = "fit.png"
ESTIMATES_FIGURE = "estimates.png"


@dataclass(frozen=True)
class Row:
    """One test's line of the summary (SI units; None where not known or not computed)."""

    test_id: str
    status: str
    """ok, error, or atypical (fitted, but the model describes it poorly: R² < 0.8, or f_s at
    an end of the fitter's search range)."""
    message: str = ""
    surface: str = ""
    synthetic: bool | None = None
    inputs: str = ""
    input_hash: str = ""
    rollover_version: str = ""
    quantities: dict[str, float | None] = field(default_factory=dict)
    intervals: dict[str, tuple[float, float]] = field(default_factory=dict)
    """With --uncertainty: each quantity's 90 % bootstrap interval, SI."""
    r2_trans: float | None = None
    r2_rot: float | None = None
    data_trans: str | None = None
    data_rot: str | None = None
    estimate_half_df_error: float | None = None
    estimate_half_thetaf_error: float | None = None
    estimate_rest_df_error: float | None = None
    estimate_rest_thetaf_error: float | None = None
    trip_speed_measured_m_s: float | None = None
    trip_speed_estimate_m_s: float | None = None
    trip_speed_interval90_m_s: tuple[float, float] | None = None
    seconds: float = 0.0


POOR_R2 = 0.8
"""A fit whose R² (translation or rotation) is below this describes its test poorly."""


def _atypical(r2_trans: float | None, r2_rot: float | None, f_s_at_edge: bool,
              f_s: float | None) -> str:
    """Why a fit is atypical, in words ("" where it is not): an R² below `POOR_R2`, f_s at
    an end of the fitter's search range."""
    why = [f"R² {name} {r2:.3f} < {POOR_R2:g}" for name, r2 in (("translation", r2_trans),
                                                               ("rotation", r2_rot))
           if r2 is not None and r2 < POOR_R2]
    if f_s_at_edge:
        why.append(f"f_s {f_s:.3g} at an end of the fitter's search range" if f_s is not None
                   else "f_s at an end of the fitter's search range")
    return "; ".join(why)


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _options(spec: TestSpec) -> Any:
    from ingest.readers import IngestOptions

    o = spec.options
    return IngestOptions(dbc=o.get("dbc"), signal_map=o.get("map"),
                         trip_time_s=o.get("trip_time"))


def _estimates(record: Any) -> list[Any]:
    """The streaming estimator's estimates over the record; none where it cannot run (no
    vehicle or no rotation data: the fit's row stands without them)."""
    from fit.errors import OnlineError
    from ingest.replay import run_record

    try:
        return list(run_record(record).estimates)
    except OnlineError:
        return []


def _estimator_errors(record: Any, estimates: list[Any]) -> dict[str, float | None]:
    """The streaming estimator's relative errors of df and θf at half the measured rest time
    and at the last update, against the record's measured values."""
    from ingest.events import detect_events

    out: dict[str, float | None] = {}
    df, thetaf = record.rest_distance_m, record.total_roll_rad
    if not estimates or df is None or thetaf is None:
        return out
    events = detect_events(record)
    trip, rest = events.roll_initiation_s, events.rest_s
    if trip is not None and rest is not None:
        half = trip + 0.5 * (rest - trip)
        at = next((e for e in estimates if e.t_s >= half), estimates[-1])
        out["estimate_half_df_error"] = _num(at.df_m / df - 1)
        out["estimate_half_thetaf_error"] = _num(at.thetaf_rad / thetaf - 1)
    last = estimates[-1]
    out["estimate_rest_df_error"] = _num(last.df_m / df - 1)
    out["estimate_rest_thetaf_error"] = _num(last.thetaf_rad / thetaf - 1)
    return out


def _png(fig: Any, path: Path) -> bytes:
    """Save a figure (atomically) and return its bytes for the report."""
    from fit.present.figures import save_png

    save_png(fig, path)
    return path.read_bytes()


def _figures(folder: Path, record: Any, tf: Any, intervals: Any, estimates: list[Any]
             ) -> dict[str, bytes]:
    """The test's figures, written into its folder: caption → PNG bytes."""
    from fit.present.fit_figures import fit_figure
    from fit.present.online_figures import estimates_figure
    from ingest.fit_setup import figure_marks

    mark = " (SYNTHETIC data)" if record.synthetic else ""
    fig = fit_figure(tf, record.synthetic, intervals, figure_marks(record, tf))
    out = {f"The fit against the data{mark}": _png(fig, folder / FIT_FIGURE)}
    if estimates:
        fig = estimates_figure(estimates, measured_df_m=record.rest_distance_m,
                               measured_thetaf_rad=record.total_roll_rad,
                               title=f"{record.test_id}: streaming estimates{mark}")
        out[f"The streaming estimator over the record{mark}"] = _png(
            fig, folder / ESTIMATES_FIGURE)
    return out


def _trip_speed(record: Any, draws: int) -> dict[str, Any]:
    """The trip speed from the record's df, θf, vehicle and surface, beside the measured."""
    from fit.errors import SpeedError
    from fit.inference.speed import Evidence, estimate
    from fit.model.paper import first_surface, published_tests
    from fit.model.priors import Priors

    ri = record.roll_initiation
    out: dict[str, Any] = {"trip_speed_measured_m_s": _num(ri.speed_m_s) if ri else None}
    surface = first_surface(record.surface or "")
    if (record.vehicle is None or record.rest_distance_m is None
            or record.total_roll_rad is None or surface not in ("pavement", "dirt")):
        return out
    priors = Priors.from_tests(published_tests(), surface)
    try:
        est = estimate(Evidence(distance_m=record.rest_distance_m,
                                thetaf_rad=record.total_roll_rad, r_m=record.vehicle.r_m,
                                k_m=record.vehicle.k_m), priors, draws=draws)
    except SpeedError:  # evidence the Table 3 population cannot reproduce: no estimate
        return out
    out["trip_speed_estimate_m_s"] = _num(est.median_m_s)
    out["trip_speed_interval90_m_s"] = tuple(float(x) for x in est.interval_m_s)
    return out


def process(spec: TestSpec, out_dir: str, uncertainty: bool = False,
            estimate: bool = True, draws: int = 100_000) -> Row:
    """Run one test into ``out_dir/<test_id>/`` and return its row; a failure is its row's
    message, never an exception (but for Ctrl-C). The folder gets ``record.mcap``,
    ``fit.json``, ``estimates.mcap`` (the record plus /rollover/estimate), ``fit.png``,
    ``estimates.png``, ``report.html`` (also for a failed test: what was read, and the
    error) and last ``row.json``, each written whole."""
    from ingest.fit_setup import fit_record
    from ingest.inspect import describe_record
    from ingest.mcap_record import write_record
    from ingest.readers import read_inputs
    from rollover_ros.estimate_msg import write_estimates

    start = time.perf_counter()
    folder = Path(out_dir) / spec.test_id
    base = Row(test_id=spec.test_id, status="error", inputs=" ".join(spec.inputs),
               input_hash=spec.input_hash(), rollover_version=rollover_version())
    fitted: dict[str, Any] | None = None
    record_text = ""
    paper_test_id = None
    figures: dict[str, bytes] = {}
    try:
        folder.mkdir(parents=True, exist_ok=True)
        record = read_inputs(list(spec.inputs), _options(spec))
        base = replace(base, surface=record.surface or "", synthetic=record.synthetic)
        record_text = describe_record(record)
        if "table3_source" in record.provenance:  # made from that test of the paper
            paper_test_id = record.test_id
        write_record(record, folder / "record.mcap")
        tf = fit_record(record)
        intervals = trip = None
        if uncertainty:
            from fit.inference.setup_fit import fit_uncertainty

            intervals, trip = fit_uncertainty(tf)
        from fit.present.fit_report import fit_document

        fitted = fit_document(tf, record.synthetic, intervals, trip)
        write_text_atomic(folder / "fit.json", dumps(fitted) + "\n")
        quantities = {name: _num(q.get("si")) for name, q in fitted["quantities"].items()}
        bands = {name: (float(q["interval90_si"][0]), float(q["interval90_si"][1]))
                 for name, q in fitted["quantities"].items() if q.get("interval90_si")}
        estimates = _estimates(record) if estimate else []
        if estimates:
            write_estimates(record, estimates, folder / "estimates.mcap")
        figures = _figures(folder, record, tf, intervals, estimates)
        extra: dict[str, Any] = {**_estimator_errors(record, estimates),
                                 **_trip_speed(record, draws)}
        why = _atypical(tf.point.r2_trans, tf.point.r2_rot, tf.point.f_s_at_edge,
                        quantities.get("f_s"))
        row = replace(base, status="atypical" if why else "ok", message=why,
                      quantities=quantities, intervals=bands,
                      r2_trans=_num(tf.point.r2_trans), r2_rot=_num(tf.point.r2_rot),
                      data_trans=fitted.get("data_trans"), data_rot=fitted.get("data_rot"),
                      seconds=time.perf_counter() - start, **extra)
    except (RolloverError, OSError) as exc:
        row = replace(base, message=" ".join(str(exc).split())[:400],
                      seconds=time.perf_counter() - start)
    from rollover_ros.batch.report import test_report

    with contextlib.suppress(OSError):  # the row still reaches the summary
        write_text_atomic(folder / REPORT_FILE,
                          test_report(row, fitted if row.status != "error" else None,
                                      record_text, figures, paper_test_id))
        write_text_atomic(folder / ROW_FILE, dumps(asdict(row)) + "\n")
    return row
