"""The ingest package's errors: every reader reports bad input as an `IngestError`, naming the
file, topic or frame and saying what is wrong.

The tree (each is an `IngestError`, so one ``except IngestError`` catches them all):

- `UnknownFormatError`: an input of no kind we read;
- `CorruptInputError`: a file that cannot be read as what it claims to be (truncated,
  corrupt, not of its format): the library's own error is named in the message;
- `DecodeError`: readable, but its frames or fields do not decode as the DBC or map says;
- `TimeOrderError`: samples out of time order where order is required;
- `MetadataError`: a value in test.yaml, a map or an option out of its type or physical range.

`reading` is the reader boundary: library exceptions raised while a file is read become a
`CorruptInputError` naming the file.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from fit.errors import RolloverError


class IngestError(RolloverError):
    """Input that cannot be turned into a test record. The message names the file, topic or
    frame and says what is wrong."""


class UnknownFormatError(IngestError):
    """An input of no kind we read."""


class CorruptInputError(IngestError):
    """A file that cannot be read as what it claims to be."""


class DecodeError(IngestError):
    """Frames or fields that do not decode as the DBC or signal map says."""


class TimeOrderError(IngestError):
    """Samples out of time order where order is required."""


class MetadataError(IngestError):
    """A metadata value or option out of its type or physical range."""


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text[:200] + (" ..." if len(text) > 200 else "")


@contextmanager
def reading(path: str | Path, what: str) -> Iterator[None]:
    """Around the reading of one input: our own errors pass through; anything a library
    raises (zlib, zstd, BLF, sqlite, rosbags, mcap, yaml, unicode, numpy overflow, a corrupt
    length's MemoryError, ...) becomes a `CorruptInputError` naming ``path`` and ``what`` it
    was read as. KeyboardInterrupt and SystemExit pass through.

    Raises:
        CorruptInputError: the file could not be read.
    """
    try:
        yield
    except RolloverError:
        raise
    except MemoryError:
        raise CorruptInputError(f"{path}: cannot read it as {what}: a length in it is corrupt "
                                "(it asks for more memory than there is)") from None
    except Exception as exc:  # the reader boundary: whatever a library raises
        kind = type(exc)
        name = (kind.__qualname__ if kind.__module__ == "builtins"
                else f"{kind.__module__.split('.')[0]}.{kind.__qualname__}")
        raise CorruptInputError(f"{path}: cannot read it as {what}: {name}: "
                                f"{_one_line(exc)}") from None
