"""The CSV file of a running sweep: locked, checked on resume, rewritten, rescued.

- One writer at a time: the CSV is locked (`files.FileLock`) while a sweep
  writes it, so a second sweep on the same file is refused before any solve.
- On resume every cell is checked against what a sweep writes (its type,
  finite numbers, integers, the statuses and starts of the task, the
  problem's fingerprint, the point on this grid, no point twice); an edited
  or corrupted CSV is refused naming the file, the row and the column.
- Finished rows are kept in memory and the CSV is rewritten atomically from
  them, so a CSV whose directory disappears is written again; when it cannot
  be written at all (its directory replaced by a file, say) the sweep goes on,
  and at the end the rows go to a rescue file beside the working directory.
"""

from __future__ import annotations

import csv
import io
import math
import sys
import tempfile
import time
from pathlib import Path

from .errors import OutputError, SweepError, excerpt
from .files import FileLock, write_atomic
from .reader import read_bytes
from .sweep_grid import Axis
from .sweep_table import _BOOLS, _INTS, _TEXT, COLUMN_UNITS, columns_of, rows_to_csv

#: the statuses a point of each task can end with
STATUSES = {"optimise": ("optimal", "infeasible", "unverified", "failed"),
            "simulate": ("ok", "requirements not met", "launch fails")}
#: how a point was started
STARTS = ("cold", "warm", "cold after warm", "-")
#: bytes of a sweep CSV read back (20000 rows take about 10 MB)
MAX_CSV_BYTES = 200_000_000
_NON_NEGATIVE = {"solves", "iterations", "solve_time", "time", "point"}
#: columns every row has (a failed point has no figures and no design)
_REQUIRED = {"point", "status", "verified", "solves", "iterations", "time", "problem_digest"}


class _CellError(Exception):
    """A bad cell; `read_rows` turns it into a `SweepError` naming the row and column."""


def _decode(path: Path) -> str:
    data = read_bytes(path, MAX_CSV_BYTES, what="sweep CSV")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise SweepError(f"{path}: line {line}: byte 0x{data[err.start]:02x} is not UTF-8; "
                         "the CSV is corrupted") from None


def _value(column: str, text: str, integer_axes: set, task: str | None, swept: set):
    """A cell's value from its text, or `_CellError` saying what is wrong."""
    if column in _TEXT:
        if column == "status" and task is not None and text not in STATUSES[task]:
            raise _CellError(f"not one of {', '.join(STATUSES[task])}")
        if column == "start" and text not in STARTS:
            raise _CellError(f"not one of {', '.join(STARTS)}")
        return text
    if text == "":
        if column in _REQUIRED or column in swept:
            raise _CellError("empty; a value belongs there")
        return None
    if column in _BOOLS:
        if text not in ("True", "False"):
            raise _CellError("not True or False")
        return text == "True"
    try:
        number = float(text)
    except ValueError:
        raise _CellError("not a number") from None
    if not math.isfinite(number):
        raise _CellError("not a finite number")
    if column in _NON_NEGATIVE and number < 0:
        raise _CellError("negative; a count or a time is >= 0")
    if column in _INTS or column in integer_axes:
        if number != int(number) or not all(c.isdigit() or c in "+-" for c in text.strip()):
            raise _CellError("not an integer")
        return int(number)
    return number


def read_rows(path: str | Path, axes: list[Axis], task: str | None = None) -> list[dict]:
    """The rows of a sweep CSV, every cell checked; `SweepError` naming row and column.

    Each row gets ``_line``, the line of the file it starts on.
    """
    path = Path(path)
    columns = columns_of(axes)
    reader = csv.reader(io.StringIO(_decode(path), newline=""))
    try:
        header = next(reader, None)
        if header is None:
            raise SweepError(f"{path}: empty; expected the CSV of a sweep (header "
                             f"{', '.join(columns[:3])}, ...)")
        missing = [c for c in columns if c not in header]
        extra = [c for c in header if c not in columns]
        if missing or extra or len(set(header)) < len(header):
            what = (f"no column {', '.join(missing)}" if missing else
                    f"column {excerpt(extra[0])} is not one of this sweep's" if extra else
                    "a column is repeated")
            raise SweepError(f"{path}: not the CSV of this sweep ({what})")
        integer_axes = {a.path for a in axes if all(isinstance(v, int) for v in a.values)}
        swept = {a.path for a in axes}
        rows = []
        line = reader.line_num + 1
        for number, cells in enumerate(reader, start=1):
            where = f"{path}: row {number} (line {line})"
            if len(cells) != len(header):
                raise SweepError(f"{where}: {len(cells)} cells, the header has "
                                 f"{len(header)}; the CSV was edited or cut short")
            row = {"_line": line}
            for column, text in zip(header, cells):
                try:
                    row[column] = _value(column, text, integer_axes, task, swept)
                except _CellError as err:
                    raise SweepError(f"{where}, column {column}: {excerpt(text)} is {err}; "
                                     "the CSV was edited or corrupted (fix the row, or delete "
                                     "it to solve its point again)") from None
            if task is not None and row["verified"] != (row["status"] in ("optimal", "ok")):
                raise SweepError(f"{where}, column verified: {row['verified']} does not go "
                                 f"with status {row['status']!r}; the CSV was edited")
            rows.append(row)
            line = reader.line_num + 1
    except csv.Error as err:
        raise SweepError(f"{path}: line {reader.line_num}: not CSV ({err})") from None
    return rows


