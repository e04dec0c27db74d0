"""What the commands say besides their results: the ``rollover`` logger on stderr, its level
set by ``-q``/``-v`` (every command has them). Results (tables, JSON) go to stdout; files
written, notes, warnings and errors come here.

Levels: default INFO ("wrote OUT", notes), ``-q`` WARNING (warnings and errors only; no
progress bars), ``-qq`` ERROR, ``-v`` DEBUG (also the libraries' own logging).
"""

from __future__ import annotations

import argparse
import logging
import sys

log = logging.getLogger("rollover")
STOPPED = {"stopped": True}
"""``extra`` for the line that says the command was stopped (no level in it)."""


class _Format(logging.Formatter):
    """``rollover CMD: warning: ...`` for warnings and errors (``rollover CMD: ...`` for one
    logged with ``extra=STOPPED``: interrupted, terminated); plain text below."""

    def __init__(self, command: str) -> None:
        super().__init__()
        self.command = command

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        if getattr(record, "stopped", False):
            return f"rollover {self.command}: {text}"
        if record.levelno >= logging.WARNING:
            return f"rollover {self.command}: {record.levelname.lower()}: {text}"
        return text


def add_options(parser: argparse.ArgumentParser) -> None:
    """``-q``/``--quiet`` and ``-v``/``--verbose``, each repeatable."""
    group = parser.add_argument_group("messages")
    group.add_argument("-q", "--quiet", action="count", default=0,
                       help="say less on stderr: -q warnings and errors only (no progress), "
                            "-qq errors only")
    group.add_argument("-v", "--verbose", action="count", default=0,
                       help="say more on stderr: debug messages, the libraries' own included")


def configure(command: str, quiet: int = 0, verbose: int = 0) -> None:
    """Send the logger to the current stderr at the level the options ask for."""
    level = (logging.DEBUG if verbose else logging.ERROR if quiet > 1
             else logging.WARNING if quiet else logging.INFO)
    for handler in list(log.handlers):
        log.removeHandler(handler)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_Format(command))
    log.addHandler(handler)
    log.setLevel(level)
    log.propagate = False
    if verbose:
        logging.basicConfig(level=logging.DEBUG, stream=sys.stderr)


def progress_shown() -> bool:
    """Whether progress bars are to be drawn: stderr is a terminal and not ``-q``."""
    return sys.stderr.isatty() and log.isEnabledFor(logging.INFO)
