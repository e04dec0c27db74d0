"""fit.online.predict: the remaining motion from each particle's state."""

from __future__ import annotations

import numpy as np
import pytest

from fit.online import Tuning
from fit.online.discrepancy import Discrepancy
from fit.online.predict import predict
from fit.online.trajectory import AIRBORNE, REST, ROLLING, SLIDING

from .helpers import R_M, draw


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
        # within 1e-5: in the last 1 % of a particle's rolling time its deceleration is held
        # finite (fit.online.trajectory), which leaves it a little more roll
        assert pr.thetaf_rad == pytest.approx(float(np.dot(w, tr.thf)), rel=1e-5)
        assert pr.df_m == pytest.approx(float(np.dot(w, tr.df)), rel=1e-5)
        assert pr.tf_s == pytest.approx(float(np.dot(w, np.maximum(tr.tf, t))), rel=1e-5)
    assert seen == {AIRBORNE, SLIDING, ROLLING, REST}
