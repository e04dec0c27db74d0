"""The bulk BLF reader gives exactly what python-can's BLFReader gives, or hands over."""

from __future__ import annotations

from pathlib import Path

import can
import numpy as np
import pytest

from ingest import blf_bulk
from ingest.blf_bulk import read_blf_frames
from ingest.can_frames import FrameCollector, Frames, read_can_log
from tests.ingest.helpers import write_log

REAL = Path(__file__).resolve().parents[2].parent / "shared" / "realdata" / "can"
BAGS = Path(__file__).resolve().parents[2] / "bags"


def python_can(path: Path) -> Frames:
    collector = FrameCollector(str(path))
    with can.BLFReader(str(path)) as reader:
        collector.extend(reader)
    return collector.frames()


def assert_same(bulk: Frames | None, ref: Frames) -> None:
    assert bulk is not None
    for name in ("t_s", "arbitration_id", "is_extended", "dlc", "data"):
        np.testing.assert_array_equal(getattr(bulk, name), getattr(ref, name), err_msg=name)
    assert (bulk.error_frames, bulk.remote_frames, bulk.fd_frames) == (
        ref.error_frames, ref.remote_frames, ref.fd_frames)


def mixed(n: int) -> list[can.Message]:
    """Runs of one layout broken by others: standard and extended ids, short frames, remote
    and error frames; stamps from 2023 in irregular steps."""
    rng = np.random.default_rng(4)
    out = []
    t = 1_700_000_000.0
    for i in range(n):
        t += float(rng.uniform(1e-4, 2e-3))
        kind = i % 97
        if kind == 13:
            out.append(can.Message(timestamp=t, arbitration_id=0x7FF, is_remote_frame=True,
                                   dlc=8))
        elif kind == 50:
            out.append(can.Message(timestamp=t, is_error_frame=True, arbitration_id=0x1,
                                   data=b""))
        else:
            dlc = 8 if i % 5 else int(rng.integers(0, 8))
            out.append(can.Message(timestamp=t, arbitration_id=int(rng.integers(0, 0x7FF)) if
                                   i % 3 else 0x18FF1234, is_extended_id=not i % 3,
                                   data=bytes(rng.integers(0, 256, dlc, dtype=np.uint8))))
    return out


@pytest.mark.parametrize("path", [REAL / "test_CanMessage.blf", BAGS / "S0" / "can.blf",
                                  BAGS / "A1" / "can.blf"], ids=lambda p: p.parent.name + p.name)
def test_real_and_bundled_logs_read_as_python_can_reads_them(path: Path) -> None:
    assert_same(read_blf_frames(path), python_can(path))


def test_mixed_log_across_containers_and_batches(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    path = write_log(tmp_path / "mixed.blf", mixed(30_000))
    ref = python_can(path)
    assert ref.remote_frames > 0 and ref.error_frames > 0 and ref.is_extended.any()
    assert (ref.dlc < 8).any()
    assert_same(read_blf_frames(path), ref)
    # batches smaller than a container: objects cut at every batch end are carried over
    monkeypatch.setattr(blf_bulk, "BATCH_BYTES", 1000)
    assert_same(read_blf_frames(path), ref)


def test_can_fd_logs_are_left_to_python_can(tmp_path: Path) -> None:
    assert read_blf_frames(REAL / "test_CanFdMessage64.blf") is None
    msgs = [can.Message(timestamp=1.0 + i, arbitration_id=5, is_fd=True, data=bytes(range(12)))
            for i in range(3)]
    path = write_log(tmp_path / "fd.blf", msgs)
    assert read_blf_frames(path) is None
    frames = read_can_log(path)  # read through python-can instead
    assert frames.fd_frames == 3 and frames.data.shape == (3, 64)


def test_a_damaged_container_is_left_to_python_can(tmp_path: Path) -> None:
    path = write_log(tmp_path / "ok.blf", mixed(5000))
    raw = bytearray(path.read_bytes())
    raw[400:420] = b"\xff" * 20  # inside the first zlib container
    bad = tmp_path / "bad.blf"
    bad.write_bytes(bytes(raw))
    assert read_blf_frames(bad) is None
