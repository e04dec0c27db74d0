"""Which tests a batch runs: test records and bags found in folders, folders with a
``test.yaml``, or a manifest (YAML: test id → inputs and options)."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ingest.errors import IngestError, MetadataError
from ingest.signal_map import named_beside


@dataclass(frozen=True)
class TestSpec:
    """One test of the batch: its id, input files or folders, and reading options
    (``dbc``, ``map``, ``trip_time``: as the ``ingest`` command takes them)."""

    test_id: str
    inputs: tuple[str, ...]
    options: dict[str, Any] = field(default_factory=dict)

    def input_hash(self) -> str:
        """sha256 over the inputs' contents (every file, a folder's files in name order)
        and the options: what `--resume` compares."""
        digest = hashlib.sha256(repr(sorted(self.options.items())).encode())
        for name in self.inputs:
            path = Path(name)
            files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() \
                else [path]
            for f in files:
                digest.update(str(f.relative_to(path) if path.is_dir() else f.name).encode())
                if f.is_file():
                    with f.open("rb") as fh:
                        while block := fh.read(1 << 20):
                            digest.update(block)
                else:
                    digest.update(b"<missing>")
        return digest.hexdigest()


def _from_manifest(path: Path) -> list[TestSpec]:
    try:
        spec = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise MetadataError(f"{path}: not a readable manifest: {' '.join(str(exc).split())}"
                            ) from None
    tests = spec.get("tests") if isinstance(spec, dict) else None
    if not isinstance(tests, dict) or not tests:
        raise MetadataError(f"{path}: a manifest is a mapping 'tests:' of test id → inputs")
    out = []
    for test_id, entry in tests.items():
        entry = {"inputs": entry} if isinstance(entry, list | str) else entry
        if not isinstance(entry, dict) or "inputs" not in entry:
            raise MetadataError(f"{path}: test {test_id}: give its inputs (a list of paths)")
        inputs = entry["inputs"] if isinstance(entry["inputs"], list) else [entry["inputs"]]
        unknown = set(entry) - {"inputs", "dbc", "map", "trip_time"}
        if unknown:
            raise MetadataError(f"{path}: test {test_id}: unknown key(s) {sorted(unknown)}")
        options = {k: _beside(path, k, v) for k, v in entry.items() if k != "inputs"}
        out.append(TestSpec(str(test_id), tuple(str(path.parent / i) for i in inputs),
                            options))
    return out


def _beside(manifest: Path, key: str, value: Any) -> Any:
    """A manifest's ``dbc`` or ``map`` relative to the manifest (`named_beside`)."""
    if key in ("dbc", "map") and isinstance(value, str):
        return named_beside(manifest.parent, value)
    return value


def with_defaults(specs: Sequence[TestSpec], **defaults: Any) -> list[TestSpec]:
    """``specs`` with the reading options ``defaults`` (``dbc``, ``map``: the command
    line's) where a test does not give its own; None values are left out."""
    given = {k: v for k, v in defaults.items() if v is not None}
    return [TestSpec(s.test_id, s.inputs, {**given, **s.options}) for s in specs]


def discover(inputs: Sequence[str | Path]) -> list[TestSpec]:
    """The tests in ``inputs``, sorted by id: a manifest (``.yaml``/``.yml`` with ``tests:``)
    lists them; a record or bag (``.mcap``, ``.db3``, ``.bag``) is one; a folder with
    ``test.yaml`` is one; any other folder is searched (one level) for those, a test folder
    beside a record of the same name left out (the record was made from it).

    Raises:
        IngestError: an input that does not exist, a bad manifest, a test id given twice, or
            no test at all.
    """
    specs: list[TestSpec] = []
    for given in inputs:
        path = Path(given)
        if not path.exists():
            raise IngestError(f"{path}: no such file or folder")
        if path.is_file() and path.suffix.lower() in (".yaml", ".yml"):
            specs += _from_manifest(path)
        elif path.is_file() or (path / "test.yaml").is_file():
            specs.append(TestSpec(path.stem if path.is_file() else path.name, (str(path),)))
        else:
            files = [c for c in sorted(path.iterdir())
                     if c.is_file() and c.suffix.lower() in (".mcap", ".db3", ".bag")]
            specs += [TestSpec(c.stem, (str(c),)) for c in files]
            # a test folder beside a record of its name is what the record was made from
            made = {c.stem for c in files}
            specs += [TestSpec(c.name, (str(c),)) for c in sorted(path.iterdir())
                      if c.is_dir() and (c / "test.yaml").is_file() and c.name not in made]
    seen: dict[str, TestSpec] = {}
    for spec in specs:
        if spec.test_id in seen:
            raise IngestError(f"test {spec.test_id} given twice: {seen[spec.test_id].inputs[0]} "
                              f"and {spec.inputs[0]} (name one in a manifest)")
        seen[spec.test_id] = spec
    if not specs:
        raise IngestError("no test found in " + ", ".join(str(i) for i in inputs))
    return sorted(specs, key=lambda s: s.test_id)
