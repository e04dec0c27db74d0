"""The sample test data in ``bags/``: for each test of the paper's Table 3, the raw files its
instruments would have recorded (``bags/<ID>/``) and the test record our ingest path makes of
them (``bags/<ID>.mcap``). SYNTHETIC: reconstructed from Table 3, not measured.

Deterministic: fixed seeds, no wall-clock time in any file. The truth (the Table 3 numbers the
motion was made from, and what was done to the data) goes to ``bags/truth/<ID>.json``, apart
from the records; nothing that fits reads it.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2.enums import StoragePlugin

from fit.model import Solution
from fit.model.paper import CITATION, PublishedTest, published_tests
from fit.model.units import deg_to_rad, m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.table3.recompute import reproduce
from ingest.bag_topics import BagTopics
from ingest.errors import IngestError
from ingest.mcap_record import write_record
from ingest.readers import IngestOptions, read_inputs
from ingest.record import TestRecord
from ingest.synth import instruments as ins
from ingest.synth import writers as wr
from ingest.synth.motion import Motion, true_motion
from ingest.synth.plan import PLANS, TestPlan

GENERATOR_VERSION = "2"
SEED_BASE = 20120605
CLOCK_BASE_S = 1306929600.0
"""2011-06-01 12:00 UTC: roll initiation of the first test; one hour apart per test."""
NOTE = ("SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3 of "
        f"{CITATION}, with made-up sensor noise, impacts and instrument faults. Not measured "
        "data; the original time histories are not public.")


@dataclass(frozen=True)
class Generated:
    """What was written for one test."""

    test_id: str
    raw_files: tuple[Path, ...]
    record_path: Path
    truth_path: Path
    ingest_args: tuple[str, ...]
    record: TestRecord


def _test(test_id: str) -> PublishedTest:
    return next(t for t in published_tests() if t.test_id == test_id)


def _truth(test: PublishedTest, sol: Solution, split: float | None, m: Motion, plan: TestPlan,
           seed: int, t_trip: float, extra: dict[str, Any]) -> dict[str, Any]:
    printed = {k: v.value for k, v in test.numbers.items()}
    return {
        "note": NOTE,
        "generator_version": GENERATOR_VERSION,
        "seed": seed,
        "test_id": test.test_id,
        "table3_printed": printed,
        "model": {
            "g_m_s2": sol.g_m_s2, "split_s": split,
            "t1_s": float(sol.t1_s), "t2_s": float(sol.t2_s), "tf_s": float(sol.tf_s),
            "v2_m_s": float(sol.v2_m_s), "omega2_rad_s": float(sol.omega2_rad_s),
            "d2_m": float(sol.d2_m), "df_m": float(sol.df_m),
            "theta2_rad": float(sol.theta2_rad), "thetaf_rad": float(sol.thetaf_rad),
        },
        "motion": {
            "roll_initiation_posix_s": t_trip,
            "impacts_s": [round(float(x), 4) for x in m.impacts_s],
            "final_roll_angle_rad": float(m.theta_rad[-1]),
            "final_distance_m": float(m.d_m[-1]),
        },
        "plan": {k: v for k, v in plan.__dict__.items() if not k.startswith("_")},
        **extra,
    }


def _write_test(test: PublishedTest, plan: TestPlan, folder: Path, index: int
                ) -> tuple[list[Path], tuple[str, ...], dict[str, Any], Solution, Motion,
                           float | None]:
    """Write the raw files of one test into ``folder``; return the files, the ingest
    arguments, facts for the truth file, the model solution, the motion, the split time."""
    seed = SEED_BASE + index
    rng = np.random.default_rng(seed)
    rep = reproduce(test)
    sol = rep.solution
    m = true_motion(sol, rng)
    t_trip = CLOCK_BASE_S + 3600.0 * index
    absolute = plan.sensor is not None or plan.gps is not None
    origin = t_trip if absolute else 0.0
    files: list[Path] = []
    facts: dict[str, Any] = {}
    args: list[str] = []

    if plan.sensor is not None:
        if plan.sensor == "rr3k":
            rr = ins.roll_rate_sensor(m, rng, rate_hz=1000.0)
            status = np.zeros(rr.t_s.size, np.uint8)
            garbage = np.zeros(rr.t_s.size, bool)
            values = rr.values
            if plan.sensor_fails_after_s is not None:
                t_fail = float(sol.t1_s) + plan.sensor_fails_after_s
                failed = rr.t_s >= t_fail
                status[failed] = 3  # SENSOR_FAULT
                garbage = failed & (rr.t_s < t_fail + 0.3)
                values = np.where(failed, 0.0, rr.values)  # garbage, then dead at 0
                facts["sensor_failure_s"] = {"from": float(rr.t_s[failed][0]),
                                             "garbage_until": t_fail + 0.3}
            payloads = wr.rr3k_payloads(values, status, garbage, rng)
            messages = wr.can_messages(rr.t_s + t_trip, wr.RR3K_ID, payloads)
        else:  # OxTS RT: 100 Hz, roll rate clips at ±327.67 deg/s
            rr = ins.roll_rate_sensor(m, rng, rate_hz=100.0, noise_rad_s=deg_to_rad(0.2),
                                      bandwidth_hz=30.0)
            messages = wr.can_messages(rr.t_s + t_trip, wr.OXTS_RATE_ID,
                                       wr.oxts_rate_payloads(rr.values))
            clipped = np.abs(rad_to_deg(rr.values)) >= 327.67
            facts["clipped_s"] = [float(rr.t_s[clipped][0]), float(rr.t_s[clipped][-1])]
            pre = rr.t_s < -1.0  # the GNSS velocity becomes unreliable during tripping
            speed = np.interp(rr.t_s[pre], m.t_s, m.v_m_s) + rng.normal(0, 0.05, pre.sum())
            messages += wr.can_messages(rr.t_s[pre] + t_trip + 0.0005, wr.OXTS_VEL_ID,
                                        wr.oxts_velocity_payloads(speed))
        args += ["--dbc", plan.sensor]
        if plan.can_format in (".blf", ".asc", ".log", ".trc"):
            path = folder / f"can{plan.can_format}"
            wr.write_can_log(path, messages)
            files.append(path)
        elif plan.can_format == "sqlite-bag":
            # the roll-rate sensor's frames, and the vehicle's navigation IMU (±300 deg/s, 100
            # Hz) on /imu/data: the roll rate is read from the CAN frames
            nav = ins.roll_rate_sensor(m, rng, rate_hz=100.0, bandwidth_hz=30.0)
            nav_rate = np.clip(nav.values, -deg_to_rad(300.0), deg_to_rad(300.0))
            gps_series, fix = ins.gps_speed(m, rng)
            path = folder / "bag"
            wr.write_bag(path, StoragePlugin.SQLITE3, frames=messages,
                         imu=(nav.t_s + t_trip, nav_rate),
                         gps=(gps_series.t_s + t_trip, gps_series.values, fix))
            files.append(path)
            args += ["--roll-rate-topic", "/from_can_bus"]
        else:  # mcap-bag: the sensor's driver publishes sensor_msgs/Imu at 1 kHz
            quantised = deg_to_rad(wr.quantise(rad_to_deg(rr.values), 0.1).astype(np.float64)
                                   * 0.1)
            path = folder / "bag"
            wr.write_bag(path, StoragePlugin.MCAP, imu=(rr.t_s + t_trip, quantised),
                         compress=True)
            files.append(path)
    if plan.gps in ("full", "pre-trip"):
        series, fix = ins.gps_speed(m, rng, end_s=-1.0 if plan.gps == "pre-trip" else None)
        path = folder / "gps.nmea"
        wr.write_nmea(path, series.t_s + t_trip, series.values, fix)
        files.append(path)

    # video analysis / digitised graphs: CSVs on the folder's clock (t = 0 at roll initiation)
    pos_sd: float | None = None
    angle_sd: float | None = None
    if plan.digitized:
        angle = ins.digitized(m, rng, "roll_angle", 0.1, deg_to_rad(2.0))
        pos = ins.digitized(m, rng, "distance", 0.25, 0.1)
        wr.write_csv(folder / "roll_angle.csv", "t_s,roll_angle_deg", angle.t_s,
                     rad_to_deg(angle.values), 1)
        wr.write_csv(folder / "position.csv", "t_s,distance_ft", pos.t_s, m_to_ft(pos.values), 2)
        pos_sd, angle_sd = pos.error_sd, angle.error_sd
    if plan.positions:
        pos = ins.video_positions(m, rng, plan.positions)
        wr.write_csv(folder / "position.csv", "t_s,distance_ft", pos.t_s, m_to_ft(pos.values), 2)
        pos_sd = pos.error_sd
    if plan.video_roll_angles:
        angle = ins.video_roll_angles(m, rng)
        wr.write_csv(folder / "roll_angle.csv", "t_s,roll_angle_deg", angle.t_s,
                     rad_to_deg(angle.values), 1)

    trip: dict[str, Any] = {"t_s": 0.0}
    if plan.given_trip_state or plan.given_trip_speed:
        trip["speed_mph"] = round(m_s_to_mph(float(sol.v0_m_s)), 2)
    if plan.given_trip_state:
        trip["roll_rate_deg_s"] = round(rad_to_deg(float(sol.omega0_rad_s)), 1)
        trip["roll_angle_rolls"] = round(rad_to_rolls(float(sol.theta0_rad)), 4)
    yaml_data: dict[str, Any] = {
        "test_id": test.test_id,
        "vehicle": {"name": test.vehicle, "r_ft": test.value("r_ft"), "k_ft": test.value("k_ft")},
        "surface": test.surface.lower(),
        "source": test.source,
        "synthetic": True,
        "provenance": {"note": NOTE, "generator": "rollover synth",
                       "generator_version": GENERATOR_VERSION, "seed": str(seed),
                       "table3_source": CITATION},
        "clock_origin_s": origin,
        "roll_initiation": trip,
        "first_contact_s": round(float(sol.t1_s), 3),
        "rest_distance_ft": round(m_to_ft(float(m.d_m[-1])), 1),
        "total_roll_rolls": round(rad_to_rolls(float(m.theta_rad[-1])), 3),
    }
    if errors := wr.stated_errors(pos_sd, angle_sd):
        yaml_data["errors"] = errors
    wr.write_yaml(folder / "test.yaml", yaml_data)
    files.append(folder)  # the video-analysis folder itself (test.yaml + CSVs)
    split = rep.split_s
    return files, tuple(args), facts, sol, m, split


def generate(out: str | Path = "bags", tests: Sequence[str] | None = None,
             figures: bool = True, step: Callable[[str], object] | None = None
             ) -> list[Generated]:
    """Generate the raw files, records, truth files (and figures) of the given tests (all 12
    by default) under ``out``; ``step(test_id)`` is called as each is written (progress).

    Raises:
        IngestError: an unknown test ID, or our own ingest path rejecting the files.
    """
    out = Path(out)
    wanted = [t.upper() for t in tests] if tests else [p.test_id for p in PLANS]
    plans = {p.test_id: (i, p) for i, p in enumerate(PLANS)}
    unknown = [t for t in wanted if t not in plans]
    if unknown:
        raise IngestError(f"unknown test ID(s) {', '.join(unknown)}; Table 3 has "
                          f"{', '.join(plans)}")
    (out / "truth").mkdir(parents=True, exist_ok=True)
    done = []
    for test_id in wanted:
        index, plan = plans[test_id]
        test = _test(test_id)
        tmp = out / f".{test_id}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        files, args, facts, sol, motion, split = _write_test(test, plan, tmp, index)
        final = out / test_id
        shutil.rmtree(final, ignore_errors=True)
        tmp.rename(final)
        files = [final / f.relative_to(tmp) if f != tmp else final for f in files]
        topics = BagTopics(roll_rate="/from_can_bus") if "--roll-rate-topic" in args \
            else BagTopics()
        record = read_inputs(files, IngestOptions(dbc=plan.sensor, topics=topics))
        record_path = out / f"{test_id}.mcap"
        write_record(record, record_path)
        t_trip = CLOCK_BASE_S + 3600.0 * index
        truth_path = out / "truth" / f"{test_id}.json"
        truth_path.write_text(json.dumps(_truth(test, sol, split, motion, plan,
                                                SEED_BASE + index, t_trip, facts), indent=1)
                              + "\n", encoding="utf-8")
        if figures:
            from ingest.synth.figure import test_figure

            (out / "figures").mkdir(exist_ok=True)
            zero = record.roll_initiation.t_s if record.roll_initiation else t_trip
            test_figure(record, sol, motion, zero, out / "figures" / f"{test_id}.png")
        done.append(Generated(test_id, tuple(files), record_path, truth_path,
                              ("rollover", "ingest", *(str(f) for f in files), *args, "-o",
                               str(record_path)), record))
        if step is not None:
            step(test_id)
    return done


README_HEAD = """\
# Sample test data: the 12 rollovers of Funk et al. (2012), SYNTHETIC

