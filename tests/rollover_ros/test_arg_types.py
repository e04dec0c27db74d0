"""Option types of the `rollover` commands: a file that cannot be written is a usage error
before anything is read or computed."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollover_ros.cli import main

S3 = str(Path(__file__).resolve().parents[2] / "bags" / "S3.mcap")


@pytest.mark.parametrize("argv", [
    ["estimate", S3, "-o", "{out}"], ["estimate", S3, "--plot", "{out}"],
    ["fit", S3, "--plot", "{out}"], ["ingest", S3, "-o", "{out}"],
    ["model", "--plot", "{out}"], ["model", "--history", "{out}"], ["speed", "--plot", "{out}"],
    ["table3", "--csv", "{out}"],
])
def test_an_output_that_cannot_be_written_is_refused_first(
        argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for out, why in ((tmp_path / "absent" / "x.out", f"no folder '{tmp_path / 'absent'}' "
                      "to write in"), (tmp_path, "is a folder, not a file")):
        with pytest.raises(SystemExit) as info:
            main([a.format(out=out) for a in argv])
        err = capsys.readouterr().err
        assert info.value.code == 2 and f"{out}: {why}" in err.splitlines()[-1], err
    assert list(tmp_path.iterdir()) == []
