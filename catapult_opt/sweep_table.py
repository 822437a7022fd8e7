"""The table of a sweep: its columns and units, its CSV, and matching a CSV to a grid.

One row per grid point: ``point`` (its place in the serpentine order), the
swept paths, then `COLUMN_UNITS`.  Floats are written with ``repr`` so that
they read back exactly; every row carries the fingerprint (`digest`) of the
problem and task, so that a CSV is resumed only by the sweep that wrote it.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .files import write_atomic, write_json
from .problem import Problem
from .sweep_grid import Axis
from .vocabulary import DESIGN_VARIABLES, FIGURES, REQUIREMENTS

TASKS = ("optimise", "simulate")
#: every column after the swept paths, with its unit
COLUMN_UNITS = {
    "status": "-", "verified": "-", "objective": "-",
    **{name: unit for name, (unit, _) in FIGURES.items()},
    **{f"margin.{r.name}": r.unit for r in REQUIREMENTS.values()},
    **{f"design.{v.parameter}": v.unit for v in DESIGN_VARIABLES.values()},
    "solves": "-", "iterations": "-", "solve_time": "s", "time": "s", "start": "-",
    "message": "-", "problem_digest": "-",
}
COLUMN_LABELS = {
    **{name: label for name, (_, label) in FIGURES.items()},
    **{f"margin.{r.name}": f"{r.label} margin" for r in REQUIREMENTS.values()},
    **{f"design.{v.parameter}": v.label for v in DESIGN_VARIABLES.values()},
    "iterations": "IPOPT iterations", "solve_time": "IPOPT time", "time": "wall time per point",
}
_INTS = {f"design.{v.parameter}" for v in DESIGN_VARIABLES.values() if v.integer} | {
    "solves", "iterations", "point"}
_BOOLS = {"verified"}
_TEXT = {"status", "start", "message", "problem_digest"}
#: statuses of a point that finished without an answer the user can trust
TROUBLE = ("failed", "unverified")


@dataclass(frozen=True)
class SweepSettings:
    """How a sweep runs.

    Attributes
    ----------
    task : str
        ``"optimise"`` (each point a verified optimum) or ``"simulate"``.
    workers : int
        Processes; 1 solves in this process (on a cluster: its workers' threads).
    scheduler : str or None
        The Dask scheduler's address, for a sweep run on a cluster.
    """

    task: str = "optimise"
    workers: int = 1
    scheduler: str | None = None


@dataclass
class SweepResult:
    """The table of a sweep: one row per grid point, in the order solved.

    Attributes
    ----------
    problem : Problem
        The base problem.
    axes : list of Axis
        The swept keys and their values.
    settings : SweepSettings
        Task and workers.
    rows : list of dict
        One per point: ``point`` (its place in the serpentine order), the swept
        paths, then the columns of `COLUMN_UNITS`.
    wall_time : float
        Seconds the sweep took in this run (resumed points excluded).
    resumed : int
        Points read back from the CSV rather than solved in this run.
    solved : list of int
        The points solved in this run, in the order they finished.
    """

    problem: Problem
    axes: list[Axis]
    settings: SweepSettings
    rows: list[dict]
    wall_time: float = 0.0
    resumed: int = 0
    solved: list[int] = field(default_factory=list)

    @property
    def columns(self) -> list[str]:
        """The CSV columns: ``point``, the swept paths, then `COLUMN_UNITS`."""
        return columns_of(self.axes)

    @property
    def objective(self) -> str | None:
        """The objective as written (``"maximise uav.mass"``), for task optimise."""
        o = self.problem.optimisation
        return o.objective.text if o is not None and self.settings.task == "optimise" else None

    def unit(self, column: str) -> str:
        """The unit of a column (a swept path's from the schema)."""
        self._check_column(column, "column")
        for a in self.axes:
            if a.path == column:
                return a.unit
        if column == "objective" and self.objective:
            return self.problem.optimisation.objective.unit
        return COLUMN_UNITS.get(column, "-")

    def column(self, name: str) -> list:
        """One column's values, in row order."""
        self._check_column(name, "name")
        return [row.get(name) for row in self.rows]

    def count(self, status: str) -> int:
        """How many points have this status."""
        if not isinstance(status, str):
            raise TypeError(f"status: expected text such as 'optimal', got {status!r}")
        return sum(row["status"] == status for row in self.rows)

    def _check_column(self, name, parameter: str) -> None:
        if not isinstance(name, str):
            raise TypeError(f"{parameter}: expected a column name (text), got {name!r}")
        if name not in self.columns:
            raise ValueError(f"{parameter} = {name!r}: not a column of this sweep (columns: "
                             f"{', '.join(self.columns)})")

    @property
    def ok(self) -> bool:
        """No point failed or went unverified, and at least one was verified."""
        return (any(row["verified"] for row in self.rows)
                and not any(row["status"] in TROUBLE for row in self.rows))

    def to_csv(self) -> str:
        """The table as CSV text (floats as repr, so they read back exactly)."""
        return rows_to_csv(self.rows, self.columns)

    def write_csv(self, path: str | Path) -> None:
        write_atomic(path, self.to_csv())

    def to_dict(self) -> dict:
        """Plain data for JSON: the grid, each column's unit and the rows."""
        return {"problem": self.problem.name, "task": self.settings.task,
                "objective": self.objective,
                "vary": {a.path: {"unit": a.unit, "values": list(a.values)} for a in self.axes},
                "units": {c: self.unit(c) for c in self.columns},
                "wall_time": self.wall_time, "resumed": self.resumed, "rows": self.rows}

    def write_json(self, path: str | Path) -> None:
        write_json(path, self.to_dict())

    def to_pandas(self, only_verified: bool = True):
        """The table as a pandas DataFrame, in grid order (needs pandas).

        Grid order: the first swept key slowest, each key's values in the
        order given (the rows are in the serpentine order solved).  Numeric
        columns are int64 or float64 (pandas' Int64 for an integer column with
        gaps), ``verified`` bool, text columns objects.  With
        ``only_verified`` (task optimise), the objective, figures, margins and
        design of a point without a verified optimum are NaN: what it reached
        is not a design that works (`rows` keep them).  ``attrs["units"]``
        maps each column to its unit.
        """
        from .arguments import flag_arg
        from .frames import sweep_frame

        return sweep_frame(self, flag_arg(only_verified, "only_verified"))

    def to_xarray(self, only_verified: bool = True):
        """The table as an xarray Dataset with one dimension per swept key (needs xarray).

        The coordinates are each key's values in the order given; every other
        column is a variable over them (NaN or None where a point is
        missing), with its unit in ``attrs["units"]``.  ``only_verified`` as
        in `to_pandas`.
        """
        from .arguments import flag_arg
        from .frames import sweep_dataset

        return sweep_dataset(self, flag_arg(only_verified, "only_verified"))


def columns_of(axes: list[Axis]) -> list[str]:
    """The CSV columns of a sweep over ``axes``."""
    return ["point", *(a.path for a in axes), *COLUMN_UNITS]


def rows_to_csv(rows: list[dict], columns: list[str]) -> str:
    """CSV text of ``rows``; None and non-finite numbers become empty cells."""
    out = io.StringIO()
    writer = csv.DictWriter(out, columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if v is None or (isinstance(v, float) and not math.isfinite(v))
                             else v) for k, v in row.items()})
    return out.getvalue()


