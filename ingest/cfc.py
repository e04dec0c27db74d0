"""SAE J211-1 / ISO 6487 channel frequency class (CFC) filtering.

The two-pole Butterworth low-pass of SAE J211-1 Appendix C, run forward and then backward
(four poles in all, zero phase)::

    ωd = 2π · CFC · 2.0775            ωa = sin(ωd·T/2) / cos(ωd·T/2)
    a0 = ωa² / (1 + √2·ωa + ωa²)      a1 = 2·a0      a2 = a0
    b1 = −2·(ωa² − 1) / (1 + √2·ωa + ωa²)
    b2 = (−1 + √2·ωa − ωa²) / (1 + √2·ωa + ωa²)
    Y[t] = a0·X[t] + a1·X[t−1] + a2·X[t−2] + b1·Y[t−1] + b2·Y[t−2]

End padding: the record is extended at each end by its odd reflection about the end sample
(``2·x[0] − x[k]``), ten time constants of the filter long (at least 3 samples), and each pass
starts in the steady state of its first (padded) sample, so a constant passes unchanged and the
start-up transients fall outside the data; the padding is cut off afterwards.
The -3 dB frequency of the four-pole result is 1.667 · CFC (J211: CFC 60 → 100 Hz).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ingest.errors import IngestError

CFC_CLASSES = (20, 60, 180, 600, 1000)


def coefficients(cfc: float, dt_s: float) -> tuple[tuple[float, float, float],
                                                    tuple[float, float]]:
    """(a0, a1, a2), (b1, b2) of J211-1 Appendix C for a sample interval ``dt_s``.

    Raises:
        IngestError: the sample rate is not above six times the -3 dB frequency.
    """
    if not (cfc > 0 and dt_s > 0):
        raise IngestError(f"CFC {cfc} and sample interval {dt_s} s must be > 0")
    if 1.0 / dt_s < 6.0 * 1.667 * cfc:
        raise IngestError(f"CFC {cfc:g} needs a sample rate of at least {10 * cfc:g} Hz "
                          f"(6 × its -3 dB frequency); the data have {1 / dt_s:.4g} Hz")
    wd = 2.0 * math.pi * cfc * 2.0775
    wa = math.sin(wd * dt_s / 2.0) / math.cos(wd * dt_s / 2.0)
    den = 1.0 + math.sqrt(2.0) * wa + wa * wa
    a0 = wa * wa / den
    b1 = -2.0 * (wa * wa - 1.0) / den
    b2 = (-1.0 + math.sqrt(2.0) * wa - wa * wa) / den
    return (a0, 2.0 * a0, a0), (b1, b2)


def pad_samples(cfc: float, dt_s: float) -> int:
    """Samples of end padding: ten time constants 1/(2π·2.0775·CFC), at least 3."""
    return max(3, math.ceil(10.0 / (2.0 * math.pi * 2.0775 * cfc * dt_s)))


def cfc_filter(values: npt.ArrayLike, dt_s: float, cfc: float) -> npt.NDArray[np.float64]:
    """Filter uniformly sampled values with CFC ``cfc`` (zero phase, J211-1 Appendix C).

    Raises:
        IngestError: too few samples, non-finite values, or a sample rate too low for the class.
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or x.size < 3:
        raise IngestError(f"CFC filter needs at least 3 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise IngestError("CFC filter: the data hold NaN or infinite values; remove or "
                          "interpolate them first")
    ff, fb = coefficients(cfc, dt_s)
    n = min(pad_samples(cfc, dt_s), x.size - 1)
    padded = np.concatenate([2 * x[0] - x[n:0:-1], x, 2 * x[-1] - x[-2:-n - 2:-1]])
    y = _one_pass(ff, fb, padded)[::-1]
    y = _one_pass(ff, fb, y)[::-1]
    out: npt.NDArray[np.float64] = y[n:n + x.size]
    return out


def _one_pass(ff: tuple[float, float, float], fb: tuple[float, float],
              x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """One forward pass of the J211 recursion y[i] = a0·x[i] + a1·x[i−1] + a2·x[i−2] +
    b1·y[i−1] + b2·y[i−2], started in the steady state of the first sample (as if it had held
    for ever: what scipy.signal's ``lfilter`` with ``lfilter_zi`` does). The feedback part is
    the solve of a unit lower-triangular banded system (LAPACK ``dtbtrs``: forward
    substitution), which needs scipy.linalg only — scipy.signal takes 0.9 s to import."""
    from scipy.linalg.lapack import dtbtrs

    (a0, a1, a2), (b1, b2) = ff, fb
    x0 = float(x[0])
    y0 = x0 * (a0 + a1 + a2) / (1.0 - b1 - b2)  # the steady state of x0
    prev1 = np.concatenate([[x0], x[:-1]])
    prev2 = np.concatenate([[x0, x0], x[:-2]])
    rhs = a0 * x + a1 * prev1 + a2 * prev2
    rhs[0] += b1 * y0 + b2 * y0
    if rhs.size > 1:
        rhs[1] += b2 * y0
    band = np.empty((3, x.size))
    band[0], band[1], band[2] = 1.0, -b1, -b2
    y, info = dtbtrs(band, rhs[:, None], uplo="L", diag="U")
    if info != 0:  # a unit diagonal is never singular: a LAPACK argument error
        raise IngestError(f"CFC filter: LAPACK dtbtrs failed (info {info})")
    return np.asarray(y[:, 0], dtype=np.float64)


def response_db(cfc: float, dt_s: float, f_hz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Gain of the forward-backward filter at frequencies ``f_hz``, dB (|H|² of one pass)."""
    (a0, a1, a2), (b1, b2) = coefficients(cfc, dt_s)
    z = np.exp(-1j * 2 * np.pi * np.asarray(f_hz, dtype=np.float64) * dt_s)
    h = (a0 + a1 * z + a2 * z**2) / (1 - b1 * z - b2 * z**2)
    gain: npt.NDArray[np.float64] = 20 * np.log10(np.maximum(np.abs(h) ** 2, 1e-300))
    return gain
