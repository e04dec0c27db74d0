"""What the tests of fit.online's parts share: a trip state and particles drawn for it; a
bag's roll rate run through the estimator."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fit.model.paper import published_tests
from fit.model.priors import Priors
from fit.online import Estimate, OnlineConfig, OnlineEstimator
from fit.online.discrepancy import DIM
from fit.online.particles import Particles, TripPrior
from ingest.mcap_record import read_record

BAGS = Path(__file__).resolve().parents[3] / "bags"

TRIP = TripPrior(v0_m_s=18.0, v0_sd=0.4, omega0_rad_s=4.0, omega0_sd=0.2, theta0_rad=1.0,
                 theta0_sd=0.03, t1_s=0.25, t1_sd=0.02, t1_range=(0.03, 0.5))
R_M, K_M, G_M_S2 = 1.05, 0.66, 9.80665
"""The vehicle the particles are drawn for (m, m, m/s²)."""


def draw(n: int = 800, seed: int = 1, shape: tuple[float, float] = (1.0, 0.0)) -> Particles:
    """``n`` particles for `TRIP` on pavement (Table 3's posterior predictive, its scales ×
    1.5; the rolling shape's prior ``shape``, `Particles.draw`)."""
    priors = Priors.from_tests(published_tests(), "pavement")
    return Particles.draw(n, TRIP, priors, 1.5, DIM, R_M, K_M, G_M_S2,
                          np.random.default_rng(seed), shape)


def bag_roll_rates(record_id: str = "S3") -> tuple[OnlineConfig, np.ndarray, np.ndarray]:
    """A bag's vehicle and trip state, and its roll rate (s, rad/s; roll direction +)."""
    rec = read_record(BAGS / f"{record_id}.mcap")
    assert rec.vehicle is not None and rec.roll_rate is not None and rec.roll_initiation
    ri = rec.roll_initiation
    cfg = OnlineConfig(r_m=rec.vehicle.r_m, k_m=rec.vehicle.k_m, surface="dirt",
                       trip_s=ri.t_s, first_contact_s=rec.first_contact_s,
                       v0_m_s=ri.speed_m_s, omega0_rad_s=ri.roll_rate_rad_s,
                       theta0_rad=ri.roll_angle_rad)
    good = rec.roll_rate.usable
    return cfg, rec.roll_rate.t_s[good], rec.roll_rate.values[good] * rec.roll_direction


def run_rates(cfg: OnlineConfig, t: np.ndarray, w: np.ndarray) -> OnlineEstimator:
    """An estimator fed these roll rates (s, rad/s) in order."""
    est = OnlineEstimator(cfg)
    for ti, wi in zip(t.tolist(), w.tolist(), strict=True):
        est.push_roll_rate(ti, wi)
    return est


def by_time(ests: list[Estimate]) -> dict[float, Estimate]:
    """Estimates by their time (s)."""
    return {e.t_s: e for e in ests}
