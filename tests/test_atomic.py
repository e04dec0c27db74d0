"""Outputs written whole or not at all, with the mode a plain open gives them."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from fit.atomic import atomic_output, write_text_atomic


def test_an_output_gets_the_mode_the_umask_gives(tmp_path: Path) -> None:
    # tempfile.mkstemp makes files 0600: a figure or record others could not read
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


def test_a_missing_folder_is_named_not_the_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "no" / "d.txt"
    with pytest.raises(FileNotFoundError) as caught:
        write_text_atomic(target, "x")
    assert caught.value.filename == str(target) and ".tmp" not in str(caught.value)
