"""The whole path as a user runs it, against the bare library readers on the same files.

In one run, medians of ``--repeats`` (default 3), wall time:
- ``rollover ingest`` (a process, start-up included) of a BLF and an ASC log of ``--frames``
  RR3K roll-rate frames at 1 kHz (``--dbc rr3k``), against python-can's reader alone iterating
  the same file (a process too);
- ``rollover ingest`` of a rosbag2 MCAP of ``--imu`` sensor_msgs/Imu messages, and of one of
  as many can_msgs/Frame RR3K frames (``--dbc rr3k``), against rosbags' AnyReader with and
  without deserialising each message;
- `read_record` of the BLF's record: samples/s from its columnar copy and from its messages;
- fitting test S1 (``ingest.fit_setup.fit_record``) at 1 kHz and at 10 kHz (its roll rate
  interpolated to 10 kHz), in process;
- `fit.model.solve` on 10⁶ parameter sets against the same formulas in bare numpy;
- start-up: ``rollover --help`` and ``rollover CMD --help`` for every command.

Run: ``.venv/bin/python bench/bench_pipeline.py [--frames N] [--imu N] [--repeats R]
[--work DIR] [--markdown OUT.md]``. The input files are made once in ``--work`` (default
/tmp/rollover-bench) and reused. The machines are noisy: read the ratios.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from bench_ingest import write_logs
from bench_model import random_params
from timing import median_time

ROOT = Path(__file__).resolve().parents[1]
PYTHON = str(ROOT / ".venv" / "bin" / "python")
CLI = str(ROOT / ".venv" / "bin" / "rollover")
COMMANDS = ("table3", "fit", "speed", "estimate", "node", "replay", "model", "ingest",
            "inspect", "synth")


def wall(cmd: list[str], repeats: int) -> float:
    """Median wall time of a process, s (its output discarded; a failure stops the bench)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bare(code: str, path: Path) -> list[str]:
    """A process running a bare-library loop over ``path``."""
    return [PYTHON, "-c", code, str(path)]


BARE_BLF = "import sys, can\nfor m in can.BLFReader(sys.argv[1]): pass"
BARE_ASC = ("import sys, can\nfor m in can.ASCReader(sys.argv[1], relative_timestamp=False): "
            "pass")
BARE_BAG = ("import sys\nfrom pathlib import Path\nfrom rosbags.highlevel import AnyReader\n"
            "from rosbags.typesys import Stores, get_types_from_msg, get_typestore\n"
            "store = get_typestore(Stores.ROS2_KILTED)\n"
            "store.register(get_types_from_msg({frame!r}, 'can_msgs/msg/Frame'))\n"
            "with AnyReader([Path(sys.argv[1])], default_typestore=store) as r:\n"
            "    for c, t, raw in r.messages():\n"
            "        {body}\n")


def imu_bag(path: Path, n: int) -> Path:
    """A rosbag2 MCAP bag of n Imu messages at 1 kHz (rosbags' writer)."""
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    from ingest import ros_types as rt

    if path.exists():
        return path
    store = rt.typestore()
    rates = np.sin(np.arange(n) / 300.0) * 4.0
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/imu/data", rt.IMU, typestore=store)
        for i in range(n):
            t = 1_700_000_000_000_000_000 + i * 1_000_000
            w.write(conn, t, store.serialize_cdr(rt.imu(t, float(rates[i])), rt.IMU))
    return path


def frame_bag(path: Path, n: int) -> Path:
    """A rosbag2 MCAP bag of n can_msgs/Frame RR3K roll-rate frames at 1 kHz."""
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    from ingest import ros_types as rt
    from ingest.synth.writers import RR3K_ID, rr3k_payloads

    if path.exists():
        return path
    store = rt.typestore()
    rates = np.sin(np.arange(n) / 300.0) * 4.0
    payloads = rr3k_payloads(rates, np.zeros(n, np.uint8), np.zeros(n, bool),
                             np.random.default_rng(0))
    frame = store.types[rt.CAN_FRAME]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/from_can_bus", rt.CAN_FRAME, typestore=store)
        for i in range(n):
            t = 1_700_000_000_000_000_000 + i * 1_000_000
            msg = frame(header=rt.header(t, "can0"), id=RR3K_ID, is_rtr=False,
                        is_extended=False, is_error=False, dlc=8,
                        data=np.frombuffer(bytes(payloads[i]), dtype=np.uint8).copy())
            w.write(conn, t, store.serialize_cdr(msg, rt.CAN_FRAME))
    return path


