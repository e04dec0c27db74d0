"""Synthetic test records in memory (no files): for checks of the fitter on data it was not
built on, and for the coverage check of its intervals. SYNTHETIC, like everything in
`ingest.synth`."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from fit.inference.uncertainty import InputUncertainty
from fit.model import RolloverParams, Solution, solve
from fit.model.units import deg_to_rad
from fit.model.vehicle import Vehicle
from ingest.record import Channel, RollInitiation, TestRecord
from ingest.synth import instruments as ins
from ingest.synth.motion import true_motion

Measurement = InputUncertainty
"""The errors with which the given inputs and totals are 'measured': the same as the fitter's
bootstrap assumes (`fit.inference.uncertainty.InputUncertainty`), so that its intervals can be
checked."""


def random_params(rng: np.random.Generator, g_m_s2: float = 9.80665) -> RolloverParams:
    """A parameter set drawn from ranges like those of Table 3 (valid for the model)."""
    while True:
        params = RolloverParams(
            r_m=rng.uniform(0.95, 1.17), k_m=rng.uniform(0.61, 0.70),
            v0_m_s=rng.uniform(13.0, 26.0), omega0_rad_s=deg_to_rad(rng.uniform(80, 400)),
            theta0_rad=deg_to_rad(rng.uniform(45, 90)), t1_s=rng.uniform(0.05, 0.45),
            f_s=rng.uniform(0.45, 1.5), h1_m=rng.uniform(0.1, 0.85), h2_m=rng.uniform(0.28, 0.6),
            g_m_s2=g_m_s2)
        sol = solve(params, invalid="mask")
        if bool(sol.valid) and float(sol.t2_s) - float(sol.t1_s) > 0.25:
            return params


def synthetic_record(sol: Solution, rng: np.random.Generator, *, rotation: str = "rate",
                     positions: int = 6,
                     measured: InputUncertainty | None = InputUncertainty(),
                     test_id: str = "SYN") -> TestRecord:
    """A record of one synthetic test: the true motion of ``sol`` (impacts, plateau), a
    1 kHz roll-rate sensor, video roll angles at quarter rolls or roll angles digitised from a
    graph every 0.1 s with 2° of reading error, as O5, O6 and T6, or a roll-rate sensor that
    dies at a random time between first contact and the end of sliding, with quarter-roll
    video angles throughout, as A8 (``rotation``: "rate", "angles", "digitised", "dead-rate",
    "none"),
    ``positions`` video positions, and the given inputs and totals measured with the errors of
    ``measured`` (None: exact). Times from roll initiation."""
    m = true_motion(sol, rng)
    channels: dict[str, Channel] = {}
    if rotation == "rate":
        rr = ins.roll_rate_sensor(m, rng)
        channels["roll_rate"] = Channel(rr.t_s, rr.values, "rad/s", "synthetic 1 kHz sensor")
    elif rotation == "angles":
        ang = ins.video_roll_angles(m, rng)
        channels["roll_angle"] = Channel(ang.t_s, ang.values, "rad", "synthetic video angles")
    elif rotation == "digitised":
        dig = ins.digitized(m, rng, "roll_angle", 0.1, deg_to_rad(2.0))
        channels["roll_angle"] = Channel(dig.t_s, dig.values, "rad", "synthetic digitised angles")
    elif rotation == "dead-rate":
        rr = ins.roll_rate_sensor(m, rng)
        alive = rr.t_s < rng.uniform(float(sol.t1_s), float(sol.t2_s))
        channels["roll_rate"] = Channel(rr.t_s[alive], rr.values[alive], "rad/s",
                                        "synthetic 1 kHz sensor, dead before the peak")
        ang = ins.video_roll_angles(m, rng)
        channels["roll_angle"] = Channel(ang.t_s, ang.values, "rad", "synthetic video angles")
    if positions:
        pos = ins.video_positions(m, rng, positions)
        channels["distance"] = Channel(pos.t_s, pos.values, "m", "synthetic video positions")
    ms = measured or InputUncertainty(0, 0, 0, 0, 0, 0)
    p = sol.params

    def noisy(x: float, sd: float) -> float:
        return float(x + sd * rng.standard_normal())

    v0 = float(sol.v0_m_s)
    w0 = float(sol.omega0_rad_s)
    record = TestRecord(
        test_id=test_id, vehicle=Vehicle(float(np.asarray(p.r_m)), float(np.asarray(p.k_m)),
                                         name="synthetic"),
        surface="synthetic", source="ingest.synth.quick", synthetic=True,
        provenance={"note": "SYNTHETIC in-memory record"},
        roll_initiation=RollInitiation(
            t_s=0.0, speed_m_s=noisy(v0, ms.v0_rel * v0),
            roll_rate_rad_s=abs(noisy(w0, ms.omega0_rel * w0)),
            roll_angle_rad=noisy(float(sol.theta0_rad), ms.theta0_rad)),
        first_contact_s=abs(noisy(float(sol.t1_s), ms.t1_s)),
        rest_distance_m=noisy(float(m.d_m[-1]), ms.df_m),
        total_roll_rad=noisy(float(m.theta_rad[-1]), ms.thetaf_rad),
    )
    return record.with_channels(channels)


def fresh_tests(seed: int, n: int, *, rotation: str = "rate", positions: int = 0
                ) -> Iterator[tuple[Solution, TestRecord]]:
    """The ``n`` fresh synthetic tests of ``bench/online_eval.py --fresh n --seed seed``, in
    order: random parameters (`random_params`), each run through the model, and its record
    (`synthetic_record`, ``rotation`` and ``positions`` as there; the given inputs and totals
    exact, as the bags' records carry Table 3's numbers), test ids F00, F01, ..."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        sol = solve(random_params(rng))
        yield sol, synthetic_record(sol, rng, rotation=rotation, positions=positions,
                                    measured=None, test_id=f"F{i:02d}")
