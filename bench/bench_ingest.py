"""Benchmark of CAN ingest: our reader (python-can's reader into arrays, then the vectorised
decode with quality checks) against the plain loop (python-can's reader and cantools'
per-frame ``decode_message``), on the same BLF, ASC and MDF4 (ASAM bus logging, python-can's
MF4Writer) logs of roll-rate frames.

Run: ``.venv/bin/python bench/bench_ingest.py [--frames N] [--repeats R]``. Prints medians and
the ratio from the same run; the machines are noisy, so read the ratios.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from functools import partial
from pathlib import Path

import can
import numpy as np
from timing import median_time

from ingest.can_decode import decode
from ingest.can_frames import read_can_log
from ingest.signal_map import load_dbc, load_signal_map


def write_logs(folder: Path, n: int) -> dict[str, Path]:
    """BLF and ASC logs of n RR3K roll-rate frames at 1 kHz (python-can's writers)."""
    db, _ = load_dbc("rr3k")
    msg = db.get_message_by_name("RollRate")
    rng = np.random.default_rng(0)
    rates = np.round(rng.normal(200.0, 50.0, n), 1)
    payloads = [msg.encode({"RollRate": float(r), "PitchRate": 0.0, "YawRate": 0.0,
                            "Status": 0, "Counter": i % 256}) for i, r in enumerate(rates)]
    paths = {}
    for suffix, writer_cls in ((".blf", can.BLFWriter), (".asc", can.ASCWriter),
                               (".mf4", can.MF4Writer)):
        path = folder / f"rr3k_{n}{suffix}"
        with writer_cls(path) as writer:
            for i, data in enumerate(payloads):
                writer.on_message_received(can.Message(
                    timestamp=1.7e9 + i * 1e-3, arbitration_id=0x100, is_extended_id=False,
                    data=data, channel=1))
        paths[suffix] = path
    return paths


def ours(path: Path) -> int:
    """Our ingest of the roll-rate channel; returns the samples decoded."""
    channels, _ = decode(read_can_log(path), load_signal_map(None, "rr3k"))
    return int(channels["roll_rate"].t_s.size)


def plain(path: Path) -> int:
    """python-can's reader and cantools' per-frame decode, values into a list."""
    db, _ = load_dbc("rr3k")
    reader: can.io.generic.MessageReader = (
        can.ASCReader(path, relative_timestamp=False) if path.suffix == ".asc"
        else can.MF4Reader(path) if path.suffix == ".mf4" else can.BLFReader(path))
    t, v = [], []
    for m in reader:
        if m.arbitration_id == 0x100:
            t.append(m.timestamp)
            values = db.decode_message(0x100, bytes(m.data))
            assert isinstance(values, dict)
            v.append(values["RollRate"])
    np.asarray(v, dtype=np.float64)
    return len(t)


def main() -> None:
    """Write the logs, time both ways, print the figures."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        paths = write_logs(Path(tmp), args.frames)
        print(f"wrote {args.frames} frames as BLF, ASC and MF4 in "
              f"{time.perf_counter() - start:.1f} s")
        for suffix, path in paths.items():
            assert ours(path) == plain(path) == args.frames
            t_ours = median_time(partial(ours, path), args.repeats)
            t_plain = median_time(partial(plain, path), args.repeats)
            print(f"{suffix}: ours median {t_ours:.2f} s ({args.frames / t_ours / 1e3:.0f} "
                  f"k frames/s); python-can + per-frame cantools {t_plain:.2f} s "
                  f"({args.frames / t_plain / 1e3:.0f} k frames/s); ratio {t_plain / t_ours:.2f}x")
        path = paths[".blf"]
        frames = read_can_log(path)
        t_decode = median_time(lambda: decode(frames, load_signal_map(None, "rr3k")),
                               args.repeats)
        t_read = median_time(lambda: read_can_log(path), args.repeats)
        print(f"split of ours on BLF: reading {t_read:.2f} s, vectorised decode + quality "
              f"checks {t_decode:.3f} s ({args.frames / t_decode / 1e6:.1f} M frames/s)")


if __name__ == "__main__":
    main()
