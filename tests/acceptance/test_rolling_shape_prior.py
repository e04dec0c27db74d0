"""The rolling shape's prior, the settling after the roll and the share that rests on a face
in `fit.online.Tuning` are the ones `bench/rolling_shape.py` finds on the physics
development split (so a change to the physics generator that moves them fails here, and
they are recalibrated rather than left stale)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from fit.online import Tuning

ROOT = Path(__file__).resolve().parents[2]


def test_the_shape_prior_the_settling_and_the_faces_are_the_development_splits() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "rolling_shape.py")],
                         capture_output=True, text=True, check=True, timeout=300).stdout
    found = re.search(r"prior: shape_median = ([0-9.]+), shape_sd_log = ([0-9.]+)", out)
    assert found is not None, out
    tu = Tuning()
    assert float(found.group(1)) == round(tu.shape_median, 2)
    assert float(found.group(2)) == round(tu.shape_sd_log, 2)
    settle = re.search(r"settle_sd_rad = ([0-9.]+) .*settle_sd_m = ([0-9.]+)", out)
    assert settle is not None, out
    assert float(settle.group(1)) == round(tu.settle_sd_rad, 2)
    assert float(settle.group(2)) == round(tu.settle_sd_m, 2)
    face = re.search(r"rest_on_face = ([0-9.]+)", out)
    assert face is not None, out
    assert float(face.group(1)) == round(tu.rest_on_face, 3)
