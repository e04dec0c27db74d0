"""The streaming estimator: live phase and rest predictions of a rollover in progress.

Sequential importance sampling over the pseudo-cylindrical model's unknowns, each particle a
whole motion in closed form, weighted by every sample through a correlated model-discrepancy
filter; predictions anchored on the measured state; phases as probabilities. The parts:

- `fit.online.config`: what it is told (`OnlineConfig`) and every tuned number (`Tuning`);
- `fit.online.screen`: the gates every sample passes (`Counters` of what was skipped);
- `fit.online.particles`, `fit.online.trajectory`: the state and the sampler;
- `fit.online.discrepancy`: the noise model and likelihood;
- `fit.online.filtering`: the particles and the discrepancy filter moved through time and
  weighted by each sample;
- `fit.online.predict`, `fit.online.phase`: predictions, phase probabilities, the label;
- `fit.online.angles`: what roll angles say besides their values (quarter-roll steps, the
  interval to the next step, stillness);
- `fit.online.trip`: what the trip needs, before roll initiation;
- `fit.online.estimator`: `OnlineEstimator`, samples in, `Estimate` (`fit.online.estimate`) out;
- `fit.online.score`: a run scored against a test's truth (for evaluations).

A test record is replayed through it by `ingest.replay.run_record` (records are `ingest`'s).

docs/online.md describes the algorithm, its parameters and its validation.
"""

from fit.errors import OnlineError
from fit.online.config import (
    ASSUMED_V0_M_S,
    ROLLING_SHAPES,
    UPDATE_S,
    OnlineConfig,
    Tuning,
    rolling_shape,
)
from fit.online.estimate import Estimate
from fit.online.estimator import OnlineEstimator
from fit.online.screen import Counters

__all__ = ["ASSUMED_V0_M_S", "ROLLING_SHAPES", "UPDATE_S", "Counters", "Estimate",
           "OnlineConfig", "OnlineError", "OnlineEstimator", "Tuning", "rolling_shape"]
