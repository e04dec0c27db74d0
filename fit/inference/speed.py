"""Trip speed from scene evidence: the rest distance, the number of rolls, the vehicle, the
surface (and optionally more), with an interval, under the pseudo-cylindrical model.

Method: importance sampling, vectorised. Draws of every unknown come from priors taken from
the Table 3 population (`Priors.from_tests`); the trip speed is drawn from a wide uniform
prior; the model gives each draw's rest distance and total roll angle, and each draw is
weighted by the likelihood of the evidence (Gaussian measurement errors, `Evidence`). The
posterior of v0 is the weighted sample. Why importance sampling and not MCMC: one vectorised
model evaluation of 10⁵ draws takes about 50 ms, so the whole posterior costs less than a
second, needs no tuning or convergence checks, and its effective sample size says at once
when the evidence is outside what the priors can produce.

Priors (documented in docs/speed.md), from the tests given (all 12, or 11 for leave-one-out):
- f_s: log-normal fitted to the tests of the same surface (the surface slid on first:
  pavement O5, O6, S0, S1, S2, AN; dirt T6, S3, S4, A1, A2, A8), because f_s depends on the
  surface (the paper's Figure 6);
- h1/r, h2/r: normal, truncated to > 0, fitted to all tests (S0 left out of h1/r: its two
  values describe a split sliding phase); the paper found them surface-independent;
- ω0, θ0, t1: log-normal, fitted to all tests; independent of each other and of v0.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from fit.errors import SpeedError
from fit.model import RolloverParams, history, solve, take
from fit.model.paper import published_tests
from fit.model.priors import Priors, surface_of
from fit.model.units import (
    G_STANDARD_M_S2,
    deg_to_rad,
    ft_to_m,
    mph_to_m_s,
    rolls_to_rad,
)

FloatArray = npt.NDArray[np.float64]
V0_PRIOR_M_S = (3.0, 45.0)
"""Uniform prior of the trip speed, m/s (7-100 mph)."""
MIN_ESS = 50.0
"""Fewer effective draws than this: the evidence is outside what the priors produce."""


@dataclass(frozen=True)
class Evidence:
    """What the scene gives (SI), with measurement SDs. None: not known.

    Defaults of the SDs: rest distance 2 % (at least 0.5 m), number of rolls an eighth of a roll
    (final rest orientation and damage read to about a quarter roll), rollover time 0.2 s,
    roll rate 10 %, trip roll angle 5°, first contact 0.05 s.
    """

    distance_m: float
    thetaf_rad: float | None = None
    r_m: float = 1.1
    k_m: float = 0.68
    tf_s: float | None = None
    roll_rate: tuple[float, float] | None = None
    """(roll rate rad/s, at time s from roll initiation)."""
    theta0_rad: float | None = None
    t1_s: float | None = None
    distance_sd_rel: float = 0.02
    distance_sd_min_m: float = 0.5
    thetaf_sd_rad: float = rolls_to_rad(0.125)
    tf_sd_s: float = 0.2
    roll_rate_sd_rel: float = 0.10
    theta0_sd_rad: float = deg_to_rad(5.0)
    t1_sd_s: float = 0.05

    def check(self) -> None:
        """Raises SpeedError for evidence that cannot be right."""
        if not (np.isfinite(self.distance_m) and self.distance_m > 0):
            raise SpeedError(f"the rest distance must be > 0, got {self.distance_m} m")
        if self.thetaf_rad is not None and not self.thetaf_rad > 0:
            raise SpeedError(f"the number of rolls must be > 0, got "
                             f"{self.thetaf_rad / (2 * np.pi):g}")
        if not (self.r_m > 0 and self.k_m > 0):
            raise SpeedError(f"vehicle r and k must be > 0, got r = {self.r_m} m, "
                             f"k = {self.k_m} m")
        if self.tf_s is not None and not self.tf_s > 0:
            raise SpeedError(f"the rollover time must be > 0, got {self.tf_s} s")
        if self.t1_s is not None and not self.t1_s >= 0:
            raise SpeedError(f"the first-contact time must be ≥ 0, got {self.t1_s} s")


@dataclass(frozen=True)
class SpeedEstimate:
    """The posterior of the trip speed, and the slide-to-stop answer (m/s)."""

    median_m_s: float
    interval_m_s: tuple[float, float]
    draws: int
    effective_draws: float
    slide_to_stop_median_m_s: float
    slide_to_stop_interval_m_s: tuple[float, float]
    sensitivity: dict[str, tuple[float, float]] = field(default_factory=dict)
    """Unknown → posterior median of v0 with it in its lowest / highest prior tenth."""


def _weighted_quantiles(x: FloatArray, w: FloatArray, qs: Sequence[float]) -> list[float]:
    order = np.argsort(x)
    cdf = np.cumsum(w[order])
    cdf /= cdf[-1]
    return [float(np.interp(q, cdf, x[order])) for q in qs]


def _effective_draws(w: FloatArray) -> float:
    """Kish's effective sample size of importance weights: (Σw)²/Σw²."""
    return float(w.sum() ** 2 / np.sum(w**2))


