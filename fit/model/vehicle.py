"""Vehicle geometry of the pseudo-cylindrical model: effective radius r and radius of gyration k."""

from __future__ import annotations

import math
from dataclasses import dataclass

from fit.errors import InvalidParameterError
from fit.model.units import FT_M


def _require_positive(name: str, value_m: float) -> None:
    if not (math.isfinite(value_m) and value_m > 0.0):
        raise InvalidParameterError(f"vehicle {name} must be finite and > 0, got {value_m!r} m")


@dataclass(frozen=True)
class Vehicle:
    """A vehicle as the model sees it (the one vehicle type: the model's, a record's).

    Attributes:
        r_m: effective radius in m, ``r = (H + W)/π`` (also the constant CG height).
        k_m: roll radius of gyration about the CG in m.
        name: what the vehicle is ("2003 Ford Explorer Sport"), where known.
        height_m, width_m: overall height H and width W in m, where known.

    Raises:
        InvalidParameterError: r or k is not finite and positive, or H or W given and not.
    """

    r_m: float
    k_m: float
    name: str = ""
    height_m: float | None = None
    width_m: float | None = None

    def __post_init__(self) -> None:
        _require_positive("effective radius r", self.r_m)
        _require_positive("radius of gyration k", self.k_m)
        if self.height_m is not None:
            _require_positive("height H", self.height_m)
        if self.width_m is not None:
            _require_positive("width W", self.width_m)

    @classmethod
    def from_dimensions_m(cls, height_m: float, width_m: float, k_m: float) -> Vehicle:
        """From overall height H and width W (m) and radius of gyration k (m): r = (H + W)/π.

        Raises:
            InvalidParameterError: H or W is not finite and positive, or k is invalid.
        """
        _require_positive("height H", height_m)
        _require_positive("width W", width_m)
        return cls(r_m=(height_m + width_m) / math.pi, k_m=k_m, height_m=height_m,
                   width_m=width_m)

    @classmethod
    def from_dimensions_ft(cls, height_ft: float, width_ft: float, k_ft: float) -> Vehicle:
        """From H, W and k in feet. Raises `InvalidParameterError` as `from_dimensions_m`."""
        return cls.from_dimensions_m(height_ft * FT_M, width_ft * FT_M, k_ft * FT_M)

    @classmethod
    def from_radius_ft(cls, r_ft: float, k_ft: float) -> Vehicle:
        """From r and k in feet (as in the paper's Table 2)."""
        return cls(r_m=r_ft * FT_M, k_m=k_ft * FT_M)

    @property
    def r_ft(self) -> float:
        """Effective radius in ft."""
        return self.r_m / FT_M

    @property
    def k_ft(self) -> float:
        """Radius of gyration in ft."""
        return self.k_m / FT_M
