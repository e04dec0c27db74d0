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


def _upward_imports(package: str, above: tuple[str, ...]) -> list[str]:
    """The imports of ``package``'s modules (lazy ones included) of the packages ``above``."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / package
    found = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom)
                     and node.level == 0 else [])
            found += [f"{path.relative_to(root.parent)}: {n}" for n in names
                      if n.split(".")[0] in above]
    return found


def test_layers_point_one_way() -> None:
    # rollover_ros -> ingest -> fit, lazy imports included: the glue that needs records and
    # models (fitting a record, Table 3 from records, replaying a record through the
    # estimator) lives in ingest, and fit takes plain arrays
    assert _upward_imports("fit", ("ingest", "rollover_ros")) == []
    assert _upward_imports("ingest", ("rollover_ros",)) == []
