"""rollover_ros.commands.ros_cmd: what ``rollover node --from-record`` tells the node (no
node, no middleware)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tests.rollover_ros.helpers import BAGS


def test_from_record_tells_the_node_the_sensor_range_the_record_flags() -> None:
    # A1's OxTS sensor clips at ±327.67 deg/s (bags/README.md); told that range, the node's
    # estimator finds the samples the record flags clipped, and no others, and takes them
    # as bounds as `rollover estimate` does (a test record's flags do not go over the wire)
    from fit.model.units import deg_to_rad
    from fit.online import OnlineEstimator
    from ingest.mcap_record import read_record
    from ingest.record import SampleFlag
    from ingest.replay import record_config
    from rollover_ros.commands.ros_cmd import record_parameters

    params = record_parameters(str(BAGS / "A1.mcap"))
    assert params["clip_limit_deg_s"] == pytest.approx(327.67, abs=0.005)
    assert "clip_limit_deg_s" not in record_parameters(str(BAGS / "S3.mcap"))
    record = read_record(BAGS / "A1.mcap")
    rate = record.roll_rate
    assert rate is not None
    flagged = (rate.flags & SampleFlag.CLIPPED) != 0
    assert flagged.sum() > 100
    told = OnlineEstimator(replace(record_config(record),
                                   clip_rad_s=deg_to_rad(params["clip_limit_deg_s"])))
    finite = np.isfinite(rate.values)
    for t, value in zip(rate.t_s[finite].tolist(), rate.values[finite].tolist(), strict=True):
        told.push_roll_rate(t, value)
    assert (told.counters.clipped, told.counters.stuck) == (int(flagged[finite].sum()), 0)