**These data are synthetic.** They are reconstructed from the inputs and fitted parameters
of Table 3 of {citation}. The original time histories of these rollovers are not public. The
averaged motion follows the pseudo-cylindrical model with each test's Table 3 numbers (S0 with
its two-part sliding phase); on top of it the generator adds what real rollovers and real
instruments show: impact bursts in the roll rate about every half roll, a rounded peak,
sensor noise, a 200 Hz anti-alias filter and 1 kHz sampling on CAN, quantisation, a clipping
OxTS-layout sensor (A1), a sensor that fails early (A8), GPS that is meaningless after trip,
a few video positions with a foot or so of error, video roll angles at quarter-roll steps,
digitised graphs at coarse steps.

They are **not** measurements, and fitting them reproduces Table 3 only because they were
made from it. They exist to test and demonstrate the software: the fitter, the node, the
ingest path. Every record says `synthetic: true` and carries the generator version and the
Table 3 source.

- `<ID>/`: the raw files an engineer would have for the test (formats below).
- `<ID>.mcap`: the test record made from them by `rollover ingest` (a rosbag2 MCAP).
- `truth/<ID>.json`: the numbers the data were made from. No fitter reads these.
- `figures/<ID>.png`: the record's channels over the model curves.

Regenerate (deterministic; identical values every time): `rollover synth --out bags`.
Generator version {version}.

