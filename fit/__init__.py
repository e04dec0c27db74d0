"""The pseudo-cylindrical rollover model (Funk et al., SAE 2012-01-0605): pure numpy, SI units.

Modules:
- `fit.model`: parameters, closed-form solution and time histories (vectorised).
- `fit.vehicle`: vehicle geometry (r, k).
- `fit.units`: unit conversions and the two values of g.
- `fit.errors`: the project's error classes.
- `fit.paper`: the paper's published Table 2/3 numbers (a packaged copy).
- `fit.table3`: reproducing Table 3's derived rows from the paper's inputs and parameters.
"""

from fit.errors import (
    Condition,
    InsufficientFrictionError,
    InvalidParameterError,
    ModelError,
    NeverStopsRollingError,
    NoSlidingPhaseError,
    RolloverError,
    SlidingNeverEndsError,
    StopsWhileSlidingError,
)
from fit.model import History, Phase, RolloverParams, Solution, history, solve
from fit.vehicle import Vehicle

__all__ = [
    "Condition",
    "History",
    "InsufficientFrictionError",
    "InvalidParameterError",
    "ModelError",
    "NeverStopsRollingError",
    "NoSlidingPhaseError",
    "Phase",
    "RolloverError",
    "RolloverParams",
    "SlidingNeverEndsError",
    "Solution",
    "StopsWhileSlidingError",
    "Vehicle",
    "history",
    "solve",
]