def bare_solve(p: object) -> dict[str, np.ndarray]:
    """The one-segment closed form in bare numpy (MODEL_NOTES.md), no checks."""
    r, k, v0, w0 = p.r_m, p.k_m, p.v0_m_s, p.omega0_rad_s  # type: ignore[attr-defined]
    th0, t1, fs, h1, h2 = (p.theta0_rad, p.t1_s, p.f_s, p.h1_m,  # type: ignore[attr-defined]
                           p.h2_m)  # type: ignore[attr-defined]
    g = p.g_m_s2  # type: ignore[attr-defined]
    a1 = -fs * g
    al1 = g / k**2 * (fs * r - h1)
    dt = (v0 - r * w0) / (r * al1 - a1)
    v2 = v0 + a1 * dt
    a2 = -r * g * h2 / (r**2 + k**2)
    tf = t1 + dt - v2 / a2
    d2 = v0 * t1 + v0 * dt + 0.5 * a1 * dt**2
    df = d2 - v2**2 / (2 * a2)
    th2 = th0 + w0 * (t1 + dt) + 0.5 * al1 * dt**2
    w2 = v2 / r
    thf = th2 - w2**2 / (2 * (a2 / r))
    return {"tf_s": tf, "df_m": df, "thetaf_rad": thf}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--imu", type=int, default=300_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", type=Path, default=Path("/tmp/rollover-bench"))
    ap.add_argument("--markdown", type=Path)
    ns = ap.parse_args()
    rep = ns.repeats
    ns.work.mkdir(parents=True, exist_ok=True)
    logs = {s: ns.work / f"rr3k_{ns.frames}{s}" for s in (".blf", ".asc")}
    if not all(p.exists() for p in logs.values()):
        print(f"writing the {ns.frames}-frame logs ...", file=sys.stderr)
        write_logs(ns.work, ns.frames)
    bag = imu_bag(ns.work / f"imu_{ns.imu}", ns.imu)
    rows: list[tuple[str, str, str, str]] = []

    def row(what: str, ours: float, ref: float | None, ref_name: str) -> None:
        ratio = f"{ours / ref:.2f}×" if ref else "—"
        rows.append((what, f"{ours:.2f} s", f"{ref:.2f} s ({ref_name})" if ref else "—",
                     ratio))
        print(f"{what:<44} {ours:8.2f} s   {ref_name:<28} "
              f"{(ref or float('nan')):8.2f} s   {ratio}", file=sys.stderr, flush=True)

    record = ns.work / "blf.mcap"
    for suffix, code, name in ((".blf", BARE_BLF, "python-can BLFReader"),
                               (".asc", BARE_ASC, "python-can ASCReader")):
        out = ns.work / f"ingest{suffix}.mcap"
        t = wall([CLI, "ingest", str(logs[suffix]), "--dbc", "rr3k", "-o", str(out)], rep)
        row(f"rollover ingest {ns.frames:.0e} frames {suffix}", t,
            wall(bare(code, logs[suffix]), rep), name)
        if suffix == ".blf":
            out.replace(record)
    from ingest.ros_types import CAN_FRAME_MSG

    frames = frame_bag(ns.work / f"frames_{ns.imu}", ns.imu)
    for path, what, extra in ((bag, "Imu", []), (frames, "CAN-frame", ["--dbc", "rr3k"])):
        t = wall([CLI, "ingest", str(path), *extra, "-o", str(ns.work / "bag.mcap")], rep)
        row(f"rollover ingest {ns.imu:.0e} {what} bag", t, wall(bare(BARE_BAG.format(
            frame=CAN_FRAME_MSG, body="r.deserialize(raw, c.msgtype)"), path), rep),
            "AnyReader + deserialize")
        row("  (the same)", t, wall(bare(BARE_BAG.format(frame=CAN_FRAME_MSG, body="pass"),
                                         path), rep), "AnyReader, no deserialize")

    from rosbags.highlevel import AnyReader

    from ingest import mcap_record
    from ingest import ros_types as rt
    from ingest.bag import read_bag

    def raw_iteration(path: Path) -> None:
        with AnyReader([path], default_typestore=rt.typestore()) as reader:
            for _ in reader.messages():
                pass

    row(f"read_bag {ns.imu:.0e} Imu (in process)", median_time(lambda: read_bag(bag), rep),
        median_time(lambda: raw_iteration(bag), rep), "AnyReader, no deserialize")
    from ingest.signal_map import load_signal_map

    rr3k = load_signal_map(None, "rr3k")
    row(f"read_bag {ns.imu:.0e} CAN frames (in process)",
        median_time(lambda: read_bag(frames, signal_map=rr3k), rep),
        median_time(lambda: raw_iteration(frames), rep), "AnyReader, no deserialize")
    from ingest.fit_setup import fit_record
    from ingest.mcap_record import read_record

    n = read_record(record).roll_rate.t_s.size  # type: ignore[union-attr]
    cols = median_time(lambda: read_record(record), rep)
    real = mcap_record._read_columns
    mcap_record._read_columns = lambda *_: None
    msgs = median_time(lambda: read_record(record), rep)
    mcap_record._read_columns = real
    rows.append(("read_record (columns)", f"{n / cols / 1e6:.1f} M samples/s", "", ""))
    rows.append(("read_record (messages, in bulk)", f"{n / msgs / 1e6:.1f} M samples/s", "",
                 ""))
    print(f"read_record: {n / cols / 1e6:.1f} M samples/s (columns), "
          f"{n / msgs / 1e6:.1f} M (messages)", file=sys.stderr)

    s1 = read_record(ROOT / "bags" / "S1.mcap")
    rate = s1.roll_rate
    assert rate is not None
    t10 = np.arange(rate.t_s[0], rate.t_s[-1], 1e-4)
    from ingest.record import Channel

    fast = s1.with_channels({**s1.channels(), "roll_rate": Channel(
        t_s=t10, values=np.interp(t10, rate.t_s, rate.values), unit=rate.unit,
        source=rate.source + " (interpolated to 10 kHz)")})
    f1 = median_time(lambda: fit_record(s1), rep)
    f10 = median_time(lambda: fit_record(fast), rep)
    row("fit S1 at 10 kHz", f10, f1, "at 1 kHz")

    from fit.model import solve

    params = random_params(1_000_000)
    ours_sol = solve(params, invalid="mask")
    ref = bare_solve(params)
    ok = ours_sol.valid
    for key, value in ref.items():
        assert np.allclose(getattr(ours_sol, key)[ok], value[ok], rtol=1e-9), key
    ts = median_time(lambda: solve(params, invalid="mask"), rep)
    tb = median_time(lambda: bare_solve(params), rep)
    row("solve 1e6 sets", ts, tb, "bare numpy formulas")
    rows.append(("  solve rate", f"{1e6 / ts / 1e6:.1f} M sets/s", f"{1e6 / tb / 1e6:.1f} M",
                 ""))

    for cmd in ("", *COMMANDS):
        args = [CLI, *([cmd] if cmd else []), "--help"]
        t = wall(args, rep)
        rows.append((f"start-up: rollover {cmd} --help".replace("  ", " "), f"{t:.2f} s", "",
                     ""))
        print(f"start-up rollover {cmd} --help: {t:.2f} s", file=sys.stderr)

    table = ["| what | ours | bare library | ratio |", "|---|---|---|---|"]
    table += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    text = "\n".join(table) + "\n"
    print(text)
    if ns.markdown:
        ns.markdown.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
