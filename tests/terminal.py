"""Running a command in a test as it runs in a terminal."""

from __future__ import annotations

import signal


def as_in_a_terminal() -> None:
    """A `subprocess.Popen` ``preexec_fn``: Ctrl-C (SIGINT) back to its default in the child.

    A shell starts background jobs with SIGINT ignored, and Python keeps an ignored SIGINT
    ignored (no KeyboardInterrupt), as a program should; a test run in the background
    (``nohup pytest &``) would otherwise signal a child that cannot hear it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
