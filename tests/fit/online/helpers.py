"""What the tests of fit.online's parts share: a trip state and particles drawn for it."""

from __future__ import annotations

import numpy as np

from fit.model.paper import published_tests
from fit.model.priors import Priors
from fit.online.discrepancy import DIM
from fit.online.particles import Particles, TripPrior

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
