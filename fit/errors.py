"""The project's error classes.

`RolloverError` is the one base class of every error the project raises on purpose; each package
derives its own from it, so a caller can catch everything the project reports with one
``except RolloverError``. The `fit` package's tree is all here:

- `ModelError` (and a subclass per condition the model's parameters break, `Condition`);
- `FitError`: data that cannot be fitted;
- `SpeedError`: evidence that gives no trip speed;
- `OnlineError`: an estimator configured with values it cannot use.

`ingest.errors` holds the ingest package's tree.
"""

from __future__ import annotations

from enum import IntEnum


class RolloverError(Exception):
    """Base class of every error the rollover project raises on purpose."""


class Condition(IntEnum):
    """Why a parameter set is outside the model (0 = it is inside).

    The codes are what `fit.model.solve(..., invalid="mask")` stores per parameter set in
    ``Solution.failure``; the exception classes below carry the same code as ``condition``.
    """

    OK = 0
    INVALID_PARAMETER = 1
    NO_SLIDING = 2
    SLIDING_NEVER_ENDS = 3
    NEVER_STOPS_ROLLING = 4
    INSUFFICIENT_FRICTION = 5
    STOPS_WHILE_SLIDING = 6


class ModelError(RolloverError, ValueError):
    """A parameter set for which the pseudo-cylindrical model does not apply.

    Attributes:
        condition: which condition failed.
        index: the index of the first failing parameter set (``()`` for a single set).
        count: how many parameter sets fail this condition.
    """

    condition = Condition.INVALID_PARAMETER

    def __init__(self, message: str, *, index: tuple[int, ...] = (), count: int = 1) -> None:
        super().__init__(message)
        self.index = index
        self.count = count


class InvalidParameterError(ModelError):
    """A parameter is not finite or outside its domain (r, k, v0, f_s <= 0; t1 < 0; ...)."""

    condition = Condition.INVALID_PARAMETER


class NoSlidingPhaseError(ModelError):
    """``v0 <= ω0·r``: no relative sliding at first contact; the sliding phase has no length."""

    condition = Condition.NO_SLIDING


class SlidingNeverEndsError(ModelError):
    """``α1·r + f_s·g <= 0`` in the last sliding segment: the perimeter never catches the CG."""

    condition = Condition.SLIDING_NEVER_ENDS


class NeverStopsRollingError(ModelError):
    """``h2 <= 0``: the rolling phase never decelerates, the vehicle never comes to rest."""

    condition = Condition.NEVER_STOPS_ROLLING


class InsufficientFrictionError(ModelError):
    """``f2 > f_s``: rolling without sliding needs more friction than is available."""

    condition = Condition.INSUFFICIENT_FRICTION


class StopsWhileSlidingError(ModelError):
    """``ω2 <= 0``: the roll rate is zero or reversed when sliding ends.

    Not in the paper's list: with a strongly negative α1 the roll stops while the vehicle
    still slides, and the rolling phase (``v2 = ω2·r > 0``) cannot start. (Inside a split
    sliding phase ω may dip below zero and recover: S0's printed parameters do.)
    """

    condition = Condition.STOPS_WHILE_SLIDING


ERROR_FOR_CONDITION: dict[Condition, type[ModelError]] = {
    Condition.INVALID_PARAMETER: InvalidParameterError,
    Condition.NO_SLIDING: NoSlidingPhaseError,
    Condition.SLIDING_NEVER_ENDS: SlidingNeverEndsError,
    Condition.NEVER_STOPS_ROLLING: NeverStopsRollingError,
    Condition.INSUFFICIENT_FRICTION: InsufficientFrictionError,
    Condition.STOPS_WHILE_SLIDING: StopsWhileSlidingError,
}


class FitError(RolloverError):
    """The data cannot be fitted: what is missing, or why no parameter set fits."""


class SpeedError(RolloverError):
    """Evidence that gives no trip speed: invalid, or impossible under the priors."""


class OnlineError(RolloverError):
    """The streaming estimator was configured with values it cannot use."""
