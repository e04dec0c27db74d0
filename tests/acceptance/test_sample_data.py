"""The synthetic sample data in bags/: complete, labelled, flagged right, and reproducible."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from fit.model.paper import CITATION
from ingest import ros_types as rt
from ingest.mcap_record import read_record
from ingest.record import SampleFlag
from ingest.synth.generate import GENERATOR_VERSION, generate
from ingest.synth.plan import PLANS
from rollover_ros.cli import main

BAGS = Path(__file__).resolve().parents[2] / "bags"
IDS = [p.test_id for p in PLANS]


@pytest.mark.parametrize("test_id", IDS)
def test_every_record_opens_and_is_labelled_synthetic(test_id: str,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    path = BAGS / f"{test_id}.mcap"
    record = read_record(path)
    assert record.test_id == test_id and record.synthetic
    assert record.provenance["generator_version"] == GENERATOR_VERSION
    assert record.provenance["table3_source"] == CITATION
    assert "SYNTHETIC" in record.provenance["note"]
    assert record.roll_initiation is not None and record.first_contact_s is not None
    assert record.rest_distance_m is not None and record.total_roll_rad is not None
    with AnyReader([path], default_typestore=rt.typestore()) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    marks = {t: counts.pop(t) for t in list(counts) if t.startswith("/rollover/")}
    assert counts == {f"/{'gps/speed' if n == 'gps_speed' else n}": ch.t_s.size
                      for n, ch in record.channels().items()}
    assert marks.get("/rollover/events", 0) >= 3  # trip, first contact, peak (and rest)
    assert main(["inspect", str(path)]) == 0
    assert f"test {test_id}  [SYNTHETIC data]" in capsys.readouterr().out
    assert (BAGS / "figures" / f"{test_id}.png").stat().st_size > 10_000


def _truth(test_id: str) -> dict[str, object]:
    data: dict[str, object] = json.loads((BAGS / "truth" / f"{test_id}.json").read_text())
    return data


def test_a1_clipping_is_flagged_over_the_right_time_range() -> None:
    record = read_record(BAGS / "A1.mcap")
    assert record.roll_rate is not None and record.roll_initiation is not None
    t0 = record.roll_initiation.t_s
    runs = record.roll_rate.flag_ranges(SampleFlag.CLIPPED)
    start, end = runs[0][0] - t0, runs[-1][1] - t0
    clipped = _truth("A1")["clipped_s"]
    assert isinstance(clipped, list)
    assert start == pytest.approx(clipped[0], abs=0.011)  # one 100 Hz sample
    assert end == pytest.approx(clipped[1], abs=0.011)
    assert sum(r[2] for r in runs) > 400


def test_a8_failure_is_flagged_from_the_failure_on() -> None:
    record = read_record(BAGS / "A8.mcap")
    assert record.roll_rate is not None and record.roll_initiation is not None
    t0 = record.roll_initiation.t_s
    rate = record.roll_rate
    failure = _truth("A8")["sensor_failure_s"]
    assert isinstance(failure, dict)
    bad = ~rate.usable
    first_bad = float(rate.t_s[bad][0] - t0)
    assert first_bad == pytest.approx(failure["from"], abs=0.0015)
    assert bad[rate.t_s - t0 >= failure["from"]].all()
    assert rate.usable[rate.t_s - t0 < failure["from"] - 0.001].all()
    assert rate.count(SampleFlag.FAULT) == int(bad.sum())


def test_gps_after_trip_is_never_usable() -> None:
    for test_id in IDS:
        record = read_record(BAGS / f"{test_id}.mcap")
        if record.gps_speed is None or record.roll_initiation is None:
            continue
        after = record.gps_speed.t_s >= record.roll_initiation.t_s
        assert not record.gps_speed.usable[after].any(), test_id


def test_bags_is_small() -> None:
    total = sum(p.stat().st_size for p in BAGS.rglob("*") if p.is_file())
    assert total < 20 * 1024 * 1024


def test_regenerating_gives_identical_files_and_values(tmp_path: Path) -> None:
    out = tmp_path / "bags"
    generate(out, figures=False)
    for mine in sorted(p for p in out.rglob("*") if p.is_file()):
        rel = mine.relative_to(out)
        committed = BAGS / rel
        if mine.suffix == ".mcap" and len(rel.parts) == 1:
            a, b = read_record(mine), read_record(committed)
            for name, ch in b.channels().items():
                got = a.channels()[name]
                np.testing.assert_array_equal(got.t_s, ch.t_s, err_msg=f"{rel} {name}")
                np.testing.assert_array_equal(got.values, ch.values, err_msg=f"{rel} {name}")
                np.testing.assert_array_equal(got.flags, ch.flags, err_msg=f"{rel} {name}")
            assert a.roll_initiation is not None and b.roll_initiation is not None
            # the sources name the folder written to; everything else is the same
            assert (replace(a.roll_initiation, source=""), a.first_contact_s,
                    a.rest_distance_m, a.total_roll_rad, a.vehicle, a.provenance) == (
                replace(b.roll_initiation, source=""), b.first_contact_s, b.rest_distance_m,
                b.total_roll_rad, b.vehicle, b.provenance)
        else:
            assert mine.read_bytes() == committed.read_bytes(), rel
