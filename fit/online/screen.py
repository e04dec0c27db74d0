"""Input screening: every sample is judged before it may touch the estimator's state.

Per stream (roll rate, roll angle, position, GPS speed, clock ticks), in this order:

- a value that is NaN or infinite is skipped (``nonfinite``);
- a stamp not after the stream's last accepted one is skipped (``duplicate`` if equal, else
  ``out_of_order``), unless it is more than `Tuning.max_gap_s` before it and
  `Tuning.resync_samples` consecutive such stamps of the stream come in order, each within
  the gap of the one before: then the source has started over (a bag played again, a
  clock reset), and `Screen.started_over` tells the estimator to (``restart``; the stamps
  that showed it count as ``time_jump``);
- a stamp more than `Tuning.max_gap_s` ahead of the estimator's clock is skipped
  (``time_jump``), unless `Tuning.resync_samples` consecutive such stamps of the stream come
  in order, each within the gap of the one before: then the clock has really moved on;
- a value that no vehicle can have is skipped (``impossible``: beyond the bounds
  `fit.online.config.MAX_SPEED_M_S` sets; never taken, however many come);
- roll rates at the sensor's range limit are skipped as values (``clipped``; the estimator
  takes each as a bound: the true roll rate was at least that far out), and so are runs of
  identical values longer than `Tuning.stuck_s` (``stuck``: a dead sensor);
- a value farther from the estimator's predictive distribution than `Tuning.gate_sd` SDs
  plus the stream's jump allowance is skipped (``outlier``), unless consecutive rejected
  values are as far off as each other, within that allowance: `Tuning.resync_samples` of
  them, or at least two over longer than `Tuning.fast_tau_s` (a sparse stream: positions,
  quarter-roll steps), and not all one value (a value repeated, a stale or stuck source, is
  one reading however often it comes). Then the state is what is off (``resync``), and the
  run's earlier values come back with the one that took them (`Admission.run`): a roll rate
  is integrated, so a run refused and then taken would otherwise lose the roll it measured.

Skipped samples move neither the state nor the clock (but for clipped and stuck roll rates,
whose stamps are good; clipped ones the estimator also weighs as bounds); each is counted in
`Counters`, which the node publishes on /diagnostics.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

STREAMS = ("roll_rate", "roll_angle", "position", "gps_speed", "tick")


@dataclass
class Counters:
    """How many samples were skipped, and why."""

    nonfinite: int = 0
    impossible: int = 0
    """Values beyond what a vehicle can do (`fit.online.config.MAX_SPEED_M_S`)."""
    out_of_order: int = 0
    duplicate: int = 0
    time_jump: int = 0
    outlier: int = 0
    clipped: int = 0
    stuck: int = 0
    gps_no_fix: int = 0
    resync: int = 0
    """Runs of rejected samples taken as data after all (time or value)."""
    restart: int = 0
    """Times a stream's stamps went back and stayed back: the source started over."""

    def skipped(self) -> dict[str, int]:
        """The skipped samples by reason (field name): every count but `resync` and
        `restart`, which count events, not samples."""
        return {name: getattr(self, name) for name in SKIP_REASONS}

    def total(self) -> int:
        """Every skipped sample."""
        return sum(self.skipped().values())


SKIP_REASONS = ("nonfinite", "impossible", "out_of_order", "duplicate", "time_jump",
                "outlier", "clipped", "stuck", "gps_no_fix")
"""The `Counters` fields that count skipped samples, in their order."""


@dataclass
class _Stream:
    last_t: float = -math.inf
    ahead: list[float] = field(default_factory=list)
    behind: list[float] = field(default_factory=list)
    rejected: deque[tuple[float, float, float]] = field(default_factory=deque)
    """The values rejected in a row: (stamp s, value, distance from its centre)."""


@dataclass(frozen=True)
class Admission:
    """A value `Screen.admit_value` let in."""

    run: tuple[tuple[float, float], ...] = ()
    """Where it took a run of rejected values (a resync), the run's earlier values (stamp
    s, value), in order; else empty. They stay counted as outliers: they were refused when
    they came."""


ADMITTED = Admission()
"""A value let in as it came (no run before it)."""


