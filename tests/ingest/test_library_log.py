"""What python-can logs while it reads becomes one warning per kind in the record, not a line
of stderr per skipped line (`ingest.library_log`)."""

from __future__ import annotations

import logging
import threading
from pathlib import Path

import pytest

from ingest.can_frames import read_can_log
from ingest.can_stats import describe_frames, frame_stats
from ingest.library_log import library_warnings

BAGS = Path(__file__).resolve().parents[2] / "bags"
CUT_EVERY = 7
"""Every 7th frame line of the sample TRC is cut short, so that TRCReader cannot parse it."""


def _trc_with_cut_lines(tmp_path: Path) -> tuple[Path, int]:
    """The sample TRC with some frame lines cut to their first 12 characters; the number
    cut."""
    lines = (BAGS / "S4" / "can.trc").read_text().split("\n")
    cut = 0
    for i, line in enumerate(lines):
        if i % CUT_EVERY == 0 and line.strip() and not line.startswith(";"):
            lines[i] = line[:12]
            cut += 1
    path = tmp_path / "cut.trc"
    path.write_text("\n".join(lines))
    return path, cut


def test_skipped_lines_are_one_warning_with_their_count(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path, cut = _trc_with_cut_lines(tmp_path)
    frames = read_can_log(path)
    whole = read_can_log(BAGS / "S4" / "can.trc")
    assert len(frames) == len(whole) - cut
    assert whole.reader_warnings == ()
    (said,) = frames.reader_warnings
    assert said.startswith(f"python-can said {cut} times: TRCReader: Failed to parse message")
    assert said.endswith("(the first)")
    assert capsys.readouterr().err == ""


def test_the_cli_lists_them_with_the_records_warnings(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rollover_ros.cli import main

    path, cut = _trc_with_cut_lines(tmp_path)
    out = tmp_path / "r.mcap"
    assert main(["ingest", str(path), "--dbc", "rr3k", "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [f"wrote {out}"]
    assert f"  - {path}: python-can said {cut} times: TRCReader" in captured.out


def test_frame_stats_list_them(tmp_path: Path) -> None:
    path, cut = _trc_with_cut_lines(tmp_path)
    stats = frame_stats(path)
    (said,) = stats.reader_warnings
    assert f"said {cut} times" in said
    assert stats.as_json()["reader_warnings"] == [said]
    assert describe_frames(stats).splitlines()[-1] == f"  ! {said}"


def test_a_gathering_takes_its_own_threads_records_only() -> None:
    log = logging.getLogger("can.test_library_log")
    other = threading.Event()

    def elsewhere() -> None:
        log.warning("from another thread")
        other.set()

    with library_warnings("can") as said:
        log.warning("frame %d skipped", 1)
        log.warning("frame %d skipped", 2)
        log.info("not a warning")
        thread = threading.Thread(target=elsewhere)
        thread.start()
        thread.join()
    assert other.is_set()
    log.warning("after the block")
    assert said.counts == {"frame %d skipped": 2}
    assert said.summary() == ("python-can said 2 times: frame 1 skipped (the first)",)


def test_gatherings_nest_and_a_long_message_is_cut() -> None:
    log = logging.getLogger("can.test_library_log")
    with library_warnings("can") as outer:
        with library_warnings("can") as inner:
            log.warning("x" * 500)
        log.warning("once")
    (long,) = inner.summary()
    assert long == f"python-can said: {'x' * 160} ..."
    assert outer.summary() == ("python-can said: once",)
