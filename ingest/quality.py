"""Sample-quality checks shared by every reader: clipping, stuck sensor, garbage, gaps.

Each check returns a boolean mask over the samples; `assess` combines them into
`SampleFlag` bits and a list of findings in words.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fit.model.units import deg_to_rad
from ingest.record import FlagArray, SampleFlag

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class QualityOptions:
    """Thresholds of the quality checks.

    Attributes:
        stuck_s: a run of identical values at least this long is a stuck sensor, s. Real
            sensors' noise changes the last bit far more often.
        stuck_min_samples: ... and at least this many samples.
        gap_factor: a time step over this many median steps is a dropout.
        max_roll_accel_rad_s2: a roll-rate change between two samples faster than this is
            garbage (default 10⁵ deg/s², far above any measured rollover impact).
    """

    stuck_s: float = 0.05
    stuck_min_samples: int = 10
    gap_factor: float = 1.5
    max_roll_accel_rad_s2: float = deg_to_rad(1.0e5)


def runs_of_equal(values: npt.NDArray[np.int64] | npt.NDArray[np.float64], min_len: int
                  ) -> BoolArray:
    """Samples in runs of at least ``min_len`` identical consecutive values."""
    n = values.size
    out = np.zeros(n, dtype=bool)
    if n == 0:
        return out
    starts = np.flatnonzero(np.concatenate([[True], values[1:] != values[:-1]]))
    ends = np.concatenate([starts[1:], [n]])
    for a, b in zip(starts[ends - starts >= min_len], ends[ends - starts >= min_len],
                    strict=True):
        out[a:b] = True
    return out


def time_gaps(t_s: npt.NDArray[np.float64], gap_factor: float) -> BoolArray:
    """Samples preceded by a time step over ``gap_factor`` median steps."""
    out = np.zeros(t_s.size, dtype=bool)
    if t_s.size < 3:
        return out
    dt = np.diff(t_s)
    out[1:] = dt > gap_factor * np.median(dt)
    return out


def implausible_jumps(t_s: npt.NDArray[np.float64], values: npt.NDArray[np.float64],
                      max_rate: float) -> BoolArray:
    """Samples reached from the previous one faster than ``max_rate`` (value units per s)."""
    out = np.zeros(values.size, dtype=bool)
    if values.size < 2:
        return out
    out[1:] = np.abs(np.diff(values)) > max_rate * np.diff(t_s)
    return out


def describe(name: str, t_s: npt.NDArray[np.float64], flags: FlagArray) -> list[str]:
    """Findings in words: for each flag, how many samples and over which time range."""
    out = []
    for flag in SampleFlag:
        marked = (flags & flag) != 0
        if marked.any():
            idx = np.flatnonzero(marked)
            out.append(f"{name}: {idx.size} sample(s) {str(flag.name).lower()} between "
                       f"t = {t_s[idx[0]]:.3f} s and {t_s[idx[-1]]:.3f} s")
    return out


def assess(t_s: npt.NDArray[np.float64], values: npt.NDArray[np.float64], *,
           raw: npt.NDArray[np.int64] | None = None, clipped: BoolArray | None = None,
           status_bad: BoolArray | None = None, is_rate: bool = False,
           options: QualityOptions = QualityOptions()) -> FlagArray:
    """`SampleFlag` bits for one channel.

    Args:
        t_s, values: the samples (SI).
        raw: the raw integers (for the stuck check; ``values`` otherwise).
        clipped: samples at the signal's range limit (from the decoder).
        status_bad: samples whose sensor status reports a fault.
        is_rate: a roll rate: also check for implausible jumps.
    """
    flags = np.zeros(values.size, dtype=np.uint8)

    def add(mask: BoolArray | None, flag: SampleFlag) -> None:
        if mask is not None:
            flags[mask] |= np.uint8(flag)

    add(~np.isfinite(values), SampleFlag.NONFINITE)
    add(clipped, SampleFlag.CLIPPED)
    add(status_bad, SampleFlag.FAULT)
    rate = 1.0 / float(np.median(np.diff(t_s))) if t_s.size > 2 else 0.0
    min_len = max(options.stuck_min_samples, round(options.stuck_s * rate))
    stuck = runs_of_equal(raw if raw is not None else values, min_len)
    add(stuck & ~clipped if clipped is not None else stuck, SampleFlag.STUCK)
    add(time_gaps(t_s, options.gap_factor), SampleFlag.DROPOUT)
    if is_rate:
        add(implausible_jumps(t_s, values, options.max_roll_accel_rad_s2), SampleFlag.IMPLAUSIBLE)
    return flags
