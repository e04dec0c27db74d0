"""The choice of physics tests on the command line, shared by the evaluations that read one
split of one input kind at a time (`bench/rest_time.py`, `bench/event_rest.py`,
`bench/misses.py`, `bench/fit_physics.py`): ``--split``, ``--kind``, ``--n`` and, where they
run tests in parallel, ``--jobs`` (`run_split` runs one function on each test, and where it
takes one, at the ``--update-s`` asked for); the check of ``--n`` for those that read every
split (`bench/history_regression.py`)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from typing import TypeVar

from fit.online import UPDATE_S
from ingest.synth.physics_tests import KINDS, SPLITS
from rollover_ros.commands.arg_types import update_interval_s

T = TypeVar("T")


def add_arguments(ap: argparse.ArgumentParser, kind: str | None = "rate",
                  jobs: bool = True) -> None:
    """Add the split's arguments to ``ap``; ``kind``: the default input kind (None: every
    kind unless one is named); ``jobs``: also the number of worker processes."""
    ap.add_argument("--split", choices=sorted(SPLITS), default="dev",
                    help="the physics split (default dev)")
    ap.add_argument("--kind", choices=KINDS, default=kind,
                    help="one input kind (default: all)" if kind is None
                    else f"the input kind (default {kind})")
    ap.add_argument("--n", type=int, help="the first N seeds of the split")
    if jobs:
        ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")


def check_n(ap: argparse.ArgumentParser, n: int | None) -> None:
    """A one-line error through ``ap`` for an ``--n`` that is not a positive number of
    tests."""
    if n is not None and n <= 0:
        ap.error(f"--n {n}: must be a positive number of tests")


def seeds_of(ap: argparse.ArgumentParser, args: argparse.Namespace) -> list[int]:
    """The seeds ``args`` choose (`check_n` first)."""
    check_n(ap, args.n)
    return list(SPLITS[args.split])[: args.n]


def run_split(description: str, each: Callable[..., T], update: bool = False
              ) -> tuple[argparse.Namespace, list[int], list[T]]:
    """Parse the split's arguments (`add_arguments`; with ``update``, also ``--update-s``,
    passed to ``each`` as ``update_s``) and run ``each`` on (seed, kind) of every test they
    choose, in ``--jobs`` processes; returns the arguments, the seeds and the results in
    seed order."""
    ap = argparse.ArgumentParser(description=description)
    add_arguments(ap)
    if update:
        ap.add_argument("--update-s", type=update_interval_s, default=UPDATE_S, metavar="S",
                        help=f"the time between estimates, s (default {UPDATE_S})")
    args = ap.parse_args()
    seeds = seeds_of(ap, args)
    run = partial(each, update_s=args.update_s) if update else each
    with ProcessPoolExecutor(args.jobs) as pool:
        return args, seeds, list(pool.map(run, [(s, args.kind) for s in seeds]))