def resume_rows(path: str | Path, axes: list[Axis], points: list[dict], tag: str,
                task: str) -> dict[int, dict]:
    """The finished rows of a sweep's CSV, by their point on this grid."""
    index = {tuple(float(p[a.path]) for a in axes): i for i, p in enumerate(points)}
    done: dict[int, dict] = {}
    for number, row in enumerate(read_rows(path, axes, task), start=1):
        where = f"{path}: row {number} (line {row.pop('_line')})"
        if row["problem_digest"] != tag:
            raise SweepError(f"{where}: written for another problem or task (digest "
                             f"{excerpt(row['problem_digest'])}, this sweep's is {tag}); "
                             "refusing to resume from it")
        key = tuple(float(row[a.path]) for a in axes)
        if key not in index:
            at = ", ".join(f"{a.path} = {row[a.path]!r}" for a in axes)
            raise SweepError(f"{where}: the point {at} is not on this sweep's grid; the CSV "
                             "belongs to another sweep")
        if index[key] in done:
            raise SweepError(f"{where}: the point {', '.join(map(repr, key))} is there twice")
        row["point"] = index[key]
        done[index[key]] = row
    return done


class SweepCsv:
    """The CSV a sweep writes as its points finish (nothing at all without a path).

    Parameters
    ----------
    path : path or None
        The CSV; it is locked from construction until `close`.
    columns : list of str
        Its columns.
    """

    def __init__(self, path: str | Path | None, columns: list[str]):
        self.path = Path(path) if path is not None else None
        self.columns = columns
        self.lost: str | None = None     # why the last write failed, if it did
        self.rescued: Path | None = None
        self._cost = self._end = 0.0
        self._dirty = False
        self._lock = FileLock(self.path) if self.path is not None else None
        if self._lock is not None:
            try:
                self._lock.acquire()
            except OutputError as err:
                raise SweepError(str(err)) from None

    def save(self, rows: list[dict], force: bool = False) -> None:
        """Rewrite the CSV, unless writing would take more than ~10 % of the time.

        Small sweeps are written after every point; a huge CSV is rewritten at
        most every ten times its own write time, and always at the end.  A
        write that fails is reported once on standard error; the rows stay in
        memory and the next write tries again.
        """
        self._dirty = True
        now = time.perf_counter()
        if self.path is None or not force and now - self._end < 10 * self._cost:
            return
        try:
            write_atomic(self.path, rows_to_csv(rows, self.columns))
        except OutputError as err:
            if self.lost is None:
                print(f"warning: {err}; the finished points are kept and written again "
                      "when it can be", file=sys.stderr)
            self.lost = err.reason
            self._end = time.perf_counter()
            return
        self.lost = None
        self._cost, self._end, self._dirty = time.perf_counter() - now, time.perf_counter(), False

    def close(self, rows: list[dict]) -> None:
        """Write the CSV a last time (or a rescue file) and release the lock."""
        try:
            if self._dirty:
                self.save(rows, force=True)
            if self.lost is not None and rows:
                self.rescued = self._rescue(rows)
        finally:
            if self._lock is not None:
                self._lock.release()

    def _rescue(self, rows: list[dict]) -> Path | None:
        name = f"{self.path.stem}.rescued{self.path.suffix or '.csv'}"
        for directory in (Path.cwd(), Path(tempfile.gettempdir())):
            try:
                write_atomic(directory / name, rows_to_csv(rows, self.columns))
            except OutputError:
                continue
            print(f"warning: {self.path} could not be written ({self.lost}); the {len(rows)} "
                  f"finished points are in {directory / name}; continue with --csv "
                  f"{directory / name} --resume", file=sys.stderr)
            return directory / name
        return None

    def check(self) -> None:
        """`OutputError` naming the CSV (and the rescue file) if its last write failed."""
        if self.lost is not None:
            where = (f"; the finished points are in {self.rescued}" if self.rescued else
                     "; the finished points could not be written anywhere")
            raise OutputError(self.path, f"{self.lost}{where}")


__all__ = ["COLUMN_UNITS", "STATUSES", "SweepCsv", "read_rows", "resume_rows"]
