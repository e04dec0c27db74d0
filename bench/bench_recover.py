"""Benchmark of reading a cut-off MCAP bag (`ingest.mcap_recover`: its whole records copied
into a complete temporary file, then read as any bag) against reading the same bag whole.

Run: ``.venv/bin/python bench/bench_recover.py [--seconds S] [--repeats R]``: a rosbag2 MCAP
bag of 1 kHz Imu roll rates written by rosbags, read whole and cut at 90 % of its bytes.
Prints medians and their ratio from the same run.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import StoragePlugin
from timing import median_time

from ingest import ros_types as rt
from ingest.bag import read_bag
from ingest.mcap_recover import cut_off


def write_bag(folder: Path, seconds: float) -> Path:
    """A rosbag2 MCAP bag of ``seconds`` of 1 kHz Imu messages; returns its .mcap file."""
    store = rt.typestore()
    n = round(seconds * 1000)
    rates = np.sin(np.arange(n) / 500.0) * 5.0
    with Writer(folder / "bag", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/imu/data", rt.IMU, typestore=store)
        for i in range(n):
            t = 1_700_000_000_000_000_000 + i * 1_000_000
            w.write(conn, t, store.serialize_cdr(rt.imu(t, float(rates[i])), rt.IMU))
    return folder / "bag" / "bag.mcap"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=300.0, help="record length (default 300)")
    ap.add_argument("--repeats", type=int, default=5, help="runs per timing (default 5)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        whole = write_bag(Path(tmp), args.seconds)
        cut = Path(tmp) / "cut.mcap"
        data = whole.read_bytes()
        cut.write_bytes(data[: int(0.9 * len(data))])
        assert not cut_off(whole) and cut_off(cut)
        n_whole = read_bag(whole).channels["roll_rate"].t_s.size
        n_cut = read_bag(cut).channels["roll_rate"].t_s.size
        t_whole = median_time(lambda: read_bag(whole), args.repeats)
        t_cut = median_time(lambda: read_bag(cut), args.repeats)
    mb = len(data) / 1e6
    print(f"{args.seconds:g} s of 1 kHz Imu, {mb:.1f} MB; medians of {args.repeats} runs")
    print(f"  whole:            {n_whole:8d} samples  {t_whole * 1e3:8.1f} ms")
    print(f"  cut at 90 %:      {n_cut:8d} samples  {t_cut * 1e3:8.1f} ms  "
          f"({t_cut / t_whole:.1f}× the whole file's time)")


if __name__ == "__main__":
    main()
