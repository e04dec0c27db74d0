"""A CAN log file (candump, ASC, BLF, TRC) decoded with a DBC into record channels."""

from __future__ import annotations

from pathlib import Path

from ingest.can_decode import decode
from ingest.can_frames import read_can_log
from ingest.part import Part
from ingest.quality import QualityOptions
from ingest.signal_map import SignalMap


def read_can_part(path: str | Path, signal_map: SignalMap,
                  options: QualityOptions = QualityOptions()) -> Part:
    """Read a CAN log and decode its mapped channels.

    Raises:
        IngestError: unreadable log, missing messages, wrong lengths, time going backwards.
    """
    frames = read_can_log(path)
    channels, report = decode(frames, signal_map, options)
    return Part(source=str(path), channels=channels, warnings=report.warnings,
                provenance={f"dbc:{Path(path).name}": Path(signal_map.dbc_path).name})