| test | instruments and files | ingest command |
|---|---|---|
"""


def write_readme(out: Path, generated: Sequence[Generated]) -> Path:
    """``bags/README.md``: what these data are and are not, and each test's files."""
    rows = []
    root = out.parent
    for g in generated:
        plan = next(p for p in PLANS if p.test_id == g.test_id)
        what = []
        if plan.sensor:
            what.append(f"roll-rate sensor {plan.sensor.upper()} on CAN ({plan.can_format})"
                        + (", fails early" if plan.sensor_fails_after_s else "")
                        + (", clips at ±327.67 deg/s" if plan.sensor == "oxts" else ""))
        if plan.gps:
            what.append({"full": "GPS NMEA 10 Hz", "pre-trip": "GPS NMEA ending before trip",
                         "bag": "GPS in the bag"}[plan.gps])
        if plan.digitized:
            what.append("digitised graphs: roll angle, position")
        if plan.positions:
            what.append(f"{plan.positions} video positions")
        if plan.video_roll_angles:
            what.append("video roll angles")
        cmd = " ".join(str(Path(a).relative_to(root)) if a.startswith(str(out)) else a
                       for a in g.ingest_args)
        rows.append(f"| {g.test_id} | {'; '.join(what)} | `{cmd}` |")
    path = out / "README.md"
    path.write_text(README_HEAD.format(citation=CITATION, version=GENERATOR_VERSION)
                    + "\n".join(rows) + "\n", encoding="utf-8")
    return path
