"""fit.online.score: the estimates against the truth."""

from __future__ import annotations

import numpy as np
import pytest

from fit.model import Phase
from fit.online import Estimate
from fit.online.score import score


def _estimate(t_s: float, thetaf_rad: float, thetaf_sd_rad: float, phase: Phase) -> Estimate:
    return Estimate(t_s=t_s, phase=phase, df_m=20.0, df_sd_m=1.0, thetaf_rad=thetaf_rad,
                    thetaf_sd_rad=thetaf_sd_rad, tf_s=3.0, tf_sd_s=0.1, speed_m_s=0.0,
                    distance_m=0.0, roll_rate_rad_s=0.0, roll_angle_rad=0.0, f_s=0.5,
                    h1_m=0.4, h2_m=0.4, trip_s=0.0, first_contact_s=0.1, peak_s=0.5)


def test_theta_f_below_the_measured_angle_counts_the_reading_error() -> None:
    # θf = 10 ± 0.01 rad against an angle measured at 10.05 rad: 5 SDs of θf below it, but
    # within 2 SDs once a 0.03 rad reading error of the measured angle is counted too
    ests = [_estimate(0.1 * i, 10.0, 0.01, Phase.ROLLING) for i in range(1, 11)]

    def measured(t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, 10.05)

    assert score(ests, 0.0, 20.0, 10.0, 2.0, measured).below_measured == 10
    assert score(ests, 0.0, 20.0, 10.0, 2.0, measured, angle_sd_rad=0.03).below_measured == 0
    assert score(ests, 0.0, 20.0, 10.0, 2.0, measured, angle_sd_rad=0.02).below_measured == 10


def test_bands_and_the_first_rest() -> None:
    # half the estimates hold the final θf within 1 SD, all within 2; rest first declared at
    # 0.8 s against a true rest at 1.0 s
    ests = [_estimate(0.1 * i, 10.0 + (0.015 if i % 2 else 0.005), 0.01,
                      Phase.REST if i >= 8 else Phase.ROLLING) for i in range(1, 11)]
    s = score(ests, 0.0, 20.0, 10.0, 1.0, lambda t: np.zeros(t.shape))
    assert (s.band1_thetaf, s.band2_thetaf, s.band1_df) == (0.5, 1.0, 1.0)
    assert s.rest_declared_s == pytest.approx(-0.2)
    assert s.worst_half_thetaf == pytest.approx(0.0015)
    # before the true rest (0.1–0.9 s): five estimates 1.5 SDs off, four 0.5; df on the mark
    assert s.z2_thetaf == pytest.approx((5 * 1.5**2 + 4 * 0.5**2) / 9)
    assert s.z2_df == 0.0


def test_the_wrong_phases_by_true_and_published() -> None:
    # true phases: airborne to 0.2 s, sliding to 0.5, rolling to 1.0, then rest; published
    # rolling until 1.3 s (rest declared late) and sliding for one estimate in the roll
    t = np.round(np.arange(0.005, 1.6, 0.01), 3)  # off the changes ± 50 ms by 5 ms
    published = np.select([t < 0.2, t < 0.5, t < 1.3], [Phase.AIRBORNE, Phase.SLIDING,
                                                         Phase.ROLLING], Phase.REST)
    published[np.flatnonzero(t == 0.705)] = Phase.SLIDING
    ests = [_estimate(float(x), 10.0, 0.1, Phase(int(p))) for x, p in zip(t, published,
                                                                         strict=True)]
    s = score(ests, 0.0, 20.0, 10.0, 1.0, lambda x: np.zeros(x.shape), (0.2, 0.5, 1.0), 0.5)
    far = 160 - 5 - 3 * 10  # the 160 estimates, less those within 50 ms of 0, 0.2, 0.5, 1.0
    # 1.055–1.295 s: 25 estimates at rest published rolling; 0.705 s: one rolling as sliding
    assert [cell[:2] for cell in s.phase_wrong] == [(Phase.REST, Phase.ROLLING),
                                                    (Phase.ROLLING, Phase.SLIDING)]
    assert [cell[2] for cell in s.phase_wrong] == pytest.approx([25 / far, 1 / far])
    assert s.phase_right == pytest.approx(1 - 26 / far)
