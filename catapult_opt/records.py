"""Launch records: measured traces of a launch, from CSV files.

A record is a CSV file with a ``time`` column and any of ``position``,
``speed`` and ``acceleration``, each headed with its unit
(``time_s,position_mm,acceleration_g``, or ``time (s)``, ``speed [m/s]``;
a bare name takes the SI unit).  ``#`` lines are comments.

The measurements are taken along the launch, as a user's instruments give
them:

- ``time`` from the release of the safety pin (t = 0, the trolley at rest at
  its start); samples before it are not fitted;
- ``position``: the trolley's travel from its start along the launch,
  positive (an encoder zeroed at the start), ``x0 - x`` in the model's
  coordinate, whose x runs from position (1) and launches toward negative x;
- ``speed``: along the launch, positive, ``-v``;
- ``acceleration``: along the launch, positive while the cords speed the
  trolley up, ``-x''``: the kinematic acceleration (an accelerometer on the
  rail reads g sin(alpha) more along its axis, which is to be taken off).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .atmosphere import STANDARD_GRAVITY
from .csv_columns import describe_cell, number, read_table, split_header
from .errors import DataError
from .limits import EXCERPT
from .reader import read_text
from .schema import _did_you_mean

#: column -> unit -> factor to SI; the first unit is the SI one, taken for a bare name
UNITS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "position": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
    "speed": {"m/s": 1.0, "km/h": 1 / 3.6},
    "acceleration": {"m/s^2": 1.0, "m/s2": 1.0, "g": STANDARD_GRAVITY},
}
CHANNELS = ("position", "speed", "acceleration")
#: the largest magnitude of a sample (SI), by column: far beyond any launch, so that the
#: fit's sums of squares stay finite
LARGEST = {"time": 1e4, "position": 1e4, "speed": 1e4, "acceleration": 1e5}
#: s at the start over which the acceleration's sign is checked
START_WINDOW = 0.05


@dataclass(frozen=True)
class LaunchRecord:
    """One launch's measurements, in SI units, along the launch.

    Attributes
    ----------
    source : str
        The file, as named.
    time : numpy.ndarray
        s from the pin's release, increasing, >= 0.
    channels : dict
        Channel name -> values at ``time`` (m, m/s, m/s^2), see the module notes.
    lines : numpy.ndarray
        The file's line number of each sample.
    units : dict
        Column -> unit as the header gives it.
    before_start : int
        Samples before t = 0, left out.
    """

    source: str
    time: np.ndarray
    channels: dict
    lines: np.ndarray
    units: dict
    before_start: int = 0

    @property
    def name(self) -> str:
        """The file's name."""
        return Path(self.source).name

    def __len__(self) -> int:
        return len(self.time)


def read_record(path: str | Path) -> LaunchRecord:
    """Read a launch record (`DataError` naming the file, line and column at fault)."""
    text = read_text(path, "launch record", "CSV text", DataError)
    return parse_record(text, str(path))


def _columns(header: list[str], errors: list[str]) -> dict:
    """Column name -> (index, factor to SI, unit) from the header cells."""
    columns: dict = {}
    for i, cell in enumerate(header):
        name, unit = split_header(cell)
        if name not in UNITS:
            hint = _did_you_mean(name, UNITS)
            errors.append(f"header: unknown column {cell.strip()!r}{hint}; expected time and "
                          "any of position, speed, acceleration, each with its unit "
                          "(time_s,position_m,speed_m/s,acceleration_g)")
            continue
        if name in columns:
            errors.append(f"header: column {name} appears twice")
            continue
        units = UNITS[name]
        unit = unit if unit is not None else next(iter(units))
        if unit not in units:
            errors.append(f"header: column {cell.strip()!r}: unknown unit {unit!r} for "
                          f"{name}; expected {' or '.join(units)}")
            continue
        columns[name] = (i, units[unit], unit)
    if header and "time" not in columns:
        errors.append(f"header: no time column (got {','.join(c.strip() for c in header)}); "
                      "expected time_s first, then position, speed or acceleration")
    if header and not any(c in columns for c in CHANNELS) and not errors:
        errors.append(f"header: no measured column (got {','.join(header)}); expected any of "
                      "position, speed, acceleration, each with its unit")
    return columns


