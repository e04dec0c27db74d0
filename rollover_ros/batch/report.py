"""One test's ``report.html``: readable on its own, figures embedded — the test's metadata and
provenance, the fit beside Table 3's columns, the figures, the record's flagged samples and
events, and what the model could not describe. A string; the task writes it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from fit.model.paper import CITATION, published_ave_sd, published_tests
from rollover_ros.batch.html import esc, figure, num, page, table

if TYPE_CHECKING:
    from rollover_ros.batch.task import Row

_PAPER_SUFFIX = {"ft": "_ft", "g": "_g", "deg/s²": "_deg_s2", "s": "_s", "deg/s": "_deg_s",
                 "rolls": "_rolls", "mph": "_mph", "": ""}


def paper_column(key: str, paper_unit: str) -> str:
    """The Table 3 CSV column of a fitted quantity: ``h1[0]`` (ft) → ``h1_ft``, ``h1[1]`` →
    ``h1b_ft``, ``h1_over_r[1]`` → ``h1b_over_r``, ``alpha2`` (deg/s²) → ``alpha2_deg_s2``."""
    base, _, index = key.partition("[")
    if index.rstrip("]") == "1":
        head, sep, rest = base.partition("_")
        base = f"{head}b{sep}{rest}"
    return base + _PAPER_SUFFIX.get(paper_unit, "")


def _fit_table(fitted: Mapping[str, Any], paper_test_id: str | None) -> str:
    """The fitted quantities (paper units, SI, 90 % interval where computed) beside Table 3's
    column for ``paper_test_id`` (where the record was made from that test of the paper) and
    Table 3's Ave ± SD."""
    published = {t.test_id: t for t in published_tests()}.get(paper_test_id or "")
    ave = published_ave_sd()
    header = ["quantity", "fitted (paper units)", "unit", "SI", "SI unit", "90 % interval"]
    if published is not None:
        header.append(f"Table 3, {esc(paper_test_id)}")
    header.append("Table 3 Ave ± SD")
    rows = []
    for key, q in fitted["quantities"].items():
        column = paper_column(key, q["paper_unit"])
        interval = q.get("interval90_paper")
        cells = [esc(key), num(q["paper"]), esc(q["paper_unit"]), num(q["si"]),
                 esc(q["si_unit"]),
                 f"{interval[0]:.4g} to {interval[1]:.4g}" if interval else "–"]
        if published is not None:
            printed = published.numbers.get(column)
            cells.append(printed.text if printed is not None else "–")
        mean_sd = ave.get(column)
        cells.append(f"{mean_sd[0].text} ± {mean_sd[1].text}" if mean_sd else "–")
        rows.append(cells)
    return table(header, rows)


def _undescribed(row: Row, fitted: Mapping[str, Any] | None) -> str:
    """What the model could not describe: R² beside the constant-deceleration baseline, the
    fitter's notes, the streaming estimator's errors, the trip-speed check."""
    items = []
    if fitted is not None:
        base = fitted.get("baseline_constant_deceleration") or {}
        for name, key, data in (("translation", "r2_trans", "data_trans"),
                                ("rotation", "r2_rot", "data_rot")):
            r2 = fitted.get(key)
            if r2 is None:
                items.append(f"No {name} data were fitted.")
                continue
            items.append(f"R² {name} {r2:.3f} from {esc(fitted.get(data))}: "
                         f"{100 * (1 - r2):.1f} % of the variance not described "
                         f"(constant-deceleration baseline R² {num(base.get(key), '.3f')}).")
        items += [f"Fitter note: {esc(n)}" for n in fitted.get("notes", [])]
    if row.status == "atypical":
        items.append(f"Status atypical ({esc(row.message)}): the model describes this test "
                     "poorly.")
    errs = [("df", row.estimate_half_df_error, row.estimate_rest_df_error),
            ("θf", row.estimate_half_thetaf_error, row.estimate_rest_thetaf_error)]
    if any(e is not None for _, *pair in errs for e in pair):
        items.append("Streaming estimator, relative error against the measured value: "
                     + "; ".join(f"{name} {_pct(h)} at half the rest time, {_pct(r)} at its "
                                 f"last update" for name, h, r in errs) + ".")
    if row.trip_speed_estimate_m_s is not None:
        lo, hi = row.trip_speed_interval90_m_s or (float("nan"), float("nan"))
        measured = ("not measured" if row.trip_speed_measured_m_s is None
                    else f"measured {row.trip_speed_measured_m_s:.2f} m/s")
        items.append(f"Trip speed from df, θf and the surface (Table 3's population): "
                     f"{row.trip_speed_estimate_m_s:.2f} m/s, 90 % {lo:.2f}–{hi:.2f} m/s; "
                     f"{measured}.")
    return "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>" if items else ""


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:+.1f} %"


def test_report(row: Row, fitted: Mapping[str, Any] | None, record_text: str,
                figures: Mapping[str, bytes], paper_test_id: str | None = None) -> str:
    """The page of one test.

    Args:
        row: the test's summary row (status, provenance, estimator errors, trip speed).
        fitted: the ``fit.json`` document, or None where the fit failed.
        record_text: the record in words (`ingest.inspect.describe_record`): metadata,
            channels with their flagged samples, events, warnings; "" if it was not read.
        figures: caption → PNG bytes, embedded in order.
        paper_test_id: the Table 3 test the record was made from, if it was (its published
            column is shown beside the fit).
    """
    parts = [f"<h1>Rollover test {esc(row.test_id)}</h1>"]
    if row.synthetic:
        parts.append("<p class=\"synthetic\">SYNTHETIC data: made by a generator, not "
                     "measured. See the record's provenance below.</p>")
    parts.append(table(["status", "message", "rollover version", "seconds"],
                       [[esc(row.status), esc(row.message or "–"), esc(row.rollover_version),
                         f"{row.seconds:.2f}"]], [row.status]))
    parts.append("<h2>Inputs</h2>")
    parts.append("<ul>" + "".join(f"<li>{esc(i)}</li>" for i in row.inputs.split(" ") if i)
                 + f"</ul><p>Content hash of the inputs (sha256): {esc(row.input_hash)}</p>")
    if fitted is not None:
        parts.append("<h2>Fit</h2>")
        parts.append(f"<p>{fitted['segments']} sliding segment(s), g = "
                     f"{fitted['g_m_s2']:.5f} m/s²; constrained to the measured df and θf. "
                     f"Table 3 of {esc(CITATION)}.</p>")
        parts.append(_fit_table(fitted, paper_test_id))
    parts.append("<h2>What the model could not describe</h2>")
    parts.append(_undescribed(row, fitted) or "<p>Nothing was fitted.</p>")
    if figures:
        parts.append("<h2>Figures</h2>")
        parts += [figure(png, caption) for caption, png in figures.items()]
    if record_text:
        parts.append("<h2>Record: metadata, channels, flagged samples, events</h2>")
        parts.append(f"<pre>{esc(record_text)}</pre>")
    return page(f"Rollover test {row.test_id}", "\n".join(parts))
