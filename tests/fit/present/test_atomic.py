"""Outputs written whole or not at all, with the mode a plain open gives them."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fit.present.atomic import atomic_output, write_text_atomic
from tests.terminal import as_in_a_terminal


def test_an_output_gets_the_mode_the_umask_gives(tmp_path: Path) -> None:
    # a temporary file made 0600 (as tempfile.mkstemp makes them) would be a figure or
    # record others could not read
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "a.txt", "x")
        os.umask(0o077)
        write_text_atomic(tmp_path / "b.txt", "y")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "b.txt").stat().st_mode) == 0o600


def test_a_failed_write_leaves_nothing(tmp_path: Path) -> None:
    (tmp_path / "c.txt").write_text("old")
    with pytest.raises(RuntimeError), atomic_output(tmp_path / "c.txt") as tmp:
        tmp.write_text("half")
        raise RuntimeError("stop")
    assert (tmp_path / "c.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.txt"]


def test_a_signal_just_after_the_temporary_file_is_made_leaves_nothing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # the first moment a handler can raise once the file exists: the call after os.open
    def interrupted(fd: int) -> None:
        real_close(fd)
        raise KeyboardInterrupt

    real_close = os.close
    monkeypatch.setattr(os, "close", interrupted)
    with pytest.raises(KeyboardInterrupt), atomic_output(tmp_path / "e.txt"):
        pytest.fail("the block ran")
    monkeypatch.undo()
    assert not list(tmp_path.iterdir())


def test_a_missing_folder_is_named_not_the_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "no" / "d.txt"
    with pytest.raises(FileNotFoundError) as caught:
        write_text_atomic(target, "x")
    assert caught.value.filename == str(target) and ".tmp" not in str(caught.value)


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_writing_leaves_no_temporary_file(tmp_path: Path, sig: int,
                                                         status: int) -> None:
    # `rollover ingest` of a 1 kHz CAN log: signalled once its temporary output appears
    bags = Path(__file__).resolve().parents[3] / "bags"
    # run as the installed `rollover` script runs (``python -m`` may end by re-raising the
    # signal after the handler ran: the shell then reports the same 128 + signal)
    entry = "import sys; from rollover_ros.cli import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", entry, "ingest",
                             str(bags / "S1" / "can.asc"), "--dbc", "rr3k", "-o",
                             str(tmp_path / "out.mcap")], stderr=subprocess.PIPE, text=True,
                            preexec_fn=as_in_a_terminal)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".out.mcap.*.tmp")) and time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail("finished before it was signalled")
        time.sleep(0.002)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == status, err
    assert not list(tmp_path.iterdir())  # neither the temporary file nor a half output
    assert err.strip().splitlines()[-1] in ("rollover ingest: terminated",
                                            "rollover ingest: interrupted")
