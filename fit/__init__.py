"""The pseudo-cylindrical rollover model (Funk et al., SAE 2012-01-0605): pure numpy, SI units.

Packages, by role:
- `fit.model`: the model: parameters, closed-form solution, time histories, vehicle, units,
  the paper's published numbers, priors.
- `fit.inference`: the constrained fitter, its uncertainty, the trip speed from scene evidence.
- `fit.online`: the streaming estimator (phase and rest predictions while a test runs).
- `fit.table3`: the paper's Table 3 recomputed from its numbers and reproduced by fitting.
- `fit.present`: text and JSON reports, figures, and writing output files whole.
- `fit.errors`: the project's error classes.

Layers: nothing here reads instrument files or records (that is `ingest`) or touches ROS.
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
from fit.model.vehicle import Vehicle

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
