"""Test records from the rigid-body physics rollovers (`ingest.synth.physics`), SYNTHETIC.

One physics test is a seed: the case drawn from it, the engine's run, and what each
instrument recorded of it (`ingest.synth.instruments`, as for the bags): a 1 kHz roll-rate
sensor (RR3K layout: 0.1 deg/s steps, 1 deg/s noise), 6 video positions, quarter-roll video
roll angles, roll angles digitised every 0.1 s, GPS before trip. Its records, one per input
kind (`KINDS`), are made in memory (`physics_record`) or as files read back by our ingest
path (`write_physics_tests`, behind ``rollover synth --physics``); the same samples either
way. Roll initiation, first contact and the trip state are given in the records, as a
test's video analysis would give them; the truth (first contact, peak, rest, df, θf) goes
to a separate file that nothing estimating reads.

The splits: `DEV_SEEDS` to develop and calibrate on, `CHECK_SEEDS` to check a choice made on
them against tests it was not made on, `EVAL_SEEDS` for the numbers we report, fixed before
any of their results were looked at, and `FRESH_SEEDS`, a second evaluation split whose
tests no choice was made with in view of any evaluation numbers (`SPLITS`).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fit.model.units import deg_to_rad, m_s_to_mph, m_to_ft, rad_to_deg, rad_to_rolls
from fit.model.vehicle import Vehicle
from ingest.cfc import cfc_filter
from ingest.errors import IngestError
from ingest.record import Channel, RollInitiation, SampleFlag, TestRecord
from ingest.synth import instruments as ins
from ingest.synth import writers as wr
from ingest.synth.motion import Motion
from ingest.synth.physics import Branch, Case, Run, draw_case, motion, simulate

GENERATOR = "rollover synth --physics"
GENERATOR_VERSION = "3"
NOTE = ("SYNTHETIC (physics engine): a 2-D vehicle cross-section tumbling under pymunk "
        "(Chipmunk2D) with Coulomb friction and restitution, sampled by made-up instruments. "
        "Not measured data, and not made from the pseudo-cylindrical model.")
KINDS = ("rate", "video", "digitised")
"""The input kinds: 1 kHz roll-rate sensor + 6 video positions; quarter-roll video angles +
6 video positions; digitised roll angles (0.1 s, 2° reading error) and positions."""
FAULT_KINDS = ("clipped", "dead", "clipped-only")
"""Input kinds whose roll-rate sensor fails, with the 6 video positions and quarter-roll
video angles beside it (but ``clipped-only``): its range is `CLIP_SHARE` of the test's
largest roll rate, the samples beyond flagged clipped; or it dies at `DEAD_AT` of the rest
time, its last value repeated and flagged stuck from then on. In memory only
(`physics_record`)."""
LIVE_AT_REST = ("rate", "clipped", "clipped-only")
"""The kinds whose roll-rate sensor still measures when the vehicle comes to rest (θf at
rest is then held to the integrated total, not to the quarter roll of the video angles)."""
CLIP_SHARE = 0.7
DEAD_AT = 0.5
DEV_SEEDS = range(1000, 1040)
EVAL_SEEDS = range(2000, 2040)
CHECK_SEEDS = range(3000, 3040)
FRESH_SEEDS = range(4000, 4040)
SPLITS = {"dev": DEV_SEEDS, "check": CHECK_SEEDS, "eval": EVAL_SEEDS, "fresh": FRESH_SEEDS}
"""The splits by name."""
MIN_ROLLS = 1.0
"""A drawn case is kept if the vehicle rolls at least this much after roll initiation (else
the next draw of the same seed's generator): Table 3's tests roll 1.6–7 times."""
MAX_REST_S = 15.0
CLOCK_BASE_S = 1700000000.0
"""POSIX time of roll initiation of seed 0 (2023-11-14); one hour apart per seed."""


@dataclass(frozen=True)
class PhysicsTest:
    """One physics test: its case, the engine's run, the motion on the fine grid, and the
    instruments' samples (times from roll initiation, SI, roll direction +)."""

    seed: int
    test_id: str
    case: Case
    run: Run
    motion: Motion
    roll_rate: ins.Series
    positions: ins.Series
    video_angles: ins.Series
    digitised_angles: ins.Series
    digitised_positions: ins.Series
    gps: ins.Series
    gps_fix: np.ndarray
    peak_s: float

    @property
    def truth(self) -> dict[str, Any]:
        """The numbers nothing estimating reads: events, totals, the case (SI)."""
        return {
            "note": NOTE, "generator": GENERATOR, "generator_version": GENERATOR_VERSION,
            "seed": self.seed, "test_id": self.test_id, "case": asdict(self.case),
            "first_contact_s": self.run.first_contact_s, "peak_s": self.peak_s,
            "rest_s": self.run.rest_s, "df_m": float(self.run.d_m[-1]),
            "thetaf_rad": float(self.run.theta_rad[-1]),
            "impacts_s": [round(float(x), 4) for x in self.run.impacts_s],
        }


def physics_test(seed: int) -> PhysicsTest:
    """The physics test of ``seed`` (deterministic)."""
    rng = np.random.default_rng(seed)
    case, run, _ = _accepted_run(rng)
    m = motion(run)
    rate = ins.roll_rate_sensor(m, rng)
    lsb = deg_to_rad(0.1)
    rate = ins.Series(rate.t_s, np.round(rate.values / lsb) * lsb)  # RR3K quantisation
    after = run.t_s >= 0
    smooth = cfc_filter(run.omega_rad_s, float(np.diff(run.t_s[:2])[0]), 60.0)
    peak = float(run.t_s[after][np.argmax(smooth[after])])
    gps, fix = ins.gps_speed(m, rng, end_s=-1.0)
    return PhysicsTest(
        seed=seed, test_id=f"P{seed}", case=case, run=run, motion=m, roll_rate=rate,
        positions=ins.video_positions(m, rng, 6), video_angles=ins.video_roll_angles(m, rng),
        digitised_angles=ins.digitized(m, rng, "roll_angle", 0.1, deg_to_rad(2.0)),
        digitised_positions=ins.digitized(m, rng, "distance", 0.25, 0.1),
        gps=gps, gps_fix=fix, peak_s=peak)


def _accepted_run(rng: np.random.Generator) -> tuple[Case, Run, Mapping[str, Any]]:
    """The first case drawn from ``rng`` whose run rolls at least `MIN_ROLLS` and rests by
    `MAX_REST_S`; its run; and the generator's state just before that run."""
    while True:
        case = draw_case(rng)
        state = rng.bit_generator.state
        run = simulate(case, rng)
        rolled = float(run.theta_rad[-1] - run.theta_rad[0]) / (2 * np.pi)
        if rolled >= MIN_ROLLS and run.rest_s <= MAX_REST_S:
            return case, run, state


def other_future(seed: int, from_s: float, future: int, perturb_rel: float = 0.0) -> Run:
    """The run of ``seed``'s test with the same case and the same motion up to ``from_s`` s
    after roll initiation, and from then on other draws of the friction scatter between
    contacts (`ingest.synth.physics.FRICTION_SCATTER`; ``future`` numbers them), with the
    roll rate and the sideways speed then each off by a relative ``perturb_rel`` (SD): what
    the rest of the roll could as well have been, given everything about the vehicle and
    (to that much) its state then. Its rest may come after `MAX_REST_S`."""
    rng = np.random.default_rng(seed)
    case, _, state = _accepted_run(rng)
    again = np.random.default_rng(seed)
    again.bit_generator.state = state
    return simulate(case, again, Branch(from_s, np.random.default_rng((seed, future)),
                                        perturb_rel))


def _trip(test: PhysicsTest) -> RollInitiation:
    c = test.case
    return RollInitiation(t_s=0.0, speed_m_s=c.v0_m_s, roll_rate_rad_s=c.omega0_rad_s,
                          roll_angle_rad=c.theta0_rad)


def physics_record(test: PhysicsTest, kind: str) -> TestRecord:
    """The record of one input kind (`KINDS`, `FAULT_KINDS`) of a physics test, in memory,
    times from roll initiation.

    Raises:
        IngestError: an unknown kind.
    """
    if kind not in KINDS + FAULT_KINDS:
        raise IngestError(f"unknown input kind {kind!r}; one of "
                          f"{', '.join(KINDS + FAULT_KINDS)}")
    ch: dict[str, Channel] = {}
    if kind in ("rate", *FAULT_KINDS):
        ch["roll_rate"] = _sensor(test, kind)
    if kind in ("video", "clipped", "dead"):
        ch["roll_angle"] = _channel(test.video_angles, "rad", "physics: quarter-roll video angles")
    if kind == "digitised":
        ch["roll_angle"] = _channel(test.digitised_angles, "rad", "physics: digitised roll angles")
        ch["distance"] = _channel(test.digitised_positions, "m", "physics: digitised positions")
    else:
        ch["distance"] = _channel(test.positions, "m", "physics: video positions")
    pre = test.gps.t_s < 0
    ch["gps_speed"] = Channel(test.gps.t_s[pre], test.gps.values[pre], "m/s", "physics: GPS")
    record = TestRecord(
        test_id=f"{test.test_id}-{kind}",
        vehicle=Vehicle(test.case.r_m, test.case.k_m, name="physics cross-section"),
        surface=test.case.surface, source=GENERATOR, synthetic=True,
        provenance={"note": NOTE, "generator": GENERATOR,
                    "generator_version": GENERATOR_VERSION, "seed": str(test.seed)},
        roll_initiation=_trip(test), first_contact_s=test.run.first_contact_s,
        rest_distance_m=float(test.run.d_m[-1]), total_roll_rad=float(test.run.theta_rad[-1]))
    return record.with_channels(ch)


def _sensor(test: PhysicsTest, kind: str) -> Channel:
    """The roll-rate sensor's channel: whole (``rate``), or failing as `FAULT_KINDS` says."""
    t, w = test.roll_rate.t_s, test.roll_rate.values.copy()
    flags = np.zeros(t.size, np.uint8)
    source = "physics: 1 kHz roll-rate sensor"
    if kind in ("clipped", "clipped-only"):
        limit = CLIP_SHARE * float(np.max(np.abs(w[t >= 0])))
        beyond = np.abs(w) >= limit
        w[beyond] = np.sign(w[beyond]) * limit
        flags[beyond] = SampleFlag.CLIPPED
        source += f", range ±{rad_to_deg(limit):.0f} deg/s"
    elif kind == "dead":
        dead = t >= DEAD_AT * test.run.rest_s
        w[dead] = w[np.argmax(dead) - 1]
        flags[dead] = SampleFlag.STUCK
        source += f", dead from {DEAD_AT * test.run.rest_s:.2f} s"
    return Channel(t, w, "rad/s", source, flags)


def _channel(series: ins.Series, unit: str, source: str) -> Channel:
    return Channel(series.t_s, series.values, unit, source, error_sd=series.error_sd)


def _yaml(test: PhysicsTest, origin_s: float, errors: dict[str, float]) -> dict[str, Any]:
    c = test.case
    return {
        "test_id": test.test_id,
        "vehicle": {"name": "physics cross-section", "r_ft": round(m_to_ft(c.r_m), 4),
                    "k_ft": round(m_to_ft(c.k_m), 4)},
        "surface": c.surface, "source": GENERATOR, "synthetic": True,
        "provenance": {"note": NOTE, "generator": GENERATOR,
                       "generator_version": GENERATOR_VERSION, "seed": str(test.seed)},
        "clock_origin_s": origin_s,
        "roll_initiation": {"t_s": 0.0, "speed_mph": round(m_s_to_mph(c.v0_m_s), 3),
                            "roll_rate_deg_s": round(rad_to_deg(c.omega0_rad_s), 2),
                            "roll_angle_rolls": round(rad_to_rolls(c.theta0_rad), 5)},
        "first_contact_s": round(test.run.first_contact_s, 4),
        "rest_distance_ft": round(m_to_ft(float(test.run.d_m[-1])), 2),
        "total_roll_rolls": round(rad_to_rolls(float(test.run.theta_rad[-1])), 4),
        "errors": errors,
    }


def _write_folder(folder: Path, test: PhysicsTest, kind: str, origin_s: float) -> None:
    folder.mkdir(parents=True)
    pos = test.digitised_positions if kind == "digitised" else test.positions
    ang = {"rate": None, "video": test.video_angles, "digitised": test.digitised_angles}[kind]
    errors = wr.stated_errors(pos.error_sd, None if ang is None else ang.error_sd)
    meta = _yaml(test, origin_s if kind == "rate" else 0.0, errors)
    if kind == "rate":  # the test of the CAN log beside the folder: its DBC
        meta["dbc"] = "rr3k"
    wr.write_yaml(folder / "test.yaml", meta)
    wr.write_csv(folder / "position.csv", "t_s,distance_ft", pos.t_s, m_to_ft(pos.values), 2)
    if ang is not None:
        wr.write_csv(folder / "roll_angle.csv", "t_s,roll_angle_deg", ang.t_s,
                     rad_to_deg(ang.values), 2)


def write_physics_tests(out: str | Path, seeds: range,
                        step: Callable[[str], object] | None = None) -> list[Path]:
    """Write each seed's test under ``out``: ``P<seed>/`` with ``can.log`` (RR3K frames, 1 kHz,
    absolute time), ``gps.nmea`` (before trip) and one video-analysis folder per input kind
    (``rate/``: test.yaml and positions, to go with the CAN log; ``video/``, ``digitised/``),
    the records our ingest path makes of them (``P<seed>-<kind>.mcap``) and the truth
    (``truth/P<seed>.json``). Each test is written to a temporary folder and renamed;
    ``step(test_id)`` is called as each is done (progress). Returns the record paths.

    Raises:
        IngestError: our own ingest path rejecting the files.
    """
    from ingest.mcap_record import write_record
    from ingest.readers import IngestOptions, read_inputs

    out = Path(out)
    (out / "truth").mkdir(parents=True, exist_ok=True)
    records: list[Path] = []
    for seed in seeds:
        test = physics_test(seed)
        origin = CLOCK_BASE_S + 3600.0 * seed
        tmp = out / f".{test.test_id}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        rr = test.roll_rate
        payloads = wr.rr3k_payloads(rr.values, np.zeros(rr.t_s.size, np.uint8),
                                    np.zeros(rr.t_s.size, bool), np.random.default_rng(seed))
        wr.write_can_log(tmp / "can.log", wr.can_messages(rr.t_s + origin, wr.RR3K_ID,
                                                          payloads))
        wr.write_nmea(tmp / "gps.nmea", test.gps.t_s + origin, test.gps.values, test.gps_fix)
        for kind in KINDS:
            _write_folder(tmp / kind, test, kind, origin)
        final = out / test.test_id
        shutil.rmtree(final, ignore_errors=True)
        tmp.rename(final)
        for kind in KINDS:
            inputs = ([final / "can.log", final / "gps.nmea"] if kind == "rate" else []) \
                + [final / kind]
            record = read_inputs(inputs, IngestOptions(dbc="rr3k" if kind == "rate" else None))
            path = out / f"{test.test_id}-{kind}.mcap"
            write_record(record, path)
            records.append(path)
        (out / "truth" / f"{test.test_id}.json").write_text(
            json.dumps(test.truth, indent=1) + "\n", encoding="utf-8")
        if step is not None:
            step(test.test_id)
    return records
