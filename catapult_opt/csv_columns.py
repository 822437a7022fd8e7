"""Reading the CSV files catapult_opt takes: comments, metadata, columns with units.

A file may start with ``#`` comment lines; a comment ``# key: value`` is
metadata (``# free_length_m: 5.0``).  The first other line is the header.
A header cell names a column and its unit in one of three ways:
``speed_m/s``, ``speed (m/s)`` or ``speed [m/s]``; a bare ``speed`` has no
unit (the reader then takes its SI unit).
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field

_BRACKETED = re.compile(r"^(?P<name>[^()\[\]]+?)\s*[(\[](?P<unit>[^()\[\]]*)[)\]]$")


def split_header(cell: str) -> tuple[str, str | None]:
    """``"speed_m/s"`` / ``"speed (m/s)"`` / ``"speed [m/s]"`` -> ``("speed", "m/s")``."""
    cell = cell.strip()
    m = _BRACKETED.match(cell)
    if m:
        return m["name"].strip().lower(), m["unit"].strip()
    name, sep, unit = cell.partition("_")
    return name.strip().lower(), (unit.strip() if sep else None)


@dataclass
class Table:
    """A parsed CSV file.

    Attributes
    ----------
    header : list of str
        The header cells as written.
    rows : list of (int, list of str)
        Each data row's line number (1-based, as an editor shows it) and cells.
    metadata : dict
        ``# key: value`` comments, by key.
    header_line : int
        The header's line number (0 when the file has no header).
    """

    header: list[str] = field(default_factory=list)
    rows: list[tuple[int, list[str]]] = field(default_factory=list)
    metadata: dict[str, str] = field(default_factory=dict)
    header_line: int = 0


def read_table(text: str) -> Table:
    """Split a file's text into metadata, header and data rows (blank lines skipped)."""
    table = Table()
    for number, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith("#"):
            key, sep, value = line.lstrip()[1:].partition(":")
            if sep and not table.header_line:
                table.metadata[key.strip()] = value.strip()
            continue
        if not line.strip():
            continue
        cells = next(csv.reader([line]))
        if not table.header_line:
            table.header, table.header_line = cells, number
        else:
            table.rows.append((number, cells))
    return table


def number(cell: str) -> float | None:
    """The cell as a finite float, or None (text, empty, NaN or infinite)."""
    try:
        value = float(cell)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def describe_cell(cell: str) -> str:
    """How a cell that is not a finite number reads, for a message."""
    text = cell.strip()
    if not text:
        return "empty"
    try:
        value = float(text)
    except ValueError:
        return f"{text!r} is not a number"
    return f"{text} ({'not a number' if value != value else 'infinite'})"
