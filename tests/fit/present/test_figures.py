"""The figures say what they show: phase legends, the SYNTHETIC label, S0's sliding split,
bands in a colour no phase has, tornado bars that do not hide each other, the across-test
figures' error bars and readable ticks."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_hex
from matplotlib.patches import Rectangle

from fit.inference import setup_fit
from fit.inference.speed import Evidence, SpeedEstimate
from fit.present.figures import PHASE_COLOURS
from fit.present.fit_figures import FittedPoint, accelerations_figure, fit_figure, surface_figure
from fit.present.online_figures import BAND
from fit.present.speed_figures import tornado_figure
from ingest.fit_setup import fit_record
from ingest.mcap_record import read_record

BAGS = Path(__file__).resolve().parents[3] / "bags"


@pytest.fixture(scope="module")
def s0() -> tuple[setup_fit.TestFit, bool]:
    record = read_record(BAGS / "S0.mcap")
    return fit_record(record), record.synthetic


def test_the_fit_figure_names_its_phases_marks_the_split_and_says_synthetic(
        s0: tuple[setup_fit.TestFit, bool]) -> None:
    tf, synthetic = s0
    fig = fit_figure(tf, synthetic)
    assert "SYNTHETIC data" in fig.get_suptitle()
    names = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert names[:3] == ["airborne", "sliding", "rolling"] and "next sliding segment" in names[3]
    split = float(np.ravel(tf.point.solution.segment_start_s)[1])
    for ax in fig.axes:
        xs = [np.ravel(np.asarray(line.get_xdata(), dtype=float))[0] for line in ax.get_lines()
              if line.get_linestyle() == "--"]
        assert xs == [pytest.approx(split)]
    assert "SYNTHETIC" not in fit_figure(tf, False).get_suptitle()


def test_the_estimates_bands_are_not_a_phase_colour() -> None:
    from fit.present.online_figures import estimates_figure
    from ingest.replay import run_record

    estimates = run_record(read_record(BAGS / "O5.mcap")).estimates
    fig = estimates_figure(estimates, title="O5")
    assert to_hex(BAND) not in {to_hex(c) for c in PHASE_COLOURS.values()}
    for ax in fig.axes[1:]:
        band = ax.collections[0]
        rgba = np.asarray(band.get_facecolor(), dtype=float)[0]
        assert to_hex((rgba[0], rgba[1], rgba[2])) == to_hex(BAND)
        # the phases are a strip at the foot of the prediction panels, not behind the band
        spans = [p for p in ax.patches if isinstance(p, Rectangle)]
        assert spans and all(p.get_height() <= 0.05 for p in spans)


def test_tornado_bars_sit_side_by_side_and_a_missing_one_is_explained() -> None:
    est = SpeedEstimate(median_m_s=20.0, interval_m_s=(17.0, 23.0), draws=1000,
                        effective_draws=500.0, slide_to_stop_median_m_s=19.0,
                        slide_to_stop_interval_m_s=(15.0, 23.0),
                        sensitivity={"f_s": (18.5, 19.5), "ω0": (19.8, float("nan"))})
    fig = tornado_figure(est, Evidence(distance_m=45.0, thetaf_rad=28.0, r_m=1.1, k_m=0.68),
                         "dirt")
    ax = fig.axes[0]
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(bars) == 3  # f_s low and high, ω0 low
    spans = sorted((b.get_y(), b.get_y() + b.get_height()) for b in bars)
    assert all(a[1] <= b[0] for a, b in itertools.pairwise(spans))  # none on another
    assert "too few prior draws reproduce the evidence with ω0 in its highest tenth" \
        in ax.get_xlabel()
    assert "148 ft" in ax.get_title() and "dirt" in ax.get_title()
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == [
        "lowest tenth of the prior", "highest tenth"]


def test_the_across_test_figures_have_error_bars_and_few_ticks() -> None:
    points = [FittedPoint(f"T{i}", "dirt" if i % 2 else "pavement",
                          {"a1": -7.0 + 0.1 * i, "alpha1[0]": 5.0 + 0.2 * i, "a2": -2.5 + 0.01 * i,
                           "alpha2": -2.0 - 0.01 * i, "f_s": 0.8, "h1_over_r[0]": 0.5,
                           "h2_over_r": 0.35, "t2_over_tf": 0.3, "theta2_over_thetaf": 0.3,
                           "d2_over_df": 0.5}) for i in range(8)]
    acc = accelerations_figure(points, "SYNTHETIC data")
    assert acc.get_suptitle() == "SYNTHETIC data"
    assert surface_figure(points).get_suptitle() == ""  # measured data: no label
    for ax in acc.axes:
        assert len(ax.get_xticks()) <= 8
        texts = [t.get_text() for t in ax.texts]
        assert sorted(texts) == sorted(p.test_id for p in points)
    bars = surface_figure(points).axes[0]
    assert "mean ± SD" in bars.get_title() and len(bars.containers) >= 2
    assert any(c.has_yerr for c in bars.containers if hasattr(c, "has_yerr"))


def test_the_fit_figure_shows_gps_before_the_trip_flagged_samples_and_bands() -> None:
    from fit.inference.setup_fit import fit_uncertainty
    from ingest.fit_setup import figure_marks

    record = read_record(BAGS / "S1.mcap")
    tf = fit_record(record)
    intervals, _ = fit_uncertainty(tf, 20, 0)
    marks = figure_marks(record, tf)
    fig = fit_figure(tf, record.synthetic, intervals, marks)
    speed = fig.axes[1]
    labels = [t.get_text() for t in speed.get_legend().get_texts()]  # type: ignore[union-attr]
    assert {"GPS speed", "GPS, not used (after trip or no fix)"} <= set(labels)
    gps = next(m for m in marks if m.label == "GPS speed")
    assert gps.t_s.max() < 0.0  # GPS is CG speed only before the trip
    assert speed.get_xlim()[0] < gps.t_s.min() < 0.0  # the time axis reaches back to it
    for ax in fig.axes:  # every fitted curve has its band, around the fit
        (band,) = [c for c in ax.collections if c.get_label() == "fit, 90 % band (bootstrap)"]
        fit_line = next(line for line in ax.get_lines() if line.get_label() == "fit")
        y = np.asarray(fit_line.get_ydata(), dtype=float)
        lo, hi = band.get_paths()[0].get_extents().y0, band.get_paths()[0].get_extents().y1
        assert lo <= np.median(y) <= hi
