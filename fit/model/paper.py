"""The published numbers of Funk et al. (2012): Table 2 and Table 3, as printed.

Source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of Rolling and
Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012. The project ships its own
copy of the two tables (``fit/model/data/funk2012_*.csv``, the paper's units: ft, s, mph, deg,
rolls, g); these are facts from the paper, kept as printed, so that the number of printed digits
(the rounding of each value) is known too.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources

CITATION = (
    "J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, \"An Integrated Model of Rolling and "
    "Sliding in Rollover Crashes\", SAE Technical Paper 2012-01-0605, 2012"
)
TABLE_FILE = "funk2012_table2_table3.csv"
AVE_SD_FILE = "funk2012_table3_ave_sd.csv"


@dataclass(frozen=True)
class Printed:
    """A number as printed in the paper: its value and its text (which tells its rounding)."""

    text: str

    @property
    def value(self) -> float:
        """The printed value."""
        return float(self.text)

    @property
    def half_digit(self) -> float:
        """Half a unit of the last printed digit: the rounding of the printed value."""
        decimals = len(self.text.partition(".")[2])
        return 0.5 * 10.0**-decimals


@dataclass(frozen=True)
class PublishedTest:
    """One test's column of Tables 2 and 3.

    Attributes:
        test_id: the paper's test ID (O5, O6, T6, S0, ...).
        vehicle, source, test_type, surface: Table 2's descriptive columns.
        numbers: every numeric column (paper units, column names of the CSV) that is printed
            for this test; ``NA`` cells are absent.
        texts: every column exactly as in the CSV.
    """

    test_id: str
    vehicle: str
    source: str
    test_type: str
    surface: str
    numbers: Mapping[str, Printed]
    texts: Mapping[str, str]

    def value(self, column: str) -> float:
        """The printed value of a numeric column. Raises KeyError if not printed (NA)."""
        return self.numbers[column].value

    @property
    def two_part_sliding(self) -> bool:
        """True for a test whose sliding phase has two parts (S0)."""
        return "h1b_ft" in self.numbers


def first_surface(surface: str) -> str:
    """The surface slid on first, lower case: "Pavement/Dirt" → "pavement"."""
    return surface.split("/")[0].strip().lower()


_TEXT_COLUMNS = ("test_id", "vehicle", "source", "test_type", "surface")


def _read_csv(name: str) -> list[dict[str, str]]:
    text = resources.files("fit.model").joinpath("data", name).read_text(encoding="utf-8")
    return list(csv.DictReader(io.StringIO(text, newline="")))


@cache
def columns() -> tuple[str, ...]:
    """The column names of the packaged table, in order."""
    with resources.files("fit.model").joinpath("data", TABLE_FILE).open(encoding="utf-8") as fh:
        return tuple(next(csv.reader(fh)))


@cache
def published_tests() -> tuple[PublishedTest, ...]:
    """The 12 tests of Tables 2 and 3, in the paper's order."""
    tests = []
    for row in _read_csv(TABLE_FILE):
        numbers = {
            key: Printed(text)
            for key, text in row.items()
            if key not in _TEXT_COLUMNS and text not in ("NA", "")
        }
        tests.append(
            PublishedTest(
                test_id=row["test_id"],
                vehicle=row["vehicle"],
                source=row["source"],
                test_type=row["test_type"],
                surface=row["surface"],
                numbers=numbers,
                texts=dict(row),
            )
        )
    return tuple(tests)


@cache
def published_ave_sd() -> dict[str, tuple[Printed, Printed]]:
    """Table 3's "Ave ± SD" column: quantity (CSV column name) → (mean, SD) as printed."""
    return {row["quantity"]: (Printed(row["mean"]), Printed(row["sd"]))
            for row in _read_csv(AVE_SD_FILE)}
