"""A mutation fuzz of the readers: mutated copies of the sample inputs in bags/ (truncated,
bytes flipped, ranges zeroed or duplicated, lines deleted, repeated, edited or replaced by
garbage) either read or are refused with an `IngestError` — never another exception, never a
hang. Seeded: the same mutants every run. Plus a hypothesis test that edits text inputs."""

from __future__ import annotations

import random
import shutil
import signal
from collections.abc import Iterator
from pathlib import Path
from types import FrameType

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ingest.errors import IngestError
from ingest.readers import IngestOptions, read_inputs

BAGS = Path(__file__).resolve().parents[2] / "bags"
MUTANTS = 50
"""Mutants per input kind (the whole fuzz runs in about 20 s here)."""
HANG_S = 20
TEXT = (".asc", ".log", ".trc", ".nmea", ".yaml", ".csv")
CASES = {  # input kind: (what to copy from bags/, the file in it to mutate, options)
    "blf": ("S0/can.blf", None, IngestOptions(dbc="rr3k")),
    "asc": ("S1/can.asc", None, IngestOptions(dbc="rr3k")),
    "candump": ("S2/can.log", None, IngestOptions(dbc="rr3k")),
    "trc": ("S4/can.trc", None, IngestOptions(dbc="rr3k")),
    "nmea": ("S0/gps.nmea", None, IngestOptions()),
    "sqlite-bag": ("S3/bag", "bag.db3", IngestOptions(dbc="rr3k")),
    "mcap-bag": ("A2/bag", "bag.mcap.zstd", IngestOptions(dbc="rr3k")),
    "bag-metadata": ("A2/bag", "metadata.yaml", IngestOptions(dbc="rr3k")),
    "record": ("S3.mcap", None, IngestOptions()),
    "video-yaml": ("AN", "test.yaml", IngestOptions()),
    "video-csv": ("AN", "roll_angle.csv", IngestOptions()),
    "mf4": ("", None, IngestOptions(dbc="rr3k")),  # written by python-can's MF4Writer
}
_MF4: list[Path] = []


def _mf4_log() -> Path:
    """An MDF4 bus log of RR3K frames (made once per session)."""
    if not _MF4:
        import tempfile

        import can

        from tests.ingest.helpers import rr3k_messages

        path = Path(tempfile.mkdtemp()) / "bus.mf4"
        with can.MF4Writer(path) as writer:
            for m in rr3k_messages(500):
                writer.on_message_received(m)
        _MF4.append(path)
    return _MF4[0]


def mutate(data: bytes, rng: random.Random, text: bool) -> bytes:
    """One mutation of ``data``."""
    n = len(data)
    kind = rng.choice(["truncate", "flip", "zero", "dup"] + ["lines"] * (3 if text else 0))
    if kind == "truncate":
        return data[: rng.randrange(n)]
    if kind == "flip":
        b = bytearray(data)
        for _ in range(rng.randint(1, 10)):
            b[rng.randrange(n)] = rng.randrange(256)
        return bytes(b)
    i = rng.randrange(n)
    j = min(n, i + rng.randint(1, 4096))
    if kind == "zero":
        return data[:i] + bytes(j - i) + data[j:]
    if kind == "dup":
        return data[:j] + data[i:j] + data[j:]
    lines = data.split(b"\n")
    k = rng.randrange(len(lines))
    op = rng.choice(["delete", "repeat", "garbage", "edit"])
    if op == "delete":
        del lines[k]
    elif op == "repeat":
        lines.insert(k, lines[k])
    elif op == "garbage":
        lines.insert(k, bytes(rng.randrange(256) for _ in range(rng.randint(1, 40))))
    elif lines[k]:
        line = bytearray(lines[k])
        line[rng.randrange(len(line))] = rng.choice(b"0123456789-.eE,:;xZ na")
        lines[k] = bytes(line)
    return b"\n".join(lines)


class HangError(Exception):
    """A read took longer than `HANG_S`."""


def _alarm(_signum: int, _frame: FrameType | None) -> None:
    raise HangError


