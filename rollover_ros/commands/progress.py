"""Progress on long commands: a tqdm bar on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def progress(total: int, what: str) -> Iterator[Callable[[str], None]]:
    """A bar of ``total`` steps named ``what``; yields ``step(name)``, called as each is done
    (the name shown beside the bar). Nothing is drawn when stderr is not a terminal."""
    from tqdm import tqdm

    with tqdm(total=total, desc=what, unit=" tests", file=sys.stderr, leave=False,
              disable=not sys.stderr.isatty()) as bar:
        def step(name: str) -> None:
            bar.set_postfix_str(name, refresh=False)
            bar.update(1)
        yield step