def read_csv(path: str | Path, axes: list[Axis]) -> list[dict]:
    """Rows of a sweep CSV written by `sweep`, with their types restored and checked."""
    from .sweep_csv import read_rows  # it builds on this module's columns

    rows = read_rows(path, axes)
    for row in rows:
        row.pop("_line")
    return rows


def digest(problem: Problem, task: str) -> str:
    """A short fingerprint of the problem (its sweep section and name aside) and task."""
    doc = {k: v for k, v in problem.document.items() if k not in ("sweep", "name")}
    text = json.dumps(doc, sort_keys=True, default=str) + task
    return hashlib.sha256(text.encode()).hexdigest()[:12]


# -- one point ------------------------------------------------------------------
def figure_columns(perf, scenarios: dict | None = None) -> dict:
    """The figure and margin columns of a row, from a simulated launch's performance.

    For a robust design (``scenarios``: name -> Verification) the rail is the
    longest launch's and each margin the smallest over the scenarios; the
    other figures are the nominal launch's.
    """
    row = {"rail_length": perf.rail_length, "release_speed": perf.release_speed,
           "required_release_speed": perf.required_release_speed,
           "peak_acceleration_g": perf.peak_acceleration_g,
           **{f"margin.{name}": perf.margins.get(name) for name in REQUIREMENTS}}
    if scenarios:
        perfs = [v.performance for v in scenarios.values()]
        row["rail_length"] = max(p.rail_length for p in perfs)
        for name in REQUIREMENTS:
            margins = [p.margins[name] for p in perfs if name in p.margins]
            row[f"margin.{name}"] = min(margins) if margins else None
    return row


def design_columns(design: dict) -> dict:
    """The design columns of a row, from a design dict (`vocabulary.design_of`)."""
    return {f"design.{k}": v for k, v in design.items()}


def message_column(text: str, perf) -> str:
    """The message column: a diagnosis or failure, then the launch's physics warnings."""
    warnings = [f"warning: {w}" for w in (perf.warnings if perf is not None else ())]
    return "; ".join([text] * bool(text) + warnings)
