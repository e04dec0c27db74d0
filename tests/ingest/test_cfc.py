"""SAE J211-1 CFC filter: coefficients, frequency response corridor, zero phase, padding."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ingest.cfc import CFC_CLASSES, cfc_filter, coefficients, response_db
from ingest.errors import IngestError


@pytest.mark.parametrize("cfc", CFC_CLASSES)
def test_coefficients_follow_the_published_formula(cfc: int) -> None:
    dt = 1.0 / (20.0 * cfc)
    # J211-1 Appendix C, written out independently of the implementation
    wd = 2 * math.pi * cfc * 2.0775
    wa = math.tan(wd * dt / 2)
    a0 = wa**2 / (1 + math.sqrt(2) * wa + wa**2)
    b1 = -2 * (wa**2 - 1) / (1 + math.sqrt(2) * wa + wa**2)
    b2 = (-1 + math.sqrt(2) * wa - wa**2) / (1 + math.sqrt(2) * wa + wa**2)
    (c0, c1, c2), (d1, d2) = coefficients(cfc, dt)
    assert (c0, c1, c2) == pytest.approx((a0, 2 * a0, a0), rel=1e-13)
    assert (d1, d2) == pytest.approx((b1, b2), rel=1e-13)
    assert (c0 + c1 + c2) / (1 - d1 - d2) == pytest.approx(1.0, rel=1e-12)  # unit DC gain


@pytest.mark.parametrize("cfc", CFC_CLASSES)
def test_frequency_response_lies_in_the_j211_corridor(cfc: int) -> None:
    dt = 1.0 / (20.0 * cfc)  # well above the 10 × CFC minimum
    f_h, f_n = float(cfc), 5.0 / 3.0 * cfc
    passband = response_db(cfc, dt, np.geomspace(0.1, f_h, 200))
    assert passband.max() <= 0.5 and passband.min() >= -1.0  # +0.5 / -1 dB up to F_H
    at_fn = float(response_db(cfc, dt, [f_n])[0])
    assert -4.0 <= at_fn <= 0.5  # +0.5 / -4 dB at F_N
    assert at_fn == pytest.approx(-3.0, abs=0.2)  # the -3 dB point of the class
    stop = response_db(cfc, dt, np.geomspace(f_n, 4.5 * f_n, 100))
    assert np.all(np.diff(stop) < 0)  # falls monotonically past F_N
    assert stop[-1] < -30.0  # and is below -30 dB by 4.5 F_N


def test_zero_phase_and_unchanged_constants_and_ramps() -> None:
    dt = 1e-4
    t = np.arange(0, 1, dt)
    slow = np.sin(2 * np.pi * 5 * t)  # far inside the passband of CFC 180
    out = cfc_filter(slow, dt, 180)
    inner = slice(1000, -1000)
    assert np.max(np.abs(out[inner] - slow[inner])) < 1e-3
    lag = np.argmax(np.correlate(out, slow, "full")) - (t.size - 1)
    assert lag == 0
    np.testing.assert_allclose(cfc_filter(np.full(500, 7.0), 1e-3, 60), 7.0, rtol=1e-13)
    ramp = 3.0 + 2.0 * t
    assert np.max(np.abs(cfc_filter(ramp, dt, 60) - ramp)) < 1e-5


def test_filter_attenuates_high_frequency() -> None:
    dt = 1e-4
    t = np.arange(0, 0.5, dt)
    noise = np.sin(2 * np.pi * 2000 * t)
    assert np.std(cfc_filter(noise, dt, 60)[500:-500]) < 1e-3 * np.std(noise)


def test_bad_input() -> None:
    with pytest.raises(IngestError, match="CFC 1000 needs a sample rate of at least 10000 Hz"):
        cfc_filter(np.zeros(100), 1e-3, 1000)
    with pytest.raises(IngestError, match="NaN or infinite"):
        cfc_filter(np.array([0.0, np.nan, 1.0, 2.0]), 1e-4, 60)
    with pytest.raises(IngestError, match="at least 3 samples"):
        cfc_filter(np.zeros(2), 1e-4, 60)


@pytest.mark.parametrize(("dt_s", "cfc", "n"), [(1e-3, 60.0, 20000), (1e-4, 60.0, 20000),
                                                (1e-4, 600.0, 5000), (0.01, 1.0, 40),
                                                (1e-3, 60.0, 3)])
def test_the_filter_is_scipys_lfilter_forward_and_back(dt_s: float, cfc: float, n: int) -> None:
    # the reference: scipy.signal's lfilter from its steady state (lfilter_zi), forward then
    # backward over the same padded samples
    from scipy.signal import lfilter, lfilter_zi

    from ingest.cfc import coefficients, pad_samples

    rng = np.random.default_rng(n)
    x = np.cumsum(rng.normal(size=n)) + 3.0 * np.sin(np.arange(n) * dt_s * 20.0) + 7.0
    (a0, a1, a2), (b1, b2) = coefficients(cfc, dt_s)
    b, a = [a0, a1, a2], [1.0, -b1, -b2]
    m = min(pad_samples(cfc, dt_s), n - 1)
    padded = np.concatenate([2 * x[0] - x[m:0:-1], x, 2 * x[-1] - x[-2:-m - 2:-1]])
    zi = lfilter_zi(b, a)
    y = lfilter(b, a, padded, zi=zi * padded[0])[0][::-1]
    y = lfilter(b, a, y, zi=zi * y[0])[0][::-1][m:m + n]
    got = cfc_filter(x, dt_s, cfc)
    np.testing.assert_allclose(got, y, rtol=0, atol=1e-12 * np.max(np.abs(y)))
