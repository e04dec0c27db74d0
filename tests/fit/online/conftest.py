"""Fixtures of fit.online's tests."""

from __future__ import annotations

import numpy as np
import pytest

from fit.online import OnlineConfig, OnlineEstimator
from tests.fit.online.helpers import bag_roll_rates, run_rates


@pytest.fixture(scope="session")
def clean() -> tuple[OnlineConfig, np.ndarray, np.ndarray, OnlineEstimator]:
    """S3's vehicle, trip state and roll rate, and the estimator that ran them (read only)."""
    cfg, t, w = bag_roll_rates()
    return cfg, t, w, run_rates(cfg, t, w)
