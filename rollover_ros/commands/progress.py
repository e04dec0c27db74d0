"""Progress on long commands: a tqdm bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol

from rollover_ros.commands.log import progress_shown


class Step(Protocol):
    """Called as each step is done: its name, and whether it failed."""

    def __call__(self, name: str, failed: bool = False) -> None: ...


@contextmanager
def progress(total: int, what: str, unit: str = " tests") -> Iterator[Step]:
    """A bar of ``total`` steps named ``what`` with the time left; yields ``step(name,
    failed=False)``, called as each is done (the last name and the failures so far shown
    beside the bar). Nothing is drawn when stderr is not a terminal."""
    from tqdm import tqdm

    failures = [0]
    with tqdm(total=total, desc=what, unit=unit, file=sys.stderr, leave=False,
              disable=not progress_shown()) as bar:
        def step(name: str, failed: bool = False) -> None:
            failures[0] += failed
            bar.update(1)
            # drawn at every step: tqdm draws an update only 0.1 s after the last, and a
            # bar that ends sooner is cleared without the name ever shown
            bar.set_postfix_str(f"{name}; {failures[0]} failed" if failures[0] else name)
        yield step
