"""Priors of the model's unknowns from the Table 3 population (`Priors.from_tests`): for the
trip-speed reconstruction (`fit.inference.speed`) and the streaming estimator (`fit.online`).

- f_s: log-normal fitted to the tests of the same surface (the surface slid on first), because
  f_s depends on the surface (the paper's Figure 6);
- h1/r, h2/r: normal, truncated to > 0, fitted to all tests (S0 left out of h1/r: its two
  values describe a split sliding phase); the paper found them surface-independent;
- ω0, θ0, t1: log-normal, fitted to all tests.

Each keeps the number of tests it was fitted to, for the posterior predictive of a new
vehicle (`predictive_deviates`) that the streaming estimator draws from.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.errors import SpeedError
from fit.model.paper import PublishedTest, first_surface
from fit.model.units import deg_to_rad, rolls_to_rad

FloatArray = npt.NDArray[np.float64]

SURFACES = ("pavement", "dirt")
def surface_of(test: PublishedTest) -> str:
    """The surface a test slid on first: "pavement" or "dirt"."""
    return first_surface(test.surface)


def predictive_deviates(n_fitted: int, rng: np.random.Generator, size: int) -> FloatArray:
    """Draws of a new value's deviation from the mean of ``n_fitted`` normal samples, in
    units of their sample SD: the posterior predictive of the normal model with unknown
    mean and variance (the reference prior), a Student t with n − 1 degrees of freedom times
    √(1 + 1/n). What a sample of n tests says of the next vehicle: its mean and spread are
    themselves estimates, so the next value lies further out, and more often far out, than
    the sample's own spread says (n = 12: an SD 1.15 times the sample's; n = 6: 1.39
    times). A standard normal where ``n_fitted`` is under 3 (not a sample)."""
    if n_fitted < 3:
        return rng.standard_normal(size)
    return np.asarray(rng.standard_t(n_fitted - 1, size) * math.sqrt(1.0 + 1.0 / n_fitted))


@dataclass(frozen=True)
class LogNormal:
    """A log-normal prior: the mean and SD of log(x), and how many values they were fitted
    to (0: not fitted to a sample)."""

    mu: float
    sigma: float
    n: int = 0

    @classmethod
    def fit(cls, values: Sequence[float]) -> LogNormal:
        """Fitted to positive values (sample SD, n − 1)."""
        logs = np.log(np.asarray(values, dtype=np.float64))
        return cls(float(logs.mean()), float(logs.std(ddof=1)), len(logs))

    def draw(self, rng: np.random.Generator, n: int) -> FloatArray:
        """n draws."""
        return np.exp(self.mu + self.sigma * rng.standard_normal(n))

    def quantile(self, q: float) -> float:
        """The q quantile."""
        from scipy.stats import norm

        return float(np.exp(self.mu + self.sigma * norm.ppf(q)))


@dataclass(frozen=True)
class Normal:
    """A normal prior truncated to positive values, and how many values it was fitted to
    (0: not fitted to a sample)."""

    mean: float
    sd: float
    n: int = 0

    @classmethod
    def fit(cls, values: Sequence[float]) -> Normal:
        """Fitted to values (sample SD, n − 1)."""
        arr = np.asarray(values, dtype=np.float64)
        return cls(float(arr.mean()), float(arr.std(ddof=1)), len(arr))

    def draw(self, rng: np.random.Generator, n: int) -> FloatArray:
        """n draws, redrawn where not positive."""
        out = self.mean + self.sd * rng.standard_normal(n)
        while (bad := out <= 0).any():
            out[bad] = self.mean + self.sd * rng.standard_normal(int(bad.sum()))
        return out

    def quantile(self, q: float) -> float:
        """The q quantile (of the untruncated normal)."""
        from scipy.stats import norm

        return float(self.mean + self.sd * norm.ppf(q))


Prior = LogNormal | Normal


@dataclass(frozen=True)
class Priors:
    """Priors of the unknowns for one surface, and the slide-to-stop drag factor."""

    surface: str
    f_s: LogNormal
    h1_over_r: Normal
    h2_over_r: Normal
    omega0_rad_s: LogNormal
    theta0_rad: LogNormal
    t1_s: LogNormal
    drag_mean: float
    drag_sd: float
    tests: tuple[str, ...]

    @classmethod
    def from_tests(cls, tests: Sequence[PublishedTest], surface: str) -> Priors:
        """Priors from the printed Table 3 values of ``tests``.

        Raises:
            SpeedError: an unknown surface, or too few tests of it.
        """
        if surface not in SURFACES:
            raise SpeedError(f"unknown surface {surface!r}: give one of {', '.join(SURFACES)}")
        same = [t for t in tests if surface_of(t) == surface]
        if len(same) < 3:
            raise SpeedError(f"too few {surface} tests for a prior of f_s ({len(same)})")
        single = [t for t in tests if not t.two_part_sliding]
        drag = [-t.value("a_overall_g") for t in tests]
        return cls(
            surface=surface,
            f_s=LogNormal.fit([t.value("f_s") for t in same]),
            h1_over_r=Normal.fit([t.value("h1_ft") / t.value("r_ft") for t in single]),
            h2_over_r=Normal.fit([t.value("h2_ft") / t.value("r_ft") for t in tests]),
            omega0_rad_s=LogNormal.fit([deg_to_rad(t.value("omega0_deg_s")) for t in tests]),
            theta0_rad=LogNormal.fit([rolls_to_rad(t.value("theta0_rolls")) for t in tests]),
            t1_s=LogNormal.fit([t.value("t1_s") for t in tests]),
            drag_mean=float(np.mean(drag)), drag_sd=float(np.std(drag, ddof=1)),
            tests=tuple(t.test_id for t in tests),
        )


