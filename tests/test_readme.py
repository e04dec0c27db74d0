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
