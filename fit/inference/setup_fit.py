"""The fit of one test from what the fitter takes of it (`FitSetup`: the inputs and the
translation and rotation data as arrays; `ingest.fit_setup` makes one from a record)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from fit.inference.fitter import (
    FitInputs,
    Observations,
    PointFit,
    constant_deceleration,
    fit,
    split_suggested,
)
from fit.inference.uncertainty import Intervals, TripSpeedEffect, bootstrap, trip_speed_effect


@dataclass(frozen=True)
class FitSetup:
    """What one record gives the fitter."""

    test_id: str
    inputs: FitInputs
    trans: Observations | None
    rot: Observations | None
    t0_s: float
    notes: tuple[str, ...]


@dataclass(frozen=True)
class TestFit:
    """One record fitted: the setup, the point fit, the constant-deceleration baseline."""

    setup: FitSetup
    point: PointFit
    baseline_r2_trans: float | None
    baseline_r2_rot: float | None
    notes: tuple[str, ...]


def fit_setup(setup: FitSetup, segments: int | Literal["auto"] = "auto") -> TestFit:
    """Fit one test. ``segments="auto"``: one sliding segment, or two where one cannot
    describe the data (`fit.inference.fitter.split_suggested`), said in the notes, as are
    the search's own (`PointFit.notes`).

    Raises:
        FitError: no parameter set fits.
    """
    n = 1 if segments == "auto" else segments
    point = fit(setup.inputs, setup.trans, setup.rot, n)
    notes = list(setup.notes)
    why = split_suggested(point, setup.rot)
    if why is not None:
        if segments == "auto":
            point = fit(setup.inputs, setup.trans, setup.rot, 2)
            notes.append(f"one sliding segment does not describe the data: {why}; fitted "
                         "with two")
        else:
            notes.append(f"one sliding segment does not describe the data: {why}")
    notes += point.notes  # the search's own: not converged, f_s at an end of its range
    b_trans, b_rot = constant_deceleration(setup.inputs, setup.trans, setup.rot)
    return TestFit(setup, point, b_trans, b_rot, tuple(notes))


def fit_uncertainty(tf: TestFit, replicates: int = 200, seed: int = 0
                    ) -> tuple[Intervals, TripSpeedEffect]:
    """How sure one test's fit is: the bootstrap's 90 % intervals (``replicates`` refits from
    ``seed``) and the fit with the trip speed v0 × (1 ∓ 8 %).

    Raises:
        FitError: as `fit.inference.uncertainty.bootstrap` and `trip_speed_effect`.
    """
    s = tf.setup
    intervals = bootstrap(s.inputs, s.trans, s.rot, tf.point, replicates=replicates, seed=seed)
    return intervals, trip_speed_effect(s.inputs, s.trans, s.rot, tf.point.segments)
