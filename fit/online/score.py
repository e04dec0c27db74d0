"""How a run of the estimator did against the truth of a test (for evaluations and tests;
nothing estimating reads this). Pure numpy; times in s from roll initiation."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.model import Phase
from fit.online.estimate import Estimate

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Score:
    """One run against the truth.

    Attributes:
        worst_half_df, worst_half_thetaf: the largest relative error of df, θf from half the
            true rest time on.
        band1_df, band1_thetaf, band2_df, band2_thetaf: the fraction of estimates after roll
            initiation whose 1-σ (2-σ) band holds the final value.
        rest_thetaf_rad: the largest |θf − measured total| of the estimates from the true rest
            on (NaN if none).
        rest_declared_s: when rest was first declared, less the true rest (None: never).
        below_measured: estimates whose θf is more than 2 SDs (of θf and of the measured
            angle together) below the roll angle measured by then.
        phase_right: the fraction of estimates more than 50 ms from a true phase change whose
            phase is right (NaN without the true phase times).
        phase_wrong: of those, the wrong ones by (true phase, published phase): the fraction
            of all of them, largest first (empty without the true phase times).
        rolling_declared_s: when rolling was first declared, less the true peak (None: never).
        then_df, then_thetaf: the relative errors of df, θf at that moment (NaN: never).
        z2_df, z2_thetaf: the mean squared standardised error, ((estimate − final) / SD)²,
            of the estimates from roll initiation to the true rest (the predictions; NaN if
            none): 1 where the bands are as wide as the errors are, on average.
    """

    worst_half_df: float
    worst_half_thetaf: float
    band1_df: float
    band1_thetaf: float
    band2_df: float
    band2_thetaf: float
    rest_thetaf_rad: float
    rest_declared_s: float | None
    below_measured: int
    phase_right: float
    phase_wrong: tuple[tuple[Phase, Phase, float], ...]
    rolling_declared_s: float | None
    then_df: float
    then_thetaf: float
    z2_df: float
    z2_thetaf: float

    @property
    def worst_half(self) -> float:
        """The larger of the two worst errors from half-time."""
        return max(self.worst_half_df, self.worst_half_thetaf)


def score(estimates: Sequence[Estimate], trip_s: float, df_m: float, thetaf_rad: float,
          rest_s: float, angle_at: Callable[[FloatArray], FloatArray],
          phase_times: tuple[float, float, float] | None = None,
          peak_s: float | None = None, angle_sd_rad: float = 0.0) -> Score:
    """Score ``estimates`` (times on the input clock; roll initiation at ``trip_s``) against
    the final ``df_m``, ``thetaf_rad``, the true ``rest_s`` (from roll initiation), the
    measured roll angle ``angle_at(t)`` (t from roll initiation) with its error
    ``angle_sd_rad`` (rad: a roll angle's reading error; 0 for an integrated roll rate), and
    where known the true first contact, end of sliding and rest (``phase_times``) and peak."""
    post = [e for e in estimates if e.t_s >= trip_s and np.isfinite(e.df_m)]
    t = np.array([e.t_s - trip_s for e in post])
    df = np.array([e.df_m for e in post])
    thf = np.array([e.thetaf_rad for e in post])
    df_sd = np.array([e.df_sd_m for e in post])
    thf_sd = np.array([e.thetaf_sd_rad for e in post])
    phase = np.array([int(e.phase) for e in post])
    half = t >= 0.5 * rest_s
    err_d = np.abs(df / df_m - 1)
    err_t = np.abs(thf / thetaf_rad - 1)
    rest = phase == Phase.REST
    still = t >= rest_s
    ahead = ~still
    first_rest = t[rest][0] - rest_s if rest.any() else None
    below = int(np.count_nonzero(thf + 2 * np.hypot(thf_sd, angle_sd_rad) < angle_at(t) - 1e-9))
    right = float("nan")
    wrong: list[tuple[Phase, Phase, float]] = []
    declared: float | None = None
    then = (float("nan"), float("nan"))
    if phase_times is not None:
        all_t = np.array([e.t_s - trip_s for e in estimates])
        all_phase = np.array([int(e.phase) for e in estimates])
        t1, t2, tf = phase_times
        truth = np.select([all_t < 0, all_t < t1, all_t < t2, all_t < tf], [0, 1, 2, 3], 4)
        far = np.min(np.abs(all_t[:, None] - np.array([0, t1, t2, tf])[None, :]), axis=1) > 0.05
        right = float(np.mean(all_phase[far] == truth[far]))
        miss = far & (all_phase != truth)
        pairs, counts = np.unique(np.stack([truth[miss], all_phase[miss]]), axis=1,
                                  return_counts=True)
        scored = int(far.sum())
        wrong = sorted(((Phase(int(a)), Phase(int(b)), float(n / scored))
                        for (a, b), n in zip(pairs.T, counts, strict=True)),
                       key=lambda cell: -cell[2])
    rolling = np.flatnonzero(phase >= Phase.ROLLING)
    if rolling.size and peak_s is not None:
        i = int(rolling[0])
        declared = float(t[i] - peak_s)
        then = (float(err_d[i]), float(err_t[i]))
    return Score(
        worst_half_df=float(err_d[half].max()) if half.any() else float("nan"),
        worst_half_thetaf=float(err_t[half].max()) if half.any() else float("nan"),
        band1_df=float(np.mean(np.abs(df - df_m) <= df_sd)),
        band1_thetaf=float(np.mean(np.abs(thf - thetaf_rad) <= thf_sd)),
        band2_df=float(np.mean(np.abs(df - df_m) <= 2 * df_sd)),
        band2_thetaf=float(np.mean(np.abs(thf - thetaf_rad) <= 2 * thf_sd)),
        rest_thetaf_rad=float(np.abs(thf[still] - thetaf_rad).max()) if still.any()
        else float("nan"),
        rest_declared_s=None if first_rest is None else float(first_rest),
        below_measured=below, phase_right=right, phase_wrong=tuple(wrong),
        rolling_declared_s=declared,
        then_df=then[0], then_thetaf=then[1],
        z2_df=_mean_z2(df[ahead], df_m, df_sd[ahead]),
        z2_thetaf=_mean_z2(thf[ahead], thetaf_rad, thf_sd[ahead]))


def _mean_z2(estimates: FloatArray, final: float, sd: FloatArray) -> float:
    """The mean of ((estimate − final) / SD)² (NaN where there are no estimates)."""
    return float(np.mean(((estimates - final) / sd) ** 2)) if estimates.size else float("nan")
