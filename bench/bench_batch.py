"""Benchmark of ``rollover batch``: the same programme as a serial loop in one process and on
a Dask LocalCluster of 1 and 2 worker processes — wall time, speed-up over the loop, and the
engine's overhead per test.

The programme: the 12 records of ``bags/`` plus N (default 40) rollovers from the physics
engine (`ingest.synth.physics_tests`, seeds from 3000: neither split of the estimator's
validation), each as its raw instrument files (a 1 kHz CAN log of the roll rate read with the
RR3K DBC, GPS before trip, a video-analysis folder), listed in a YAML manifest. Every test is
ingested, fitted, run through the streaming estimator and checked for trip speed, and every
output (record, fit.json, estimates MCAP, figures, report.html, the summary and the index) is
written, as a user's batch does.

Run: ``.venv/bin/python bench/bench_batch.py [--n 40] [--keep DIR]``. The figures go in the
note and in docs/batch.md.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def programme(folder: Path, n: int) -> Path:
    """Write the physics tests and a manifest of every test; return the manifest."""
    from ingest.synth.physics_tests import write_physics_tests

    physics = folder / "physics"
    write_physics_tests(physics, range(3000, 3000 + n))
    lines = ["tests:"]
    for record in sorted((ROOT / "bags").glob("*.mcap")):
        lines.append(f"  {record.stem}: [{record}]")
    for test in sorted(p for p in physics.glob("P*") if p.is_dir()):
        lines.append(f"  {test.name}: {{inputs: [{test / 'can.log'}, {test / 'gps.nmea'}, "
                     f"{test / 'rate'}], dbc: rr3k}}")
    manifest = folder / "programme.yaml"
    manifest.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return manifest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=40, help="physics tests (default 40)")
    parser.add_argument("--keep", type=Path, help="write here and keep it (default: a "
                        "temporary folder, removed)")
    args = parser.parse_args()

    from rollover_ros.batch.discover import discover
    from rollover_ros.batch.run import run_batch, write_outputs
    from rollover_ros.batch.task import process

    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench_batch_"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        start = time.perf_counter()
        specs = discover([programme(folder, args.n)])
        print(f"{len(specs)} tests ({args.n} physics, written in "
              f"{time.perf_counter() - start:.1f} s)")
        start = time.perf_counter()
        rows = [process(spec, str(folder / "serial")) for spec in specs]
        write_outputs(rows, folder / "serial")
        serial = time.perf_counter() - start
        per_test = statistics.median(r.seconds for r in rows)
        failed = sum(r.status == "error" for r in rows)
        print(f"serial loop (one process)  : {serial:6.1f} s  ({per_test:.2f} s per test, "
              f"median; {failed} failed)")
        for workers in (1, 2):
            start = time.perf_counter()
            got = run_batch(specs, folder / f"workers{workers}", workers=workers,
                            say=lambda _text: None)
            wall = time.perf_counter() - start
            same = [(r.test_id, r.status, r.quantities) for r in got] == \
                [(r.test_id, r.status, r.quantities) for r in sorted(rows,
                                                                      key=lambda r: r.test_id)]
            overhead = (wall * workers - sum(r.seconds for r in got)) / len(got)
            print(f"LocalCluster, {workers} worker(s) : {wall:6.1f} s  speed-up "
                  f"{serial / wall:4.2f}× over the loop; engine overhead {overhead:.2f} s per "
                  f"test (wall × workers − task time, over tests); rows as the loop's: {same}")
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
