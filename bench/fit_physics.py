"""The offline fitter on the rigid-body physics tests: which it fits, which at an end of its
f_s range, which it refuses and why, and how well the fitted model follows the data.

The physics vehicles are tumbling cross-sections, not pseudo-cylinders: a fit is constrained
to the measured df and θf, and where the body rolls further per metre than the model's r
allows, no parameter set meets them. For each test of a split, its record of one input kind
(`ingest.synth.physics_tests`) goes through `ingest.fit_setup.fit_record`, as `rollover fit`
takes it; printed: per test the outcome, f_s and the two R², and over the split the counts
and the median R² of the fitted ones.

Run: ``.venv/bin/python bench/fit_physics.py [--split dev|check|eval|fresh] [--kind
rate|video|digitised] [--n N] [--jobs J]``.
"""

from __future__ import annotations

import statistics
from collections import Counter

import numpy as np
from physics_split import run_split

from fit.errors import RolloverError
from ingest.fit_setup import fit_record
from ingest.synth.physics_tests import physics_record, physics_test

Outcome = tuple[int, str, str, float | None, float | None, float | None]


def outcome(seed_kind: tuple[int, str]) -> Outcome:
    """Test ``seed``'s ``kind`` record fitted: its seed, "fitted", "at the f_s edge" or
    "refused: <why>", the fitter's message where refused, f_s and the R² of translation and
    rotation (None where refused)."""
    seed, kind = seed_kind
    try:
        fit = fit_record(physics_record(physics_test(seed), kind))
    except RolloverError as exc:
        message = str(exc)
        return seed, f"refused: {message.split(': ')[0]}", message, None, None, None
    f_s = float(np.asarray(fit.point.params.f_s))
    return (seed, "at the f_s edge" if fit.point.f_s_at_edge else "fitted", "", f_s,
            fit.point.r2_trans, fit.point.r2_rot)


def _num(x: float | None) -> str:
    return "—" if x is None else f"{x:.3f}"


def main() -> None:
    """Print a row per test and the split's summary."""
    args, _, rows = run_split(__doc__.split("\n\n")[0], outcome)
    print("| test | outcome | f_s | R² translation | R² rotation |\n|---|---|---|---|---|")
    for seed, what, message, f_s, r2t, r2r in rows:
        said = message if message else what
        print(f"| P{seed}-{args.kind} | {said} | {_num(f_s)} | {_num(r2t)} | {_num(r2r)} |")
    counts = Counter(what for _, what, *_ in rows)
    fitted = [r for r in rows if r[1] == "fitted"]
    summary = (f"\n{args.split}, {args.kind}: {len(rows)} tests; "
               + ", ".join(f"{what} {n}" for what, n in counts.most_common()))
    trans = [r[4] for r in fitted if r[4] is not None]
    rot = [r[5] for r in fitted if r[5] is not None]
    if trans and rot:
        summary += (f"; the fitted ones' median R² translation {statistics.median(trans):.3f}, "
                    f"rotation {statistics.median(rot):.3f}")
    print(summary)


if __name__ == "__main__":
    main()