class Screen:
    """The gates of one estimator (see the module docstring).

    Args:
        max_gap_s, resync_samples, stuck_s: as in `fit.online.config.Tuning`.
        resync_s: how long rejected values of a sparse stream must agree to be taken
            (`Tuning.fast_tau_s`), s.
        clip_rad_s: the roll-rate sensor's range limit, or None.
    """

    def __init__(self, max_gap_s: float, resync_samples: int, resync_s: float, stuck_s: float,
                 clip_rad_s: float | None) -> None:
        self.counters = Counters()
        self._gap = max_gap_s
        self._resync = resync_samples
        self._resync_s = resync_s
        self._stuck_s = stuck_s
        self._clip = clip_rad_s
        self.forget()

    def forget(self) -> None:
        """Forget the clock and every stream's last stamps and values (not the counters):
        at construction, and once the source has started over."""
        self.clock_s = -math.inf
        self._streams = {name: _Stream() for name in STREAMS}
        self._run_value = math.nan
        self._run_start = -math.inf
        self.started_over = False
        """Set when a stream's stamps went back and stayed back (the module docstring):
        what came before is another run."""

    @staticmethod
    def _run_of(times: list[float], t_s: float, gap_s: float) -> None:
        """Add ``t_s`` to a run of stamps in order, each within ``gap_s`` of the one before
        (a stamp that is not starts the run anew)."""
        if times and not (times[-1] < t_s <= times[-1] + gap_s):
            times.clear()
        times.append(t_s)

    def check_time(self, stream: str, t_s: float, value: float = 0.0) -> bool:
        """Whether a sample's stamp and value may be used: finite, in order, not a time jump.
        Counts the reason where not. Only `commit` moves the clock."""
        s = self._streams[stream]
        if not (math.isfinite(t_s) and math.isfinite(value)):
            self.counters.nonfinite += 1
            return False
        if t_s <= s.last_t:
            if t_s < s.last_t - self._gap:
                self._run_of(s.behind, t_s, self._gap)
                if len(s.behind) >= self._resync:
                    self.counters.restart += 1
                    self.started_over = True
                    return True
                self.counters.time_jump += 1
            elif t_s == s.last_t:
                self.counters.duplicate += 1
            else:
                self.counters.out_of_order += 1
            return False
        s.behind.clear()
        if self.clock_s > -math.inf and t_s > self.clock_s + self._gap:
            self._run_of(s.ahead, t_s, self._gap)
            if len(s.ahead) < self._resync:
                self.counters.time_jump += 1
                return False
            self.counters.resync += 1
        return True

    def possible(self, value: float, bound: float, low: float | None = None) -> bool:
        """Whether ``value`` is within ± ``bound`` (from ``low`` where given): what a vehicle
        can do; counts it as impossible where not. Such a value joins no run of rejected
        values: it is never taken."""
        if (-bound if low is None else low) <= value <= bound:
            return True
        self.counters.impossible += 1
        return False

    def commit(self, stream: str, t_s: float) -> None:
        """A sample of ``stream`` at ``t_s`` was used: the stream and the clock move on."""
        s = self._streams[stream]
        s.ahead.clear()
        s.last_t = t_s
        self.clock_s = max(self.clock_s, t_s)

    def roll_rate_clipped(self, rate_rad_s: float, flagged: bool = False) -> bool:
        """Whether a roll rate is at the sensor's range limit (counted): flagged so by its
        source, or at the limit it was given. Its true value is at least as far out."""
        if flagged or (self._clip is not None and abs(rate_rad_s) >= self._clip * (1 - 1e-9)):
            self.counters.clipped += 1
            return True
        return False

    def roll_rate_stuck(self, t_s: float, rate_rad_s: float) -> bool:
        """Whether a roll rate is part of a stuck run (counted)."""
        if rate_rad_s != self._run_value:
            self._run_value, self._run_start = rate_rad_s, t_s
            return False
        if t_s - self._run_start > self._stuck_s:
            self.counters.stuck += 1
            return True
        return False

    def admit_value(self, stream: str, value: float, centre: float, allowance: float,
                    t_s: float) -> Admission | None:
        """Whether a value (at ``t_s``) is within ``allowance`` of ``centre`` (the predictive
        distribution's centre; the allowance is its gate), or the last of consecutive
        rejected values whose distances from their centres agree within ``allowance``,
        `Tuning.resync_samples` of them or, for a sparse stream, at least two over longer
        than the discrepancy's correlation time (`Tuning.fast_tau_s`: not one transient),
        and not all the same value. The state, not the stream, is then taken to be off (a
        wrong sample let in before, every later one refused). Returns the `Admission`, or
        None where refused (counted as an outlier)."""
        s = self._streams[stream]
        if abs(value - centre) <= allowance:
            if s.rejected:
                s.rejected.clear()
            return ADMITTED
        s.rejected.append((t_s, value, value - centre))
        while len(s.rejected) > self._resync:
            s.rejected.popleft()
        off = [d for _, _, d in s.rejected]
        lasting = len(off) == self._resync or (
            len(off) >= 2 and s.rejected[-1][0] - s.rejected[0][0] > self._resync_s)
        varied = len({v for _, v, _ in s.rejected}) > 1  # one value repeated is one reading
        if lasting and varied and max(off) - min(off) <= allowance:
            run = tuple((t, v) for t, v, _ in list(s.rejected)[:-1])
            s.rejected.clear()
            self.counters.resync += 1
            return Admission(run)
        self.counters.outlier += 1
        return None
