"""The ``rollover`` command: one entry point, one module per subcommand under `commands`."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Sequence
from types import FrameType

from fit.errors import RolloverError
from fit.present.json_out import rollover_version
from rollover_ros.commands import (
    batch,
    estimate,
    fit_cmd,
    ingest_cmd,
    model,
    ros_cmd,
    speed,
    synth,
    table3,
)
from rollover_ros.commands.log import STOPPED, add_options, configure, log

DESCRIPTION = """\
Rollover-crash analysis on the pseudo-cylindrical model of Funk et al. (SAE 2012-01-0605):
airborne -> sliding -> rolling -> rest, fitted to and checked against the paper's Table 3.

Units: SI inside (m, s, rad); options and reports name their unit (ft, mph, deg, rolls, g as in
the paper, or SI). Times are from roll initiation (end of tire marks), distances from the trip
point. g is standard gravity (9.80665 m/s²) unless a command says it uses the paper's 32.2 ft/s².
"""

SUBCOMMANDS = (table3, fit_cmd, speed, estimate, ros_cmd, model, ingest_cmd, synth, batch)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="rollover", description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Run 'rollover COMMAND --help' for a command's options and units.",
    )
    parser.add_argument("--version", action="version", version=f"rollover {rollover_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in SUBCOMMANDS:
        module.add_parser(sub)
    for command in sub.choices.values():
        add_options(command)
    return parser


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like Ctrl-C, so that no output is left half written."""


def _terminate(_signum: int, _frame: FrameType | None) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 error in the data, 2 usage,
    130 interrupted, 143 terminated). Output files are written whole or not at all, on any
    of them."""
    parser = build_parser()
    args = parser.parse_args(argv)
    configure(args.command, args.quiet, args.verbose)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)
    try:
        status: int = args.run(args)
    except BrokenPipeError:  # the reader of our output went away (| head): quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except (RolloverError, OSError) as exc:
        log.error(one_line(str(exc)))
        return 1
    except KeyboardInterrupt:
        log.error("interrupted", extra=STOPPED)
        return 130
    except Terminated:
        log.error("terminated", extra=STOPPED)
        return 143
    return status


def one_line(text: str, limit: int = 400) -> str:
    """An error message on one line (a library's may hold newlines), at most ``limit``
    characters."""
    flat = " ".join(text.split())
    return flat if len(flat) <= limit else flat[: limit - 4] + " ..."


if __name__ == "__main__":
    sys.exit(main())
