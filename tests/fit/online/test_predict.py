"""fit.online.predict: the remaining motion from each particle's state."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fit.online import Tuning
from fit.online.discrepancy import DIM, SLOPE, Discrepancy
from fit.online.predict import _to_rolling, expected_face, predict
from fit.online.trajectory import AIRBORNE, REST, ROLLING, SLIDING

from .helpers import R_M, draw


def is_weighted_median(x: float, values: np.ndarray, weights: np.ndarray,
                       rel: float = 0.0) -> bool:
    """Whether ``x`` is a weighted median of ``values`` (to ``rel``): the weights of the
    values below it are at most half, of those at or below it at least half."""
    below = float(weights[values < x * (1 - rel)].sum())
    upto = float(weights[values <= x * (1 + rel)].sum())
    return below <= 0.5 + 1e-12 and upto >= 0.5 - 1e-12


@pytest.mark.parametrize("shape", [(1.0, 0.0), (0.7, 0.4)])
def test_without_a_discrepancy_the_predictions_are_the_models_rest(
        shape: tuple[float, float]) -> None:
    p = draw(400, seed=3, shape=shape)
    tr = p.traj
    assert (np.ptp(tr.q) > 0.5) == (shape[1] > 0)
    seen = set()
    for t in (0.05, 0.4, 0.8, 1.5, 2.5, 4.0, 8.0):
        st = tr.at(t)
        seen |= set(np.unique(st.phase).tolist())
        pr = predict(p, Discrepancy(Tuning()), st, t, R_M, 0.1, 2.0, rate_live=False)
        w = p.weights
        # the particles' weighted medians, within 1e-5: in the last 1 % of a particle's
        # rolling time its deceleration is held finite (fit.online.trajectory), which leaves
        # it a little more roll
        assert is_weighted_median(pr.thetaf_rad, tr.thf, w, rel=1e-5)
        assert is_weighted_median(pr.df_m, tr.df, w, rel=1e-5)
        assert is_weighted_median(pr.tf_s, np.maximum(tr.tf, t), w, rel=1e-5)
        # the SDs are the distribution's, about its mean, which the skew puts higher
        assert pr.thetaf_sd_rad >= np.sqrt(float(np.dot(w, (tr.thf - np.dot(w, tr.thf)) ** 2)))
    assert float(np.dot(w, tr.thf)) > pr.thetaf_rad
    assert seen == {AIRBORNE, SLIDING, ROLLING, REST}


def test_with_quarter_roll_steps_theta_f_is_a_mixture_of_faces_and_the_end_of_roll() -> None:
    p = draw(400, seed=3)
    tr, w = p.traj, p.weights
    quarter = np.pi / 2
    disc = Discrepancy(Tuning())
    # every particle at its model's rest: the vehicle lies on the last step crossed
    late = tr.at(60.0)
    assert (late.phase == REST).all()
    last = quarter * np.floor(float(tr.thf.min()) / quarter)
    plain = predict(p, disc, late, 60.0, R_M, 0.1, 2.0, rate_live=False)
    on = predict(p, disc, late, 60.0, R_M, 0.1, 2.0, rate_live=False, face=(last, 1.0))
    assert on.thetaf_rad == pytest.approx(last, abs=1e-9)
    mixed = predict(p, disc, late, 60.0, R_M, 0.1, 2.0, rate_live=False, face=(last, 0.8))
    assert mixed.thetaf_rad == pytest.approx(0.8 * last + 0.2 * plain.thetaf_rad, rel=1e-9)
    # the mixture's variance: the particles' spread about its mean plus, within each
    # particle, 0.8·0.2·(end of roll − face)²
    ends = float(np.dot(w, tr.thf))
    var = (float(np.dot(w, (0.2 * (tr.thf - ends)) ** 2))
           + 0.16 * float(np.dot(w, (tr.thf - last) ** 2))
           + plain.thetaf_sd_rad**2 - float(np.dot(w, (tr.thf - ends) ** 2)))
    assert mixed.thetaf_sd_rad == pytest.approx(np.sqrt(var), rel=1e-6)
    # still rolling, with an end of roll each particle knows exactly (no discrepancy): the
    # face nearest it, never below the last step
    st = tr.at(1.5)
    rolling = st.phase == ROLLING
    assert rolling.any() and not (st.phase == REST).any()
    low = quarter * np.floor(float(np.percentile(tr.thf, 50)) / quarter)
    exact = Discrepancy(replace(Tuning(), fast_sd_rad_s=0.0, slow_walk_rad_s=0.0,
                                slope_walk_rad_s2=0.0))
    on = predict(p, exact, st, 1.5, R_M, 0.1, 2.0, rate_live=False, face=(low, 1.0))
    faces = np.maximum(quarter * np.round(tr.thf / quarter), low)
    assert is_weighted_median(on.thetaf_rad, faces, w, rel=1e-9)
    assert on.thetaf_rad == pytest.approx(quarter * round(on.thetaf_rad / quarter), abs=1e-9)
    # with the discrepancy's spread of the roll to come, a quarter roll or more: the end
    # itself, as without faces
    spread = predict(p, disc, st, 1.5, R_M, 0.1, 2.0, rate_live=False, face=(low, 1.0))
    unfaced = predict(p, disc, st, 1.5, R_M, 0.1, 2.0, rate_live=False)
    assert unfaced.thetaf_sd_rad > quarter
    assert spread.thetaf_rad == pytest.approx(max(unfaced.thetaf_rad, low), rel=1e-9)


def test_the_expected_face_goes_from_the_nearest_to_the_end_as_its_spread_grows() -> None:
    quarter = np.pi / 2
    ends = quarter * np.array([3.2, 3.49, 3.51, 3.9, -0.3, 12.0])
    nearest = quarter * np.round(ends / quarter)
    assert expected_face(ends, np.zeros(6)) == pytest.approx(nearest, abs=1e-9)
    assert expected_face(ends, np.full(6, 0.5 * quarter)) == pytest.approx(ends, abs=1e-9)
    # just under half a quarter roll the faces' sum is within 0.003 of a quarter of the end
    assert expected_face(ends, np.full(6, 0.499 * quarter)) == pytest.approx(
        ends, abs=0.003 * quarter)
    assert expected_face(ends, np.full(6, 5 * quarter)) == pytest.approx(ends, abs=1e-9)
    # in between: the mean of the rounding over the normal, by sampling
    rng = np.random.default_rng(1)
    sd = 0.2 * quarter
    draws = ends[:, None] + sd * rng.standard_normal((6, 200_000))
    sampled = (quarter * np.round(draws / quarter)).mean(axis=1)
    assert expected_face(ends, np.full(6, sd)) == pytest.approx(sampled, abs=0.01 * quarter)
    # half-way between two faces it is half-way too, and it rises with the end
    assert expected_face(np.array([3.5 * quarter]), np.array([sd]))[0] == pytest.approx(
        3.5 * quarter, abs=1e-8)
    grid = quarter * np.linspace(2.0, 4.0, 201)
    assert (np.diff(expected_face(grid, np.full(201, sd))) > 0).all()


def test_a_vehicle_whose_roll_stops_while_sliding_slides_on_to_rest() -> None:
    p = draw(400, seed=3)
    tr = p.traj
    st = tr.at(0.4)
    sliding = st.phase == SLIDING
    assert sliding.sum() > 50
    # a roll acceleration offset that stops every roll within a few hundredths of a second
    d = np.zeros((tr.a1.size, DIM))
    d[:, SLOPE] = -200.0
    w2, _, _, _, t_sl, _, d_sl = _to_rolling(tr, st, d, st.omega_rad_s, 0.4, R_M,
                                             st.phase < ROLLING)
    v, a1 = st.v_m_s[sliding], tr.a1[sliding]
    assert (a1 < 0).all()
    # from v to rest at a1, whenever the roll stopped on the way
    assert np.asarray(d_sl)[sliding] == pytest.approx(v**2 / (-2 * a1), rel=1e-9)
    assert np.asarray(t_sl)[sliding] == pytest.approx(v / -a1, rel=1e-9)
    assert np.asarray(w2)[sliding] == pytest.approx(0.0, abs=1e-9)
