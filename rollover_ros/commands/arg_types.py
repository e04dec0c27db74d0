"""Option types that refuse what a command cannot use: not a number, not finite, outside the
range that keeps memory and time bounded, or a file that cannot be written (argparse reports
a usage error, exit 2)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path


def finite_float(text: str) -> float:
    """A finite number (a time on the inputs' clock: at most 1e12 s)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or abs(value) > 1e12:
        raise argparse.ArgumentTypeError(f"{text!r}: a time must be a finite number of "
                                         "seconds (at most 1e12)")
    return value


def number_in(low: float, high: float, unit: str, whole: bool = False
              ) -> Callable[[str], float]:
    """A type for numbers in [``low``, ``high``] (``unit`` names them in the message; a whole
    number where ``whole``)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if whole and not value.is_integer():
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text!r}: must be {low:g}–{high:g}{unit}")
        return int(value) if whole else value

    return parse


def output_file(text: str) -> str:
    """A file to write: its folder must exist and it must not be a folder itself, so that a
    command refuses a path it cannot write before it reads or computes anything."""
    path = Path(text).expanduser()
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a folder, not a file")
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: no folder {str(path.parent)!r} to write in")
    return text


update_interval_s = number_in(0.001, 1.0, " s")
"""The time between the online estimator's estimates, s (0.001–1): `rollover estimate
--update-s`, and ``--update-s`` of the estimator's benchmarks in bench/."""

FOXGLOVE_PORT = 8765
"""Foxglove's default WebSocket port."""


def add_foxglove_option(parser: argparse.ArgumentParser | argparse._ArgumentGroup,
                        what: str) -> None:
    """``--foxglove [PORT]``: serve ``what`` to Foxglove on 127.0.0.1 (loopback only)."""
    parser.add_argument("--foxglove", type=number_in(0, 65535, "", whole=True), nargs="?",
                        const=FOXGLOVE_PORT, metavar="PORT",
                        help=f"{what} on 127.0.0.1:PORT (default {FOXGLOVE_PORT}; 0: any free "
                             "port, printed)")
