"""``rollover batch``: every test of a programme reprocessed on Dask distributed."""

from __future__ import annotations

import argparse
from pathlib import Path

from rollover_ros.commands.log import log

HELP = "reprocess a whole test programme on Dask: ingest, fit, estimator, a row per test"
DESCRIPTION = """\
Reprocess every test of a programme, each a task on Dask distributed: read its inputs into a
test record, fit the model, run the streaming estimator over it, and estimate the trip speed
from its rest distance, rolls and surface beside the measured one.

INPUT: folders to search for tests (records and bags: *.mcap, *.db3, *.bag; folders with a
test.yaml), a record or bag, or a manifest (YAML):
    tests:
      T101: {inputs: [t101/can.blf, t101/video], dbc: rr3k}
      T102: [t102.mcap]
Paths in a manifest (inputs, a dbc or map file) are relative to it. --dbc and --map give the
CAN logs' DBC and signal map to every test whose manifest entry does not. A test folder is
read as 'rollover ingest' reads one: its test.yaml and CSVs (name its CAN and NMEA logs in
a manifest to read them too).

Writes, atomically, into OUT:
  summary.csv        one row per test: status (ok / atypical: R² < 0.8 or f_s at an end of
                     its search range / error) and why (which, or the error); every fitted
                     quantity (SI, q_<name>); R² with the data each used; the estimator's
                     relative errors of df and θf at half the measured rest time and at
                     the end; the trip-speed estimate and 90 % interval beside the measured
                     speed; the inputs, their sha256 and the rollover version
  summary.parquet    the same rows, typed, at full precision
  index.html         the programme at a glance: the table, a link to each report, the
                     across-test figures
  <ID>/report.html   the test on one self-contained page: provenance, the fit beside
                     Table 3's columns, what the model could not describe, the figures, the
                     record's flagged samples and events (also for a test that failed)
  <ID>/record.mcap   the test record;  <ID>/fit.json  the fit (as 'rollover fit --json')
  <ID>/estimates.mcap  the record plus the streaming estimates (as 'rollover estimate -o')
  <ID>/fit.png, <ID>/estimates.png   the figures
  <ID>/row.json      the test's row (what --resume reads; written last)

A test that fails is an error row and the batch goes on; a task whose worker dies is run again
(twice at most). --resume skips tests whose row exists for the same input hash and version.

Engine: a LocalCluster of --workers processes on this machine (default: the core count), or
--scheduler tcp://HOST:8786 for a running cluster (on each machine: 'dask scheduler', then
'dask worker tcp://HOST:8786'; every worker needs rollover installed and the input and output
paths reachable at the same names).
"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("batch", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="folders, records, a manifest")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="output folder")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int, metavar="N",
                        help="worker processes of the local cluster (default: the cores)")
    engine.add_argument("--scheduler", metavar="ADDRESS",
                        help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--resume", action="store_true",
                   help="skip tests done before with the same inputs and version")
    p.add_argument("--uncertainty", action="store_true",
                   help="90 %% intervals and the ±8 %% trip-speed effect in each fit.json")
    p.add_argument("--no-estimate", action="store_true",
                   help="do not run the streaming estimator")
    p.add_argument("--dbc", metavar="FILE",
                   help="the DBC of the tests' CAN logs and bags (a file, or rr3k / oxts for "
                        "the shipped ones), where a manifest does not give one")
    p.add_argument("--map", metavar="FILE",
                   help="a signal map (YAML) for them, where a manifest does not give one")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the batch; 0 when every test is ok or atypical, 1 when any is an error."""
    from fit.errors import RolloverError
    from ingest.signal_map import load_signal_map
    from rollover_ros.batch.discover import discover, with_defaults
    from rollover_ros.batch.run import INDEX, SUMMARY, SUMMARY_PARQUET, run_batch
    from rollover_ros.commands.progress import progress

    if args.workers is not None and args.workers < 1:
        raise RolloverError(f"--workers must be >= 1, got {args.workers}")
    if args.dbc is not None or args.map is not None:  # refused here, not once per test
        load_signal_map(args.map, args.dbc)
    specs = with_defaults(discover(args.inputs), dbc=args.dbc, map=args.map)
    out = Path(args.output)
    with progress(len(specs), "batch") as step:
        rows = run_batch(specs, out, workers=args.workers, scheduler=args.scheduler,
                         resume=args.resume, uncertainty=args.uncertainty,
                         estimate=not args.no_estimate,
                         say=log.info, step=step)
    failed = [r for r in rows if r.status == "error"]
    atypical = [r for r in rows if r.status == "atypical"]
    print(f"{len(rows)} tests: {len(rows) - len(failed) - len(atypical)} ok, "
          f"{len(atypical)} atypical, {len(failed)} failed; wrote {out / SUMMARY}, "
          f"{out / SUMMARY_PARQUET}, {out / INDEX}")
    for row in failed:
        print(f"  {row.test_id}: {row.message}")
    return 1 if failed else 0
