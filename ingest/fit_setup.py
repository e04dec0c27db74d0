"""What the fitter takes from a test record (`setup_from_record`), and the fits of records:
one (`fit_record`), or Table 3's from a folder of them (`fit_bags`). The glue between records
(`ingest`) and the fitter (`fit`), which takes plain arrays.

The inputs r, k, v0, ω0, θ0, t1 and the measured totals df, θf come from the record (its
vehicle, roll initiation, first contact and totals); times are taken from roll initiation.
Translation data: the CG positions if there are two or more, else the CG speeds. Rotation
data: the roll rate where its usable samples cover the roll (90 % of it or more), else the
roll angles, else what usable roll rate there is. Flagged samples are left out.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from fit.errors import FitError
from fit.inference.fitter import FitInputs, Observations
from fit.inference.setup_fit import FitSetup, TestFit, fit_setup
from fit.model.paper import published_tests
from fit.model.units import G_PAPER_M_S2, G_STANDARD_M_S2
from fit.table3.refit import FittedTest, fit_table3
from ingest.errors import IngestError
from ingest.events import detect_events
from ingest.mcap_record import read_record
from ingest.record import Channel, TestRecord

if TYPE_CHECKING:
    from fit.present.fit_figures import DataMarks

COVERAGE = 0.9
"""Fraction of the roll the usable roll rate must cover to be the rotation data."""


def _need(value: float | None, what: str, record: TestRecord, hint: str) -> float:
    if value is None or not np.isfinite(value):
        raise FitError(f"{record.test_id}: the record has no {what}; {hint}")
    return float(value)


def _observations(ch: Channel, kind: str, t0: float, t_end: float | None) -> Observations:
    keep = ch.usable & (ch.t_s >= t0)
    if t_end is not None:
        keep &= ch.t_s <= t_end
    return Observations(kind, ch.t_s[keep] - t0, ch.values[keep], ch.source)


def setup_from_record(record: TestRecord, g_m_s2: float = G_STANDARD_M_S2) -> FitSetup:
    """The fitter's inputs and data from a record.

    Raises:
        FitError: the record lacks something the fit needs (names it and where it comes from).
    """
    hint_yaml = "give it in test.yaml (see the README's video-analysis schema)"
    if record.vehicle is None:
        raise FitError(f"{record.test_id}: the record has no vehicle (r and k); {hint_yaml}")
    ri = record.roll_initiation
    if ri is None:
        raise FitError(f"{record.test_id}: the record has no roll initiation time; "
                       "give it with --trip-time when ingesting, or in test.yaml")
    t0 = ri.t_s
    v0 = _need(ri.speed_m_s, "speed at roll initiation (v0)", record,
               "ingest GPS data before the trip or give roll_initiation.speed_mph")
    w0 = _need(ri.roll_rate_rad_s, "roll rate at roll initiation (ω0)", record,
               "ingest a roll-rate channel or give roll_initiation.roll_rate_deg_s")
    th0 = _need(ri.roll_angle_rad, "roll angle at roll initiation (θ0)", record,
                "ingest roll angles or a roll rate from a level start, or give "
                "roll_initiation.roll_angle_rolls")
    t1 = _need(record.first_contact_s, "first ground contact time (t1)", record,
               f"give first_contact_s; {hint_yaml}") - t0
    df = _need(record.rest_distance_m, "rest distance (df)", record,
               "give rest_distance_ft or ingest positions up to rest")
    thf = _need(record.total_roll_rad, "total roll angle (θf)", record,
                "give total_roll_rolls or ingest roll angles up to rest")
    inputs = FitInputs(r_m=record.vehicle.r_m, k_m=record.vehicle.k_m, v0_m_s=v0,
                       omega0_rad_s=w0, theta0_rad=th0, t1_s=t1, df_m=df, thetaf_rad=thf,
                       g_m_s2=g_m_s2)
    notes = []
    ev = detect_events(record)
    t_end = ev.rest_s + 0.3 if ev.rest_s is not None else None
    trans = None
    if record.distance is not None and record.distance.usable.sum() >= 2:
        trans = _observations(record.distance, "distance", t0, None)
    elif record.speed is not None and record.speed.usable.sum() >= 2:
        trans = _observations(record.speed, "speed", t0, t_end)
    rot = None
    rate = record.roll_rate
    if rate is not None:
        span = (rate.t_s >= t0) & (rate.t_s <= (t_end if t_end is not None else rate.t_s[-1]))
        coverage = float(rate.usable[span].mean()) if span.any() else 0.0
        if coverage >= COVERAGE:
            rot = _observations(rate, "roll_rate", t0, t_end)
        else:
            notes.append(f"roll rate not used: its usable samples cover {100 * coverage:.0f} % "
                         "of the roll (clipped, failed or missing)")
    if rot is None and record.roll_angle is not None and record.roll_angle.usable.sum() >= 2:
        rot = _observations(record.roll_angle, "roll_angle", t0, None)
    if rot is None and rate is not None and rate.usable.sum() >= 10:
        rot = _observations(rate, "roll_rate", t0, t_end)
        notes.append("rotation R² from the partial roll rate: no roll angles in the record")
    for obs in (trans, rot):
        if obs is not None and obs.t_s.size < 2:
            raise FitError(f"{record.test_id}: {obs.source}: fewer than 2 usable samples after "
                           "roll initiation")
    return FitSetup(record.test_id, inputs, trans, rot, t0, tuple(notes))


def fit_record(record: TestRecord, segments: int | Literal["auto"] = "auto",
               g_m_s2: float = G_STANDARD_M_S2) -> TestFit:
    """Fit one record (`fit.inference.setup_fit.fit_setup` of `setup_from_record`).

    Raises:
        FitError: the record lacks what the fit needs, or no parameter set fits.
    """
    return fit_setup(setup_from_record(record, g_m_s2), segments)


def figure_marks(record: TestRecord, tf: TestFit) -> list[DataMarks]:
    """What a fit's figure shows of the record beyond the fitted data: the GPS speed before
    the trip (and the GPS samples not used: after the trip, no fix), the rotation data
    before roll initiation, and the rotation samples left out as flagged."""
    from fit.present.fit_figures import DataMarks

    t0 = tf.setup.t0_s
    out: list[DataMarks] = []
    gps = record.gps_speed
    if gps is not None:
        ok = gps.usable
        out.append(DataMarks("speed", gps.t_s[ok] - t0, gps.values[ok], "GPS speed", "C2", "."))
        out.append(DataMarks("speed", gps.t_s[~ok] - t0, gps.values[~ok],
                             "GPS, not used (after trip or no fix)"))
    rot = tf.setup.rot
    ch: Channel | None = None if rot is None else getattr(record, rot.kind, None)
    if rot is not None and ch is not None:
        before = (ch.t_s < t0) & ch.usable
        out.append(DataMarks(rot.kind, ch.t_s[before] - t0, ch.values[before],
                             "before roll initiation (not fitted)", "0.55", "-"))
        out.append(DataMarks(rot.kind, ch.t_s[~ch.usable] - t0, ch.values[~ch.usable],
                             "flagged (clipped, stuck, …): not fitted"))
    return [m for m in out if m.t_s.size]


def fit_bags(folder: str | Path = "bags", uncertainty: bool = False, replicates: int = 200,
             tests: Sequence[str] | None = None, done: Callable[[str], object] | None = None
             ) -> list[FittedTest]:
    """Table 3 from ``folder/<ID>.mcap`` for each test of it (or the given IDs), fitted with
    the paper's g (`fit.table3.refit.fit_table3`).

    Raises:
        IngestError: a record is missing or unreadable.
        FitError: a record cannot be fitted.
    """
    wanted = {t.upper() for t in tests} if tests else None
    setups = {}
    for test in published_tests():
        if wanted is not None and test.test_id not in wanted:
            continue
        path = Path(folder) / f"{test.test_id}.mcap"
        if not path.is_file():
            raise IngestError(f"{path}: no record for test {test.test_id} (make them with "
                              "'rollover synth --out bags')")
        setups[test.test_id] = setup_from_record(read_record(path), G_PAPER_M_S2)
    return fit_table3(setups, uncertainty, replicates, done)
