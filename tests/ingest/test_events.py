"""ingest.events: the running integral of the roll rate."""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid

from ingest.events import running_integral


def test_the_running_integral_is_scipys_cumulative_trapezoid() -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.0005, 0.0015, 5000))  # uneven steps, as logs have
    y = np.sin(7 * t) + rng.normal(0, 0.1, t.size)
    want = cumulative_trapezoid(y, t, initial=0)
    np.testing.assert_allclose(running_integral(y, t), want, rtol=1e-12, atol=1e-15)
    ramp = running_integral(np.full(11, 2.0), np.linspace(0.0, 1.0, 11))
    np.testing.assert_allclose(ramp, 2.0 * np.linspace(0.0, 1.0, 11), rtol=1e-15)
    assert running_integral(np.array([5.0]), np.array([1.0])).tolist() == [0.0]
