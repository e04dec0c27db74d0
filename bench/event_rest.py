"""Rest as `ingest.events` marks it in a record, against the physics truth's rest (the last
moment the body rolls faster than 10 deg/s or slides faster than 0.3 m/s).

For each test of a split, its record of one input kind (`ingest.synth.physics_tests`) goes
through `ingest.events.detect_events`, as `rollover inspect`, the record's event marks, the
batch and the offline fit take it; printed: per test the marked rest less the true rest and
how it was found, and over the split how many are marked more than 0.2 s early (the
streaming estimator's criterion), never, and the median and extremes of the difference.

Run: ``.venv/bin/python bench/event_rest.py [--split dev|check|eval|fresh] [--kind
rate|video|digitised] [--n N]``.
"""

from __future__ import annotations

import argparse
import statistics

from physics_split import add_arguments, seeds_of

from ingest.events import detect_events
from ingest.synth.physics_tests import physics_record, physics_test

EARLY_S = 0.2
"""Marked more than this before the true rest is early, s."""


def marked_less_true(seed: int, kind: str) -> tuple[float | None, str]:
    """The rest `detect_events` marks in test ``seed``'s ``kind`` record less its true rest
    (s; None: not marked), and how it was found."""
    test = physics_test(seed)
    rec = physics_record(test, kind)
    assert rec.roll_initiation is not None
    ev = detect_events(rec)
    if ev.rest_s is None:
        return None, ev.rest_source
    return ev.rest_s - rec.roll_initiation.t_s - test.run.rest_s, ev.rest_source


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_arguments(ap, jobs=False)
    args = ap.parse_args()
    seeds = seeds_of(ap, args)
    found: list[float] = []
    never = 0
    print("| test | marked − true rest | how |\n|---|---|---|")
    for seed in seeds:
        off, how = marked_less_true(seed, args.kind)
        print(f"| P{seed}-{args.kind} | {'never' if off is None else f'{off:+.2f} s'} | {how} |")
        if off is None:
            never += 1
        else:
            found.append(off)
    early = sum(off < -EARLY_S for off in found)
    summary = (f"{args.split}, {args.kind}: {len(seeds)} tests; rest marked more than "
               f"{EARLY_S:g} s before the true rest in {early}, never in {never}")
    if found:
        summary += (f"; marked − true: median {statistics.median(found):+.2f} s, "
                    f"from {min(found):+.2f} to {max(found):+.2f} s")
    print(f"\n{summary}")


if __name__ == "__main__":
    main()
