"""What a reading library logs while it reads, gathered into our warnings.

python-can's readers skip what they cannot parse and say so on their logger, once a line (a
TRC line that does not parse, an ASC frame whose DLC and length disagree, a BLF object of an
unknown header version). Left alone, those records reach stderr through Python's last-resort
handler, one unformatted line each, and nothing of them reaches the test record. Around a
read, `library_warnings` gathers them instead: `LibraryWarnings.summary` gives one line per
kind of message (how many, and the first as the library wrote it), which the reader adds to
what it noticed. The records still go on to the handlers an application has set (``rollover
-v`` shows them); the last-resort printing of that library's records stops once a gathering
has been opened in the process (its logger then has a handler).

The gathering is per thread: a read in one thread does not collect another thread's records.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

LIBRARIES = {"can": "python-can"}
"""The loggers gathered, with the name their lines are given."""
TEXT_CHARS = 160
"""The longest first message kept, characters."""


@dataclass
class LibraryWarnings:
    """The warnings (and worse) one library logged during a read, by message template."""

    library: str
    counts: dict[str, int] = field(default_factory=dict)
    first: dict[str, str] = field(default_factory=dict)

    def add(self, record: logging.LogRecord) -> None:
        """Count ``record`` under its template; keep the first of each as written."""
        key = str(record.msg)
        self.counts[key] = self.counts.get(key, 0) + 1
        if key not in self.first:
            text = " ".join(record.getMessage().split())
            self.first[key] = text[:TEXT_CHARS] + (" ..." if len(text) > TEXT_CHARS else "")

    def summary(self) -> tuple[str, ...]:
        """One line per template: ``python-can said 1172 times: TRCReader: Failed to parse
        message '45' (the first)``."""
        lines = []
        for key, n in self.counts.items():
            said = "said" if n == 1 else f"said {n} times"
            first = "" if n == 1 else " (the first)"
            lines.append(f"{self.library} {said}: {self.first[key]}{first}")
        return tuple(lines)


class _Gatherer(logging.Handler):
    """One per library logger, installed once: hands each record to the gathering open in
    the thread that logged it, if any."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.local = threading.local()

    def stack(self) -> list[LibraryWarnings]:
        """The gatherings open in this thread, innermost last."""
        stack: list[LibraryWarnings] = self.local.__dict__.setdefault("stack", [])
        return stack

    def emit(self, record: logging.LogRecord) -> None:
        stack = self.stack()
        if stack:
            stack[-1].add(record)


_GATHERERS: dict[str, _Gatherer] = {}
_INSTALL = threading.Lock()


def _gatherer(logger_name: str) -> _Gatherer:
    """The gatherer on ``logger_name``'s logger (installed on first use)."""
    with _INSTALL:
        handler = _GATHERERS.get(logger_name)
        if handler is None:
            handler = _GATHERERS[logger_name] = _Gatherer()
            logging.getLogger(logger_name).addHandler(handler)
        return handler


@contextmanager
def library_warnings(logger_name: str) -> Iterator[LibraryWarnings]:
    """Gather the warnings ``logger_name``'s library (a key of `LIBRARIES`) logs in this
    thread until the block ends.

    Raises:
        KeyError: a logger not in `LIBRARIES`.
    """
    said = LibraryWarnings(LIBRARIES[logger_name])
    handler = _gatherer(logger_name)
    stack = handler.stack()
    stack.append(said)
    try:
        yield said
    finally:
        stack.remove(said)