def estimate(evidence: Evidence, priors: Priors, draws: int = 400_000, seed: int = 0,
             g_m_s2: float = G_STANDARD_M_S2) -> SpeedEstimate:
    """The posterior of v0 given the evidence, by importance sampling.

    Raises:
        SpeedError: invalid evidence, or evidence no prior draw reproduces.
    """
    evidence.check()
    rng = np.random.default_rng(seed)
    n = draws
    r, k = evidence.r_m, evidence.k_m
    unknowns = {
        "f_s": priors.f_s.draw(rng, n),
        "h1/r": priors.h1_over_r.draw(rng, n),
        "h2/r": priors.h2_over_r.draw(rng, n),
        "ω0": priors.omega0_rad_s.draw(rng, n),
        "θ0": priors.theta0_rad.draw(rng, n),
        "t1": priors.t1_s.draw(rng, n),
    }
    v0 = rng.uniform(*V0_PRIOR_M_S, n)
    params = RolloverParams(r_m=np.full(n, r), k_m=np.full(n, k), v0_m_s=v0,
                            omega0_rad_s=unknowns["ω0"], theta0_rad=unknowns["θ0"],
                            t1_s=unknowns["t1"],
                            f_s=unknowns["f_s"], h1_m=unknowns["h1/r"] * r,
                            h2_m=unknowns["h2/r"] * r, g_m_s2=g_m_s2)
    sol = solve(params, invalid="mask")
    ok = sol.valid
    log_w = np.full(n, -np.inf)
    sd_d = max(evidence.distance_sd_min_m, evidence.distance_sd_rel * evidence.distance_m)
    terms = [((sol.df_m - evidence.distance_m) / sd_d) ** 2]
    if evidence.thetaf_rad is not None:
        terms.append(((sol.thetaf_rad - evidence.thetaf_rad) / evidence.thetaf_sd_rad) ** 2)
    if evidence.tf_s is not None:
        terms.append(((sol.tf_s - evidence.tf_s) / evidence.tf_sd_s) ** 2)
    if evidence.theta0_rad is not None:
        terms.append(((unknowns["θ0"] - evidence.theta0_rad) / evidence.theta0_sd_rad) ** 2)
    if evidence.t1_s is not None:
        terms.append(((unknowns["t1"] - evidence.t1_s) / evidence.t1_sd_s) ** 2)
    if evidence.roll_rate is not None:
        rate, at = evidence.roll_rate
        valid_idx = np.flatnonzero(ok)
        pred = np.full(n, np.nan)
        if valid_idx.size:
            sub = solve(take(params, valid_idx))
            pred[valid_idx] = history(sub, np.full((valid_idx.size, 1), at)).omega_rad_s[:, 0]
        terms.append(((pred - rate) / (evidence.roll_rate_sd_rel * abs(rate))) ** 2)
    with np.errstate(invalid="ignore"):
        log_w[ok] = -0.5 * np.sum([t[ok] for t in terms], axis=0)
    if not np.isfinite(log_w).any():
        raise SpeedError("no draw of the priors is inside the model for this vehicle")
    w = np.exp(log_w - np.max(log_w))
    ess = _effective_draws(w)
    if ess < MIN_ESS:
        raise SpeedError(
            f"the evidence is outside what the Table 3 population can do: of {n} prior draws "
            f"only {ess:.0f} effective ones reproduce a rest distance of "
            f"{evidence.distance_m:.1f} m"
            + (f" with {evidence.thetaf_rad / (2 * np.pi):.2f} rolls"
               if evidence.thetaf_rad is not None else "")
            + " (check the distance, the rolls and the vehicle)")
    lo, med, hi = _weighted_quantiles(v0, w, (0.05, 0.5, 0.95))
    sensitivity = {}
    for name, values in unknowns.items():
        low_tenth = values <= np.quantile(values, 0.1)
        high_tenth = values >= np.quantile(values, 0.9)
        meds = []
        for sel in (low_tenth, high_tenth):
            if w[sel].sum() > 0 and _effective_draws(w[sel]) > 10:
                meds.append(_weighted_quantiles(v0[sel], w[sel], (0.5,))[0])
            else:
                meds.append(float("nan"))
        sensitivity[name] = (meds[0], meds[1])
    drag = priors.drag_mean + priors.drag_sd * rng.standard_normal(n)
    drag = drag[drag > 0]
    sts = np.sqrt(2.0 * drag * g_m_s2 * evidence.distance_m)
    s_lo, s_med, s_hi = (float(x) for x in np.quantile(sts, (0.05, 0.5, 0.95)))
    return SpeedEstimate(median_m_s=med, interval_m_s=(lo, hi), draws=n, effective_draws=ess,
                         slide_to_stop_median_m_s=s_med, slide_to_stop_interval_m_s=(s_lo, s_hi),
                         sensitivity=sensitivity)


@dataclass(frozen=True)
class Validation:
    """Leave-one-out estimate of one Table 3 test."""

    test_id: str
    surface: str
    v0_true_m_s: float
    estimate: SpeedEstimate

    @property
    def covered(self) -> bool:
        """The 90 % interval contains the table's v0."""
        lo, hi = self.estimate.interval_m_s
        return lo <= self.v0_true_m_s <= hi


def validate(draws: int = 400_000, seed: int = 0,
             done: Callable[[str], object] | None = None) -> list[Validation]:
    """Leave-one-out over the 12 tests: priors from the other 11; evidence its printed df, θf,
    vehicle (r, k) and surface. ``done(test_id)`` is called as each test is estimated."""
    tests = published_tests()
    out = []
    for i, test in enumerate(tests):
        others = [t for t in tests if t is not test]
        priors = Priors.from_tests(others, surface_of(test))
        evidence = Evidence(distance_m=ft_to_m(test.value("df_ft")),
                            thetaf_rad=rolls_to_rad(test.value("thetaf_rolls")),
                            r_m=ft_to_m(test.value("r_ft")), k_m=ft_to_m(test.value("k_ft")))
        est = estimate(evidence, priors, draws=draws, seed=seed + i)
        out.append(Validation(test.test_id, surface_of(test),
                              mph_to_m_s(test.value("v0_mph")), est))
        if done is not None:
            done(test.test_id)
    return out
