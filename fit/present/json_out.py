"""JSON that strict parsers accept: unknown or non-finite numbers are ``null`` (never NaN or
Infinity), numpy scalars and arrays plain numbers and lists; and the rollover version every
document names."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def rollover_version() -> str:
    """The installed rollover version (pyproject.toml's), or "unknown" when not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rollover")
    except PackageNotFoundError:
        return "unknown"


def strict(value: Any) -> Any:
    """``value`` with every non-finite float as None, numpy values as Python ones."""
    if isinstance(value, dict):
        return {str(k): strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict(v) for v in value]
    if isinstance(value, np.ndarray):
        return strict(value.tolist())
    if isinstance(value, np.generic):
        return strict(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value: Any, indent: int | None = 2) -> str:
    """A strict JSON document of ``value`` (see `strict`), UTF-8 text kept as is.

    Raises:
        TypeError: a value JSON cannot hold.
    """
    return json.dumps(strict(value), indent=indent, ensure_ascii=False, allow_nan=False)
