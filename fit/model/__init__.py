"""The pseudo-cylindrical rollover model (Funk et al., SAE 2012-01-0605), vectorised; SI units.

Equations as written out in ``MODEL_NOTES.md`` (not the printed paper, which has typos).
``t = 0`` and ``d = 0`` at roll initiation (end of tire marks).

Phases:
    airborne ``0 <= t < t1`` (v = v0, ω = ω0);
    sliding ``t1 <= t < t2`` (a1 = −f_s·g, α1 = g/k²·(f_s·r − h1), one h1 per segment);
    rolling ``t2 <= t < tf`` (v = ω·r, a2 = −r·g·h2/(r² + k²), α2 = a2/r);
    rest ``t >= tf`` (the state at rest holds).

Modules:
- `fit.model.params`: the parameters (`RolloverParams`), results (`Solution`), `Phase`, and
  selecting parameter sets (`flatten`, `take`, `take_solution`).
- `fit.model.solve`: the closed-form solution, `solve`.
- `fit.model.history`: time histories, `history`.
- `fit.model.vehicle`: vehicle geometry (r, k).
- `fit.model.units`: unit conversions and the two values of g.
- `fit.model.paper`: the paper's published Table 2/3 numbers (a packaged copy).
- `fit.model.priors`: priors of the model's unknowns from the Table 3 population.

The names most callers need are importable from `fit.model` itself.
"""

from fit.model.history import History, history
from fit.model.params import (
    ArrayLike,
    FloatArray,
    Phase,
    RolloverParams,
    Solution,
    flatten,
    take,
    take_solution,
)
from fit.model.solve import solve

__all__ = [
    "ArrayLike",
    "FloatArray",
    "History",
    "Phase",
    "RolloverParams",
    "Solution",
    "flatten",
    "history",
    "solve",
    "take",
    "take_solution",
]
