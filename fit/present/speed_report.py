"""The trip-speed estimate (`fit.inference.speed`) in words, as JSON, and its leave-one-out
validation on Table 3 as a Markdown table; mph with m/s beside it; strings only, no I/O."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fit.inference.speed import SpeedEstimate, Validation
from fit.model.priors import Priors
from fit.model.units import m_s_to_mph
from fit.present.json_out import dumps, rollover_version


def spread(item: tuple[str, tuple[float, float]]) -> float:
    """How far apart a sensitivity's two medians are, m/s (0 where either is unknown)."""
    a, b = item[1]
    return abs(b - a) if math.isfinite(a) and math.isfinite(b) else 0.0


def _opt_mph(x: float) -> str:
    """A speed in mph, or '—' where too few draws fall in that tenth to say."""
    return f"{m_s_to_mph(x):6.1f}" if math.isfinite(x) else "     —"


def _mph(x: float) -> str:
    return f"{m_s_to_mph(x):.1f} mph ({x:.2f} m/s)"


def estimate_json(est: SpeedEstimate, priors: Priors) -> str:
    """The estimate as a JSON document: SI values, and mph for the headline numbers."""
    return dumps({
        "v0_median_m_s": est.median_m_s, "v0_interval90_m_s": list(est.interval_m_s),
        "v0_median_mph": m_s_to_mph(est.median_m_s),
        "v0_interval90_mph": [m_s_to_mph(x) for x in est.interval_m_s],
        "slide_to_stop_median_m_s": est.slide_to_stop_median_m_s,
        "slide_to_stop_interval90_m_s": list(est.slide_to_stop_interval_m_s),
        "draws": est.draws, "effective_draws": est.effective_draws,
        "sensitivity_median_m_s": {k: list(v) for k, v in est.sensitivity.items()},
        "priors_from": list(priors.tests), "surface": priors.surface,
        "rollover_version": rollover_version(),
    })


def estimate_text(est: SpeedEstimate, priors: Priors) -> str:
    """The estimate in words: the median and 90 % interval, the slide-to-stop answer beside it,
    and what drives the interval (largest first)."""
    lo, hi = est.interval_m_s
    s_lo, s_hi = est.slide_to_stop_interval_m_s
    lines = [
        f"Trip speed (pseudo-cylindrical model, priors from Table 3, {priors.surface}):",
        f"  median {_mph(est.median_m_s)}; 90 % interval {m_s_to_mph(lo):.1f} to "
        f"{m_s_to_mph(hi):.1f} mph ({est.effective_draws:.0f} effective of {est.draws} draws)",
        f"Slide to stop, f = {priors.drag_mean:.2f} ± {priors.drag_sd:.2f} g (Table 3 "
        f"overall drag factor): median {_mph(est.slide_to_stop_median_m_s)}; 90 % "
        f"interval {m_s_to_mph(s_lo):.1f} to {m_s_to_mph(s_hi):.1f} mph",
        "What drives the interval: median v0 with each unknown in its lowest / highest "
        "tenth of the prior:",
    ]
    for name, (a, b) in sorted(est.sensitivity.items(), key=spread, reverse=True):
        lines.append(f"  {name:<5} {_opt_mph(a)} / {_opt_mph(b)} mph")
    return "\n".join(lines)


def validation_markdown(rows: Sequence[Validation]) -> str:
    """The leave-one-out validation as a Markdown table with a two-line summary."""
    lines = ["| test | surface | Table 3 v0 (mph) | model median (mph) | model 90 % interval "
             "(mph) | covered | slide-to-stop median (mph) | slide-to-stop 90 % (mph) |",
             "|---|---|---|---|---|---|---|---|"]
    err_model, err_sts = [], []
    for v in rows:
        e = v.estimate
        lo, hi = e.interval_m_s
        s_lo, s_hi = e.slide_to_stop_interval_m_s
        truth = m_s_to_mph(v.v0_true_m_s)
        err_model.append(abs(m_s_to_mph(e.median_m_s) - truth))
        err_sts.append(abs(m_s_to_mph(e.slide_to_stop_median_m_s) - truth))
        lines.append(f"| {v.test_id} | {v.surface} | {truth:.0f} | {m_s_to_mph(e.median_m_s):.1f}"
                     f" | {m_s_to_mph(lo):.1f} – {m_s_to_mph(hi):.1f} | "
                     f"{'yes' if v.covered else 'no'} | "
                     f"{m_s_to_mph(e.slide_to_stop_median_m_s):.1f} | {m_s_to_mph(s_lo):.1f} – "
                     f"{m_s_to_mph(s_hi):.1f} |")
    covered = sum(v.covered for v in rows)
    s_cov = sum(v.estimate.slide_to_stop_interval_m_s[0] <= v.v0_true_m_s
                <= v.estimate.slide_to_stop_interval_m_s[1] for v in rows)
    summary = [
        "",
        f"Model: the 90 % interval covers the table's v0 in {covered} of {len(rows)} tests; "
        f"median absolute error {np.median(err_model):.1f} mph.",
        f"Slide to stop (f from the other 11 tests): covers {s_cov} of {len(rows)}; median "
        f"absolute error {np.median(err_sts):.1f} mph.",
    ]
    return "\n".join(lines + summary) + "\n"
