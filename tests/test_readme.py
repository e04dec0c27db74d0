"""The README's Python example runs and its two commands exist."""

from __future__ import annotations

import os
import re
from pathlib import Path

from fit.model import Solution

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_python_examples_run() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert blocks
    for block in blocks:
        namespace: dict[str, object] = {}
        exec(compile(block, "README.md", "exec"), namespace)
        sol = namespace["sol"]
        assert isinstance(sol, Solution)
        assert float(sol.df_m) > 0


def test_the_two_commands_are_at_the_top_and_executable() -> None:
    top = README.split("## ", 1)[0]
    for script in ("./run.sh", "./test.sh"):
        assert script in top
        assert os.access(ROOT / script, os.X_OK)
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "./test.sh" in ci


def test_the_video_folder_example_reads(tmp_path: Path) -> None:
    from ingest.video import read_video_folder

    block = next(b for b in re.findall(r"```yaml\n(.*?)```", README, flags=re.S)
                 if b.startswith("# test.yaml"))
    (tmp_path / "test.yaml").write_text(block, encoding="utf-8")
    (tmp_path / "position.csv").write_text("t_s,distance_ft\n0,0\n3,170\n7.5,249\n")
    part = read_video_folder(tmp_path)
    assert part.test_id == "AN" and part.vehicle is not None
    assert part.rest_distance_m is not None and abs(part.rest_distance_m - 249 * 0.3048) < 1e-9