def _read_mutant(work: Path, case: str, data: bytes | None, rng: random.Random | None) -> None:
    """Copy the case's input into ``work``, mutate it (with ``rng``, or set it to ``data``),
    read it; fail on anything but an IngestError."""
    src, inner, options = CASES[case]
    source = _mf4_log() if case == "mf4" else BAGS / src
    dst = work / source.name
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    if source.is_dir():
        shutil.copytree(source, dst)
    else:
        shutil.copy(source, dst)
    target = dst / inner if inner else dst
    if rng is not None:
        data = mutate(target.read_bytes(), rng, target.suffix in TEXT)
    assert data is not None
    target.write_bytes(data)
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        read_inputs([dst], options)
    except IngestError:
        pass
    except HangError:
        pytest.fail(f"{case}: reading a mutant hung for {HANG_S} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture
def work(tmp_path: Path) -> Iterator[Path]:
    yield tmp_path / "mutant"


@pytest.mark.parametrize("case", sorted(CASES))
def test_mutants_read_or_are_refused_with_an_ingest_error(case: str, work: Path) -> None:
    rng = random.Random(f"fuzz-{case}")
    for _ in range(MUTANTS):
        _read_mutant(work, case, None, rng)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=st.sampled_from(["asc", "candump", "nmea", "video-yaml", "video-csv"]),
       position=st.floats(0.0, 1.0), insert=st.binary(max_size=64),
       cut=st.integers(0, 200))
def test_edited_text_inputs_read_or_are_refused(case: str, position: float, insert: bytes,
                                                cut: int, work: Path) -> None:
    src, inner, _ = CASES[case]
    data = ((BAGS / src / inner) if inner else (BAGS / src)).read_bytes()
    at = int(position * len(data))
    _read_mutant(work, case, data[:at] + insert + data[at + cut:], None)


@pytest.mark.parametrize("case", sorted(CASES))
def test_mutants_through_the_cli_leave_nothing_half_written(
        case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rollover_ros.cli import main

    src, inner, options = CASES[case]
    rng = random.Random(f"cli-{case}")
    out_dir = tmp_path / "out"
    for k in range(5):
        work = tmp_path / f"m{k}"
        source = _mf4_log() if case == "mf4" else BAGS / src
        dst = work / source.name
        work.mkdir()
        if source.is_dir():
            shutil.copytree(source, dst)
        else:
            shutil.copy(source, dst)
        target = dst / inner if inner else dst
        target.write_bytes(mutate(target.read_bytes(), rng, target.suffix in TEXT))
        shutil.rmtree(out_dir, ignore_errors=True)
        out_dir.mkdir()
        dbc = ["--dbc", options.dbc] if options.dbc else []
        status = main(["ingest", str(dst), *dbc, "-o", str(out_dir / "r.mcap")])
        err = capsys.readouterr().err
        assert status in (0, 1), err
        left = sorted(p.name for p in out_dir.iterdir())
        assert left == (["r.mcap"] if status == 0 else []), (case, k, err)
        if status == 1:
            assert err.startswith("rollover ingest: error: ") and "Traceback" not in err


def test_a_corrupt_mdf4_is_one_line_in_a_real_process(tmp_path: Path) -> None:
    # asammdf logs what it found corrupt and its finaliser raises for a half-opened file: in a
    # process of its own (not under pytest's hooks) stderr must still be our one line
    import subprocess
    import sys

    rng = random.Random("mdf4-process")
    data = _mf4_log().read_bytes()
    code = "import sys; from rollover_ros.cli import main; sys.exit(main(sys.argv[1:]))"
    refused = 0
    for k in range(4):
        target = tmp_path / f"m{k}.mf4"
        target.write_bytes(mutate(data, rng, False))
        done = subprocess.run([sys.executable, "-c", code, "inspect", str(target), "--dbc",
                               "rr3k"], capture_output=True, text=True, check=False)
        assert done.returncode in (0, 1), done.stderr
        if done.returncode == 1:
            refused += 1
            assert done.stderr.startswith("rollover inspect: error: "), done.stderr
            assert done.stderr.count("\n") == 1, done.stderr
    assert refused >= 2  # the mutants were really corrupt
