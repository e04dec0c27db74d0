"""Layering: `fit` and `ingest` never import rclpy (nor anything of ROS)."""

from __future__ import annotations

import subprocess
import sys

CHECK = """
import importlib, pkgutil, sys
import fit, ingest
for pkg in (fit, ingest):
    for mod in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        importlib.import_module(mod.name)
ros = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosidl_runtime_py",
                                                          "rclpy_message_converter"))
print(len([m for m in sys.modules if m.startswith(("fit", "ingest"))]))
sys.exit("imported: " + ", ".join(ros) if ros else 0)
"""


def test_fit_and_ingest_do_not_import_rclpy() -> None:
    # a fresh interpreter: this test process may have imported rclpy elsewhere
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                         check=False)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 8  # the modules were really imported


def test_the_cli_for_table3_does_not_import_rclpy() -> None:
    code = ("import sys; from rollover_ros.cli import build_parser; build_parser(); "
            "sys.exit('rclpy' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_the_online_estimator_imports_nothing_above_fit() -> None:
    # fit/online/ (lazy imports included): the records it is replayed from are ingest's, so
    # the replay lives in ingest.replay; the estimator takes plain numbers
    import ast
    from pathlib import Path

    online = Path(__file__).resolve().parents[1] / "fit" / "online"
    upward = []
    for path in sorted(online.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            upward += [f"{path.name}: {n}" for n in names
                       if n.split(".")[0] in ("ingest", "rollover_ros")]
    assert upward == []