def parse_record(text: str, source: str) -> LaunchRecord:
    """A launch record from a file's text."""
    table = read_table(text)
    if not table.header_line:
        raise DataError(source, ["no header and no samples; expected a header such as "
                                 "time_s,position_m,speed_m/s,acceleration_g"])
    errors: list[str] = []
    columns = _columns(table.header, errors)
    if errors:
        raise DataError(source, errors)
    values = {name: [] for name in columns}
    lines = []
    for line, cells in table.rows:
        if len(cells) != len(table.header):
            errors.append(f"line {line}: {len(cells)} cells, the header has "
                          f"{len(table.header)}")
            continue
        row = {}
        for name, (i, factor, _) in columns.items():
            value = number(cells[i])
            if value is None:
                errors.append(f"line {line}, column {table.header[i].strip()}: "
                              f"{describe_cell(cells[i])}; every sample needs a number "
                              "(remove the row or fill it)")
            elif not abs(value * factor) <= LARGEST[name]:
                unit = columns[name][2]
                errors.append(f"line {line}, column {table.header[i].strip()}: "
                              f"{cells[i].strip()[:EXCERPT]} is beyond +-{LARGEST[name] / factor:g}"
                              f" {unit}, far more than any launch")
            else:
                row[name] = value * factor
        if len(row) == len(columns):
            for name, value in row.items():
                values[name].append(value)
            lines.append(line)
        if len(errors) > 20:
            errors.append("... (more)")
            break
    if errors:
        raise DataError(source, errors)
    if not lines:
        raise DataError(source, ["no samples below the header"])
    t = np.array(values["time"])
    lines = np.array(lines)
    time_cell = table.header[columns["time"][0]].strip()
    for j in np.nonzero(np.diff(t) <= 0)[0][:5]:
        errors.append(f"line {lines[j + 1]}, column {time_cell}: {t[j + 1]:g} s is not after "
                      f"the {t[j]:g} s of line {lines[j]}; the time must increase")
    if errors:
        raise DataError(source, errors)
    keep = t >= 0
    if not keep.any():
        raise DataError(source, [f"column {time_cell}: every sample is before t = 0; the "
                                 "time runs from the release of the safety pin"])
    channels = {c: np.array(values[c])[keep] for c in CHANNELS if c in columns}
    record = LaunchRecord(source, t[keep], channels, lines[keep],
                          {n: u for n, (_, _, u) in columns.items()}, int((~keep).sum()))
    _check_signs(record, table.header, columns, errors)
    if errors:
        raise DataError(source, errors)
    return record


def _check_signs(record: LaunchRecord, header, columns, errors: list[str]) -> None:
    """Refuse a record measured the other way round (the model's x, not the travel)."""
    def cell(name):
        return header[columns[name][0]].strip()

    c = record.channels
    if "position" in c and c["position"][np.argmax(np.abs(c["position"]))] < 0:
        errors.append(f"column {cell('position')}: the travel goes negative (to "
                      f"{c['position'].min():g} m); expected the travel from the start along "
                      "the launch, positive (the model's x runs the other way: travel = "
                      "x0 - x); flip its sign")
    if "speed" in c and c["speed"][np.argmax(np.abs(c["speed"]))] < 0:
        errors.append(f"column {cell('speed')}: the speed goes negative (to "
                      f"{c['speed'].min():g} m/s); expected the speed along the launch, "
                      "positive; flip its sign")
    if "acceleration" in c:
        early = c["acceleration"][record.time <= record.time[0] + START_WINDOW]
        if early.mean() < 0:
            errors.append(f"column {cell('acceleration')}: negative at the start (mean "
                          f"{early.mean():.4g} m/s^2 over the first {START_WINDOW:g} s); "
                          "expected the acceleration along the launch, positive while the "
                          "cords pull; flip its sign")
