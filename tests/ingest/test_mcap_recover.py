"""MCAP files cut off while being written: read up to the cut, with a warning; refused where
no whole message came before it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from rosbags.rosbag2.enums import StoragePlugin

from ingest.bag import read_bag
from ingest.errors import CorruptInputError
from ingest.mcap_recover import cut_off, recover
from tests.ingest.test_bags import N, write_bag2


def _small_chunks(src: Path, dst: Path) -> None:
    """``src`` written again in chunks of 4 kB (a logger's file of many chunks)."""
    with src.open("rb") as fh, dst.open("wb") as out:
        reader = make_reader(fh)
        writer = Writer(out, chunk_size=4096, compression=CompressionType.ZSTD)
        header = reader.get_header()
        writer.start(header.profile, header.library)
        summary = reader.get_summary()
        assert summary is not None
        schemas = {i: writer.register_schema(s.name, s.encoding, s.data)
                   for i, s in summary.schemas.items()}
        channels = {i: writer.register_channel(c.topic, c.message_encoding,
                                               schemas[c.schema_id], dict(c.metadata))
                    for i, c in summary.channels.items()}
        for _, channel, message in reader.iter_messages(log_time_order=False):
            writer.add_message(channels[channel.id], message.log_time, message.data,
                               message.publish_time)
        writer.finish()  # type: ignore[no-untyped-call]


@pytest.fixture()
def whole(tmp_path: Path) -> tuple[Path, np.ndarray]:
    rates = write_bag2(tmp_path / "bag", StoragePlugin.MCAP)
    path = tmp_path / "whole.mcap"
    _small_chunks(tmp_path / "bag" / "bag.mcap", path)
    return path, rates


def test_a_whole_file_is_not_cut_off(whole: tuple[Path, np.ndarray], tmp_path: Path) -> None:
    path, rates = whole
    assert not cut_off(path)
    assert read_bag(path).channels["roll_rate"].values.tolist() == rates.tolist()
    (tmp_path / "text.mcap").write_text("not an MCAP file")
    assert not cut_off(tmp_path / "text.mcap") and not cut_off(tmp_path / "absent.mcap")


@pytest.mark.parametrize("keep", [0.3, 0.6, 0.99])
def test_a_cut_off_file_is_read_up_to_the_cut(whole: tuple[Path, np.ndarray],
                                              tmp_path: Path, keep: float) -> None:
    path, rates = whole
    cut = tmp_path / "cut.mcap"
    data = path.read_bytes()
    cut.write_bytes(data[: int(keep * len(data))])
    assert cut_off(cut)
    part = read_bag(cut)
    rr = part.channels["roll_rate"]
    # the whole chunks before the cut, and nothing else: a prefix of what was written (all
    # of it where the cut is in the summary after the data)
    assert 0 < rr.values.size <= N and (rr.values.size < N) == (keep < 0.9)
    assert rr.values.tolist() == rates[: rr.values.size].tolist()
    lost = part.warnings[0]
    assert lost.startswith(f"{cut}: the MCAP file ends early (cut off while it was written?)")
    assert f"of {cut.stat().st_size} bytes; what was recorded after them is lost" in lost
    # every name is the file's, none the temporary copy's
    assert rr.source.startswith(f"{cut}: /imu/data") and part.source == str(cut)
    assert all("rollover-recovered-" not in w for w in part.warnings)


def test_a_file_cut_before_its_first_whole_message_is_refused(
        whole: tuple[Path, np.ndarray], tmp_path: Path) -> None:
    path, _ = whole
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:200])  # the header, part of the first chunk
    with pytest.raises(CorruptInputError, match=r"cut.mcap: the MCAP file ends early \(cut "
                                                r"off while it was written\?\) and holds no "
                                                "whole message before the cut"):
        read_bag(cut)


def test_recover_counts_what_it_kept(whole: tuple[Path, np.ndarray], tmp_path: Path) -> None:
    path, _ = whole
    data = path.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    kept = recover(tmp_path / "cut.mcap", tmp_path / "out.mcap")
    with (tmp_path / "out.mcap").open("rb") as fh:
        messages = list(make_reader(fh).iter_messages())
    assert kept.messages == len(messages) > 0
    assert kept.last_log_ns == max(m.log_time for _, _, m in messages)
    assert 0 < kept.read_bytes <= kept.size_bytes == len(data) // 2


def test_a_cut_off_rosbag2_file_written_by_ros2_is_recovered(tmp_path: Path) -> None:
    # rosbag2_cpp's own MCAP writer (../shared/realdata/): cut in its summary, every message
    # is kept byte for byte; cut inside its one chunk, none is whole
    from tests.ingest.test_realdata import REALDATA

    path = (REALDATA / "bags" / "rosbag2_test_resources" / "rosbag2_tests" / "resources" /
            "mcap" / "cdr_test" / "cdr_test_0.mcap")
    data = path.read_bytes()
    with path.open("rb") as fh:
        whole = [(c.topic, m.log_time, m.data) for _, c, m in make_reader(fh).iter_messages()]
    (tmp_path / "late.mcap").write_bytes(data[: len(data) * 2 // 3])
    kept = recover(tmp_path / "late.mcap", tmp_path / "out.mcap")
    with (tmp_path / "out.mcap").open("rb") as fh:
        got = [(c.topic, m.log_time, m.data) for _, c, m in make_reader(fh).iter_messages()]
    assert kept.messages == len(whole) == 7 and got == whole and kept.library == "libmcap 0.8.0"
    (tmp_path / "early.mcap").write_bytes(data[: len(data) // 3])
    with pytest.raises(CorruptInputError, match="holds no whole message before the cut"):
        recover(tmp_path / "early.mcap", tmp_path / "out2.mcap")
