"""Layering: rollover_ros -> ingest -> fit, and inside fit model <- computation <- presentation;
`fit` and `ingest` never import rclpy (nor anything of ROS)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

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


def _upward_imports(package: str, above: tuple[str, ...], top: Path = REPO) -> list[str]:
    """The imports of ``package``'s modules (lazy ones included) of the packages ``above``
    (dotted names: ``"ingest"``, ``"fit.present"``), in the source tree at ``top``."""
    root = top.joinpath(*package.split("."))
    found = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom)
                     and node.level == 0 else [])
            found += [f"{path.relative_to(top)}: {n}" for n in names
                      if any(n == a or n.startswith(a + ".") for a in above)]
    return found


def test_layers_point_one_way() -> None:
    # rollover_ros -> ingest -> fit, lazy imports included: the glue that needs records and
    # models (fitting a record, Table 3 from records, replaying a record through the
    # estimator) lives in ingest, and fit takes plain arrays
    assert _upward_imports("fit", ("ingest", "rollover_ros")) == []
    assert _upward_imports("ingest", ("rollover_ros",)) == []


def test_fit_is_layered_by_role() -> None:
    # the model needs nothing of what uses it; computation (inference, the estimator, Table 3)
    # nothing of presentation (reports, figures, output files)
    users = ("fit.inference", "fit.online", "fit.table3", "fit.present")
    assert _upward_imports("fit.model", users) == []
    for computation in ("fit.inference", "fit.online", "fit.table3"):
        assert _upward_imports(computation, ("fit.present",)) == []
    assert _upward_imports("fit.inference", ("fit.online", "fit.table3")) == []


def test_an_upward_import_is_found(tmp_path: Path) -> None:
    # the check can fail: a lazy import of the fitter in a module of the model is reported
    bad = tmp_path / "fit" / "model" / "bad.py"
    bad.parent.mkdir(parents=True)
    bad.write_text("def f() -> None:\n    from fit.inference.fitter import fit\n")
    (tmp_path / "fit" / "model" / "good.py").write_text("from fit.model.units import FT_M\n")
    assert _upward_imports("fit.model", ("fit.inference",), top=tmp_path) == [
        "fit/model/bad.py: fit.inference.fitter"]


def test_no_module_is_over_400_lines() -> None:
    # every module small enough to read whole
    sizes = {path.relative_to(REPO): len(path.read_text(encoding="utf-8").splitlines())
             for top in ("fit", "ingest", "rollover_ros", "bench", "scripts")
             for path in (REPO / top).rglob("*.py")}
    assert len(sizes) > 100 and sizes[Path("fit/online/estimator.py")] > 200
    assert {str(p): n for p, n in sizes.items() if n > 400} == {}
