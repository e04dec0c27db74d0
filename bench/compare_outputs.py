"""Are the outputs on bags/ the same at two commits? For refactors that must preserve behaviour.

Runs, at each commit (a git worktree in a temporary folder, the project's .venv):
- ``rollover table3 --bags bags --csv``
- ``rollover fit bags/X.mcap --json`` for every record in bags/
- ``rollover estimate bags/X.mcap -o ...`` for every record (its printed convergence table,
  wall-clock timing masked, and a digest of the MCAP file of estimates it writes)
- ``rollover model --test ID`` (text and ``--json``) for every test of Table 3
- ``rollover speed`` on one scene (text and ``--json``)

and reports each output as identical or not, with the first differing line. Exit status 0 when
everything is identical, 1 otherwise.

    .venv/bin/python bench/compare_outputs.py REV [REV2]   # REV2 defaults to the work tree
"""

from __future__ import annotations

import argparse
import difflib
import hashlib
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYTHON = ROOT / ".venv" / "bin" / "python"


def run_cli(tree: Path, args: list[str], scratch: Path) -> str:
    """The rollover CLI's stdout in `tree` (the tree's own sources first on the path)."""
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    code = "import sys; from rollover_ros.cli import main; sys.exit(main())"
    done = subprocess.run(
        [str(PYTHON), "-c", code, *args], cwd=tree, env=env, capture_output=True, text=True
    )
    out = done.stdout.replace(str(scratch), "<out>").replace(str(tree), "<tree>")
    out = TIMING.sub("in <wall-clock>", out)
    return f"exit {done.returncode}\n{out}"


TIMING = re.compile(r"in [0-9.]+ s \([0-9.]+ × real time\)")
TESTS = ("A1", "A2", "A8", "AN", "O5", "O6", "S0", "S1", "S2", "S3", "S4", "T6")
SCENE = ["speed", "--distance-ft", "120", "--rolls", "4", "--r-ft", "3.2", "--k-ft", "2.1",
         "--surface", "pavement", "--draws", "40000"]


def outputs(tree: Path) -> dict[str, str]:
    """Every compared output of the tree, by name."""
    records = sorted(p.name for p in (tree / "bags").glob("*.mcap"))
    result: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as scratch_name:
        scratch = Path(scratch_name)
        result["table3 --csv"] = run_cli(tree, ["table3", "--bags", "bags", "--csv"], scratch)
        for name in records:
            bag = f"bags/{name}"
            result[f"fit {name} --json"] = run_cli(tree, ["fit", bag, "--json"], scratch)
            out = scratch / f"{name}.estimates.mcap"
            result[f"estimate {name}"] = run_cli(
                tree, ["estimate", bag, "-o", str(out)], scratch
            ) + f"estimates file sha256 {hashlib.sha256(out.read_bytes()).hexdigest()}\n"
        for test in TESTS:
            for extra in ([], ["--json"]):
                args = ["model", "--test", test, *extra]
                result[" ".join(args)] = run_cli(tree, args, scratch)
        for extra in ([], ["--json"]):
            result[" ".join(["speed (a scene)", *extra])] = run_cli(tree, SCENE + extra, scratch)
    return result


def checkout(rev: str, into: Path) -> Path:
    """A worktree of `rev` in `into` (removed by the caller's temporary folder)."""
    tree = into / rev.replace("/", "_")
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(tree), rev], check=True
    )
    return tree


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("rev", help="the commit compared against (e.g. HEAD~1, a hash)")
    parser.add_argument("rev2", nargs="?", help="the other commit (default: the work tree)")
    ns = parser.parse_args()
    trees: list[Path] = []
    with tempfile.TemporaryDirectory() as tmp:
        try:
            trees.append(checkout(ns.rev, Path(tmp)))
            trees.append(checkout(ns.rev2, Path(tmp)) if ns.rev2 else ROOT)
            print(f"outputs at {ns.rev} ...", file=sys.stderr, flush=True)
            before = outputs(trees[0])
            print(f"outputs at {ns.rev2 or 'the work tree'} ...", file=sys.stderr, flush=True)
            after = outputs(trees[1])
        finally:
            for tree in trees:
                if tree != ROOT:
                    subprocess.run(
                        ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                        check=False,
                    )
    differ = 0
    for name in sorted(set(before) | set(after)):
        a, b = before.get(name, ""), after.get(name, "")
        if a == b:
            print(f"identical  {name}")
            continue
        differ += 1
        diff = difflib.unified_diff(a.splitlines(), b.splitlines(), lineterm="", n=0)
        first = next((line for line in diff if line[:1] in "+-" and line[:3] not in "+++---"), "")
        print(f"DIFFERENT  {name}: {first}")
    print(f"{len(before)} outputs compared, {differ} different")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
