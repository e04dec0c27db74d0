"""The rolling shape's prior in `fit.online.Tuning` is the one `bench/rolling_shape.py` fits
to the physics development split (so a change to the physics generator that moves it fails
here, and the prior is recalibrated rather than left stale)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from fit.online import Tuning

ROOT = Path(__file__).resolve().parents[2]


def test_the_shape_prior_is_the_development_splits() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "rolling_shape.py")],
                         capture_output=True, text=True, check=True, timeout=300).stdout
    found = re.search(r"prior: shape_median = ([0-9.]+), shape_sd_log = ([0-9.]+)", out)
    assert found is not None, out
    tu = Tuning()
    assert float(found.group(1)) == round(tu.shape_median, 2)
    assert float(found.group(2)) == round(tu.shape_sd_log, 2)
