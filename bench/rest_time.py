"""The streaming estimator's rest time once it has declared rest, against the physics
truth's (the last moment the body rolls faster than 10 deg/s or slides faster than 0.3 m/s).

For each test of a split, its record of one input kind (`ingest.synth.physics_tests`) goes
through `ingest.replay.run_record`; of the last estimate at rest, ``tf_s`` less the true
rest time and ``tf_sd_s``. Printed over the split: how many tests were declared at rest, how
many of them within 0.1 s of the true rest and within their SD, the median and 10–90 % of
the difference, and the median SD.

Run: ``.venv/bin/python bench/rest_time.py [--split dev|check|eval|fresh] [--kind
rate|video|digitised] [--n N] [--update-s S]`` (``--update-s``: the time between estimates,
default `fit.online.UPDATE_S`).
"""

from __future__ import annotations

import numpy as np
from physics_split import run_split

from fit.model import Phase
from fit.online import UPDATE_S
from ingest.replay import run_record
from ingest.synth.physics_tests import physics_record, physics_test

NEAR_S = 0.1
"""A rest time within this of the truth's is counted as near, s."""


def rest_time_error(seed_kind: tuple[int, str], update_s: float = UPDATE_S
                    ) -> tuple[float, float] | None:
    """The last estimate at rest's rest time less the true rest time, and its SD (s), for
    test ``seed``'s ``kind`` record (an estimate every ``update_s``); None where rest is not
    declared."""
    seed, kind = seed_kind
    test = physics_test(seed)
    rec = physics_record(test, kind)
    assert rec.roll_initiation is not None
    rest = [e for e in run_record(rec, update_s=update_s).estimates if e.phase == Phase.REST]
    if not rest:
        return None
    return rest[-1].tf_s - rec.roll_initiation.t_s - test.run.rest_s, rest[-1].tf_sd_s


def main() -> None:
    """Print the split's summary."""
    args, seeds, found = run_split(__doc__.split("\n\n")[0], rest_time_error, update=True)
    pairs = np.array([f for f in found if f is not None]).reshape(-1, 2)
    print(f"{args.kind}, {args.split} split ({len(seeds)} tests, an estimate every "
          f"{1e3 * args.update_s:g} ms): rest declared in "
          f"{len(pairs)}", end="")
    if not len(pairs):
        print()
        return
    diff, sd = pairs.T
    lo, hi = np.percentile(diff, [10, 90])
    print(f"; its rest time within {NEAR_S} s of the true rest in "
          f"{np.count_nonzero(np.abs(diff) <= NEAR_S)}, within its SD in "
          f"{np.mean(np.abs(diff) <= sd):.0%}; less the true rest: median "
          f"{np.median(diff):+.2f} s, 10-90 % {lo:+.2f} to {hi:+.2f} s, largest "
          f"{np.abs(diff).max():.2f} s; SD median {np.median(sd):.2f} s")


if __name__ == "__main__":
    main()
