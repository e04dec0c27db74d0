"""How the streaming estimator does on the 12 records in bags/, against the node issue's
criteria (it reads the generator's truth for the true phase times: an evaluation, not a fit).

Run: ``.venv/bin/python bench/online_eval.py``. Prints one row per test:
phase accuracy (samples more than 50 ms from a true phase change), when rolling is declared
relative to the true peak, the prediction errors of df and θf at that moment and the largest
from halfway through the roll on, and how often the 1-σ bands hold the measured values.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fit.model import Phase
from fit.online import estimate_record
from ingest.mcap_record import read_record

BAGS = Path(__file__).resolve().parents[1] / "bags"


def main() -> None:
    """Evaluate every record."""
    print("| test | phase right | rolling declared − true peak | df, θf error then | worst "
          "error from half-time | 1-σ band holds df, θf |")
    print("|---|---|---|---|---|---|")
    for path in sorted(BAGS.glob("*.mcap")):
        rec = read_record(path)
        truth = json.loads((BAGS / "truth" / f"{rec.test_id}.json").read_text())["model"]
        assert rec.roll_initiation is not None
        assert rec.rest_distance_m is not None and rec.total_roll_rad is not None
        t0 = rec.roll_initiation.t_s
        t1, t2, tf = truth["t1_s"], truth["t2_s"], truth["tf_s"]
        ests = estimate_record(rec)
        t = np.array([e.t_s - t0 for e in ests])
        phase = np.array([int(e.phase) for e in ests])
        true_phase = np.select([t < 0, t < t1, t < t2, t < tf], [0, 1, 2, 3], 4)
        far = np.min(np.abs(t[:, None] - np.array([0, t1, t2, tf])[None, :]), axis=1) > 0.05
        acc = float(np.mean(phase[far] == true_phase[far]))
        df, thf = rec.rest_distance_m, rec.total_roll_rad
        at = next((e for e in ests if e.phase >= Phase.ROLLING), None)
        half = [e for e, te in zip(ests, t, strict=True) if te >= 0.5 * tf]
        post = [e for e, te in zip(ests, t, strict=True) if te >= 0 and np.isfinite(e.df_m)]
        worst = max(max(abs(e.df_m / df - 1), abs(e.thetaf_rad / thf - 1)) for e in half)
        band_d = np.mean([abs(e.df_m - df) <= e.df_sd_m for e in post])
        band_t = np.mean([abs(e.thetaf_rad - thf) <= e.thetaf_sd_rad for e in post])
        declared = "never" if at is None else f"{1000 * (at.t_s - t0 - t2):+.0f} ms"
        then = "—" if at is None else (f"{100 * abs(at.df_m / df - 1):.0f} %, "
                                       f"{100 * abs(at.thetaf_rad / thf - 1):.0f} %")
        print(f"| {rec.test_id} | {100 * acc:.1f} % | {declared} | {then} | "
              f"{100 * worst:.0f} % | {100 * band_d:.0f} %, {100 * band_t:.0f} % |")


if __name__ == "__main__":
    main()
