"""The ingest package's error class: every reader reports bad input as an `IngestError`."""

from __future__ import annotations

from fit.errors import RolloverError


class IngestError(RolloverError):
    """Input that cannot be turned into a test record. The message names the file, topic or
    frame and says what is wrong."""
