"""The programme at a glance, ``OUT/index.html``: the summary table with a link to each
test's report, and the across-test figures (`fit.present.fit_figures`: accelerations per
phase, fitted quantities pavement vs dirt) drawn from the rows. A string."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from fit.model.units import m_s_to_mph, m_to_ft, rad_to_rolls
from rollover_ros.batch.html import esc, figure, num, page, table
from rollover_ros.batch.task import REPORT_FILE, Row


def _q(row: Row, key: str) -> float | None:
    return row.quantities.get(key)


def _conv(x: float | None, f: Callable[[float], float]) -> float | None:
    return None if x is None else float(f(x))


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:+.1f}"


def summary_rows(rows: Sequence[Row]) -> str:
    """The table: a row per test, paper units, the test id linking to its report."""
    header = ["test", "status", "surface", "synthetic", "df (ft)", "θf (rolls)", "v0 (mph)",
              "f_s", "h1/r", "h2/r", "R² trans", "R² rot", "estimator Δdf at ½ tf (%)",
              "Δθf at ½ tf (%)", "trip speed est. (mph)", "measured (mph)", "message"]
    cells, classes = [], []
    for r in sorted(rows, key=lambda r: r.test_id):
        link = (f"<a href=\"{esc(r.test_id)}/{REPORT_FILE}\">{esc(r.test_id)}</a>")
        cells.append([
            link, esc(r.status), esc(r.surface or "–"),
            "–" if r.synthetic is None else ("yes" if r.synthetic else "no"),
            num(_conv(_q(r, "df"), m_to_ft), ".1f"),
            num(_conv(_q(r, "thetaf"), rad_to_rolls), ".2f"),
            num(_conv(_q(r, "v0"), m_s_to_mph), ".1f"),
            num(_q(r, "f_s"), ".3f"), num(_q(r, "h1_over_r[0]"), ".3f"),
            num(_q(r, "h2_over_r"), ".3f"), num(r.r2_trans, ".3f"), num(r.r2_rot, ".3f"),
            _pct(r.estimate_half_df_error), _pct(r.estimate_half_thetaf_error),
            num(_conv(r.trip_speed_estimate_m_s, m_s_to_mph), ".1f"),
            num(_conv(r.trip_speed_measured_m_s, m_s_to_mph), ".1f"),
            esc(r.message)])
        classes.append(r.status)
    return table(header, cells, classes)


def across_figures(rows: Sequence[Row]) -> dict[str, bytes]:
    """Caption → PNG of the across-test figures, over the tests that were fitted."""
    import io

    from fit.present.fit_figures import FittedPoint, accelerations_figure, surface_figure

    fitted = [r for r in rows if r.status != "error" and r.quantities]
    points = [FittedPoint(r.test_id, r.surface, r.quantities) for r in fitted]
    if not points:
        return {}
    synthetic = sum(bool(r.synthetic) for r in fitted)
    label = ("" if not synthetic else "SYNTHETIC data" if synthetic == len(fitted)
             else f"{synthetic} of the {len(fitted)} tests are SYNTHETIC data")
    out = {}
    for caption, fig in (
            ("Translational vs roll acceleration, sliding and rolling (as the paper's "
             "Figures 4 and 5)", accelerations_figure(points, label)),
            ("Fitted quantities by the surface slid on first (as the paper's Figure 6)",
             surface_figure(points, label))):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        out[caption] = buf.getvalue()
    return out


def programme_index(rows: Sequence[Row], title: str = "Rollover test programme") -> str:
    """The index page."""
    counts = {s: sum(r.status == s for r in rows) for s in ("ok", "atypical", "error")}
    synthetic = sum(bool(r.synthetic) for r in rows)
    parts = [f"<h1>{esc(title)}</h1>",
             f"<p>{len(rows)} tests: {counts['ok']} ok, {counts['atypical']} atypical "
             f"(R² below 0.8, or f_s at an end of its range), {counts['error']} failed. "
             f"Version {esc(rows[0].rollover_version if rows else '')}. The same rows, in SI with "
             f"every quantity: <a href=\"summary.csv\">summary.csv</a>, "
             f"<a href=\"summary.parquet\">summary.parquet</a>.</p>"]
    if synthetic:
        parts.append(f"<p class=\"synthetic\">{synthetic} of the tests are SYNTHETIC data "
                     "(made by a generator, not measured).</p>")
    parts.append(summary_rows(rows))
    figures = across_figures(rows)
    if figures:
        parts.append("<h2>Across tests</h2>")
        parts += [figure(png, caption) for caption, png in figures.items()]
    return page(title, "\n".join(parts))
