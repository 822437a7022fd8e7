"""Parameter sweeps and design studies: many optimise or simulate calls over a grid.

The grid (`grid.serpentine`) is solved in boustrophedon order, each point
warm-started from the one before it (moved on along the sweep by
`continuation.predicted` where the sweep goes straight on).  A point whose
warm-started solve does not give a verified optimum is solved again cold
before it is called infeasible or failed, unless its warm start was itself a
converged infeasible point (one already confirmed cold) and every solve
converged to infeasible again.  Several workers are processes (spawned, so
safe on every platform), each with its own `Optimiser` and hence its own
NLPs: CasADi objects are neither thread-safe nor cheap to pickle, so workers
receive the problem document and the points, and send back plain rows.  Each
worker takes a contiguous run of the ordered grid, so its warm starts still chain.

Finished rows are written to the CSV (atomically, rewritten as each point
finishes; for a CSV so large that rewriting it would cost more than a tenth of
the run, less often, and always when the sweep stops), so an interrupted sweep
keeps them, and ``resume=True`` skips them.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import multiprocessing as mp
import queue as queue_module
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .continuation import DEGREE, positions_on_line, predicted
from .grid import Axis, GridError, axes_of, serpentine
from .problem import Problem, ProblemError, from_dict, load_problem
from .progress import Progress
from .report import OBJECTIVE_UNITS, write_atomic, write_json

TASKS = ("optimise", "simulate")
DESIGN = ("cord_count", "brake_force", "release_position", "uav_mass", "stretch", "elevation")
#: every column after the swept paths, with its unit
COLUMN_UNITS = {
    "status": "-", "verified": "-", "objective": "-", "rail_length": "m",
    "release_speed": "m/s", "required_release_speed": "m/s", "peak_acceleration_g": "g",
    "margin.acceleration": "g", "margin.release_speed": "m/s", "margin.rail_length": "m",
    "design.cord_count": "-", "design.brake_force": "N", "design.release_position": "m",
    "design.uav_mass": "kg", "design.stretch": "-", "design.elevation": "deg",
    "solves": "-", "iterations": "-", "solve_time": "s", "time": "s", "start": "-",
    "message": "-", "problem_digest": "-",
}
COLUMN_LABELS = {
    "rail_length": "rail length needed", "release_speed": "release speed (simulated)",
    "required_release_speed": "required release speed, stall_margin x v_stall",
    "peak_acceleration_g": "peak acceleration, UAV aboard",
    "margin.acceleration": "acceleration margin", "margin.release_speed": "release-speed margin",
    "margin.rail_length": "rail-length margin", "design.cord_count": "cord count n",
    "design.brake_force": "brake force F_BR", "design.release_position": "release position x_F",
    "design.uav_mass": "UAV mass m_UAV", "design.stretch": "start stretch",
    "design.elevation": "rail elevation alpha", "iterations": "IPOPT iterations",
    "solve_time": "IPOPT time", "time": "wall time per point",
}
_INTS = {"design.cord_count", "solves", "iterations", "point"}
_BOOLS = {"verified"}
_TEXT = {"status", "start", "message", "problem_digest"}
#: statuses of a point that finished without an answer the user can trust
TROUBLE = ("failed", "unverified")


class SweepError(ValueError):
    """A sweep that cannot run as asked (its CSV belongs to another sweep, ...)."""


@dataclass(frozen=True)
class SweepSettings:
    """How a sweep runs.

    Attributes
    ----------
    task : str
        ``"optimise"`` (each point a verified optimum) or ``"simulate"``.
    workers : int
        Processes; 1 solves in this process.
    """

    task: str = "optimise"
    workers: int = 1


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
        return o.objective if o is not None and self.settings.task == "optimise" else None

    def unit(self, column: str) -> str:
        """The unit of a column (a swept path's from the schema)."""
        for a in self.axes:
            if a.path == column:
                return a.unit
        if column == "objective" and self.objective:
            return OBJECTIVE_UNITS[self.problem.optimisation.measure]
        return COLUMN_UNITS.get(column, "-")

    def column(self, name: str) -> list:
        """One column's values, in row order."""
        return [row.get(name) for row in self.rows]

    def count(self, status: str) -> int:
        """How many points have this status."""
        return sum(row["status"] == status for row in self.rows)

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
    """Rows of a sweep CSV written by `sweep`, with their types restored."""
    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in columns_of(axes) if c not in (reader.fieldnames or [])]
        if missing:
            raise SweepError(f"{path}: not the CSV of this sweep (no column "
                             f"{', '.join(missing)})")
        integer = {a.path for a in axes if all(isinstance(v, int) for v in a.values)}
        rows = []
        for raw in reader:
            row = {}
            for key, text in raw.items():
                if key in _TEXT:
                    row[key] = text
                elif text == "":
                    row[key] = None
                elif key in _BOOLS:
                    row[key] = text == "True"
                elif key in _INTS or key in integer:
                    row[key] = int(float(text))
                else:
                    row[key] = float(text)
            rows.append(row)
    return rows


def digest(problem: Problem, task: str) -> str:
    """A short fingerprint of the problem (its sweep section and name aside) and task."""
    doc = {k: v for k, v in problem.document.items() if k not in ("sweep", "name")}
    text = json.dumps(doc, sort_keys=True, default=str) + task
    return hashlib.sha256(text.encode()).hexdigest()[:12]


# -- one point ------------------------------------------------------------------
class PointSolver:
    """Solves the points of one contiguous run of the grid, each warm from the last.

    Parameters
    ----------
    document : dict
        The base problem's validated document (plain data, so it crosses processes).
    source : str
        Where the base problem came from, for messages.
    task : str
        ``"optimise"`` or ``"simulate"``.
    """

    def __init__(self, document: dict, source: str, task: str):
        from .optimiser import Optimiser

        self.base = from_dict(document, source)
        self.task = task
        self.optimiser = Optimiser()
        self.tag = digest(self.base, task)
        self.warm = None     # the last converged result of this run
        self.history = []    # (values, result) of the last converged results, oldest first

    def solve(self, point: int, values: dict, problem: Problem | None = None) -> dict:
        """The row of one grid point (``problem``: the point's problem, if built already)."""
        t0 = time.perf_counter()
        problem = problem or self.base.with_values(values)
        row = {"point": point, **values, "problem_digest": self.tag}
        if self.task == "simulate":
            row.update(self._simulate(problem))
        else:
            row.update(self._optimise(problem, values))
        row["time"] = time.perf_counter() - t0
        return row

    def _simulate(self, problem: Problem) -> dict:
        from .dynamics import parameter_values
        from .optimiser import _design
        from .performance import simulate

        _, perf = simulate(problem, self.optimiser.simulator(problem))
        status = ("launch fails" if perf.failure else "ok" if perf.feasible
                  else "requirements not met")
        return {"status": status, "verified": perf.feasible, "objective": None,
                **_figures(perf, problem), **_design_columns(_design(parameter_values(
                    problem.launcher))), "solves": 0, "iterations": 0, "solve_time": 0.0,
                "start": "-", "message": perf.failure or ""}

    def _warm_start(self, values: dict):
        """The last converged result, moved on along the sweep where it goes straight on."""
        for k in range(len(self.history), 1, -1):  # the longest run on one line
            t = positions_on_line([v for v, _ in self.history[-k:]], values)
            if t is not None:
                return predicted([r for _, r in self.history[-k:]], t[:-1], t[-1])
        return self.warm

    def _optimise(self, problem: Problem, values: dict) -> dict:
        attempts = []
        starts = [self.warm, None] if self.warm is not None else [None]
        for warm in starts:
            try:
                start = self._warm_start(values) if warm is not None else None
                result = self.optimiser.optimise(problem, warm=start)
            except Exception as err:  # a point that breaks must not end the sweep
                attempts.append((warm, None, f"{type(err).__name__}: {err}"))
                continue
            attempts.append((warm, result, ""))
            if result.feasible or warm is not None and _still_infeasible(warm, result):
                break
        warm, result, message = attempts[-1]
        solves = sum(r.solver["solves"] for _, r, _ in attempts if r is not None)
        iterations = sum(r.solver["iterations"] for _, r, _ in attempts if r is not None)
        solve_time = sum(r.solver["time"] for _, r, _ in attempts if r is not None)
        start = ("warm" if warm is not None else "cold after warm" if len(attempts) > 1
                 else "cold")
        counts = {"solves": solves, "iterations": iterations, "solve_time": solve_time,
                  "start": start}
        if result is None:
            return {"status": "failed", "verified": False, "objective": None,
                    "message": message, **counts}
        if result.feasible or _infeasible(result):
            self.warm = result
            self.history = [*self.history[-DEGREE:], (values, result)]
        status = ("optimal" if result.feasible else "unverified" if result.feasible_counts
                  else "infeasible")
        perf = result.verified.performance if result.verified is not None else None
        figures = _figures(perf, problem) if perf is not None else {}
        return {"status": status, "verified": bool(result.feasible),
                "objective": result.objective, **figures, **_design_columns(result.design),
                "message": "; ".join(result.diagnosis), **counts}


def _infeasible(result) -> bool:
    """Every solve converged and no cord count can meet the requirements."""
    return (not result.feasible and not result.feasible_counts and result.search is not None
            and result.search.converged)


def _still_infeasible(warm, result) -> bool:
    """A converged infeasible answer warm-started from one (which was checked cold).

    A warm start from a feasible neighbour that finds no feasible design may
    sit in the wrong basin, so that point is solved cold again; past it, the
    infeasible points warm-start each other without the cold repeat.
    """
    return _infeasible(warm) and _infeasible(result)


def _figures(perf, problem: Problem) -> dict:
    margins = perf.margins
    return {"rail_length": perf.rail_length, "release_speed": perf.release_speed,
            "required_release_speed": problem.requirements.stall_margin * perf.stall_speed,
            "peak_acceleration_g": perf.peak_acceleration_g,
            "margin.acceleration": margins["acceleration"],
            "margin.release_speed": margins["release_speed"],
            "margin.rail_length": margins.get("rail_length")}


def _design_columns(design: dict) -> dict:
    return {f"design.{k}": design[k] for k in DESIGN}


def _worker(document: dict, source: str, task: str, chunk: list, queue, wid: int) -> None:
    """A worker process: solve a contiguous run of points, sending each row back."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops us
    try:
        solver = PointSolver(document, source, task)
        for point, values in chunk:
            queue.put(("row", wid, solver.solve(point, values)))
    except BaseException as err:
        queue.put(("error", wid, f"{type(err).__name__}: {err}"))
    queue.put(("done", wid, None))


def chunks(items: list, n: int) -> list[list]:
    """``items`` cut into ``n`` contiguous runs of nearly equal length."""
    n = max(1, min(n, len(items)))
    size, extra = divmod(len(items), n)
    out, i = [], 0
    for k in range(n):
        j = i + size + (k < extra)
        out.append(items[i:j])
        i = j
    return out


# -- the sweep --------------------------------------------------------------------
def sweep(problem: Problem | str | Path, vary: dict | list[Axis] | None = None,
          task: str | None = None, workers: int | None = None, *,
          csv_path: str | Path | None = None, resume: bool = False,
          on_row: Callable[[dict, int, int], None] | None = None,
          progress: bool | None = None) -> SweepResult:
    """Solve a problem over the full-factorial grid of ``vary``.

    Parameters
    ----------
    problem : Problem, or a path or shipped name
        The base problem; each point changes the swept keys only.
    vary : dict or list of Axis, optional
        Dotted problem-file path -> values (a list, ``"START:STOP:COUNT"`` or
        ``"V1,V2"``), in the key's own unit, e.g. ``{"uav.mass": [150, 160]}``
        (kg).  Default: the problem file's ``sweep.vary``.
    task : {"optimise", "simulate"}, optional
        Default: ``sweep.task``, else optimise if the problem has an
        ``optimise`` section, else simulate.
    workers : int, optional
        Processes; default ``sweep.workers`` or 1 (solve in this process).
    csv_path : path, optional
        CSV rewritten atomically as each point finishes.
    resume : bool
        Read the finished points from ``csv_path`` and solve only the others.
    on_row : callable, optional
        ``on_row(row, done, total)`` after each point is recorded (a hook for
        progress reports; an exception raised there stops the sweep, the CSV
        keeping every finished point).
    progress : bool, optional
        Progress bar on standard error; default: when it is a terminal.

    Returns
    -------
    SweepResult
        The table, rows in the serpentine order of the grid.
    """
    if not isinstance(problem, Problem):
        problem = load_problem(problem)
    section = problem.document.get("sweep") or {}
    if vary is None:
        if not section:
            raise SweepError(f"{problem.source}: nothing to vary; give vary (--vary "
                             "PATH=START:STOP:COUNT) or a sweep section in the problem file")
        vary = section["vary"]
    axes = vary if isinstance(vary, list) else axes_of(dict(vary))
    task = task or section.get("task") or ("optimise" if problem.optimisation else "simulate")
    if task not in TASKS:
        raise SweepError(f"task {task!r}: expected one of {', '.join(TASKS)}")
    if task == "optimise" and problem.optimisation is None:
        raise ProblemError(problem.source, ["optimise: missing section; a sweep with task "
                                            "optimise needs optimise.objective and "
                                            "optimise.variables"])
    workers = int(workers or section.get("workers") or 1)
    if workers < 1:
        raise SweepError(f"workers = {workers}: expected an integer >= 1")
    plot = section.get("plot") or {}
    for key in ("x", "y", "series"):
        if plot.get(key) and plot[key] not in columns_of(axes):
            raise SweepError(f"sweep.plot.{key} = {plot[key]!r}: not a column of this sweep "
                             f"(columns: {', '.join(columns_of(axes))})")
    points = serpentine(axes)
    problems = _validate_points(problem, points)
    tag = digest(problem, task)
    done: dict[int, dict] = {}
    if resume:
        if csv_path is None:
            raise SweepError("resume needs the CSV of the sweep to continue (--csv OUT)")
        if Path(csv_path).exists():
            done = _finished(read_csv(csv_path, axes), axes, points, tag, csv_path)
    settings = SweepSettings(task, workers)
    result = SweepResult(problem, axes, settings, [], resumed=len(done))
    pending = [(i, values) for i, values in enumerate(points) if i not in done]
    bar = Progress(len(points), f"sweep {problem.name}", enabled=progress)
    t0 = time.perf_counter()

    writes = {"cost": 0.0, "end": 0.0, "dirty": False}

    def save(force: bool = False) -> None:
        """Rewrite the CSV, unless writing would take more than ~10 % of the time.

        Small sweeps are written after every point; a huge CSV is rewritten at
        most every ten times its own write time, and always at the end.
        """
        writes["dirty"] = True
        now = time.perf_counter()
        if csv_path is None or not force and now - writes["end"] < 10 * writes["cost"]:
            return
        write_atomic(csv_path, rows_to_csv([done[i] for i in sorted(done)], result.columns))
        writes.update(cost=time.perf_counter() - now, end=time.perf_counter(), dirty=False)

    def record(row: dict) -> None:
        done[row["point"]] = row
        result.solved.append(row["point"])
        save()
        bar.update(len(done))
        if on_row is not None:
            on_row(row, len(done), len(points))

    try:
        if workers == 1 or len(pending) <= 1:
            solver = PointSolver(problem.document, problem.source, task)
            for point, values in pending:
                record(solver.solve(point, values, problems[point]))
        else:
            _parallel(problem, task, chunks(pending, workers), record)
    finally:
        if writes["dirty"]:
            save(force=True)  # also on Ctrl-C or an error: every finished point kept
        bar.close()
        result.wall_time = time.perf_counter() - t0
    result.rows = [done[i] for i in sorted(done)]
    return result


def _validate_points(problem: Problem, points: list[dict]) -> list[Problem]:
    """The problem of every point; all faults reported at once, before any solve."""
    errors: list[str] = []
    problems = []
    for values in points:
        try:
            problems.append(problem.with_values(values))
        except ProblemError as err:
            at = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            errors += [f"at the sweep point {at}: {e}" for e in err.errors]
    if errors:
        raise ProblemError(problem.source, sorted(set(errors), key=errors.index)[:20])
    return problems


def _finished(rows: list[dict], axes: list[Axis], points: list[dict], tag: str,
              path) -> dict[int, dict]:
    """The rows of a CSV matched to the points of this grid."""
    index = {tuple(float(p[a.path]) for a in axes): i for i, p in enumerate(points)}
    done = {}
    for row in rows:
        if row["problem_digest"] != tag:
            raise SweepError(f"{path}: written for another problem or task (digest "
                             f"{row['problem_digest']}, this sweep's is {tag}); refusing to "
                             "resume from it")
        key = tuple(float(row[a.path]) for a in axes)
        if key not in index:
            at = ", ".join(f"{a.path} = {row[a.path]!r}" for a in axes)
            raise SweepError(f"{path}: the point {at} is not on this sweep's grid; "
                             "the CSV belongs to another sweep")
        row["point"] = index[key]
        done[index[key]] = row
    return done


def _parallel(problem: Problem, task: str, runs: list[list], record) -> None:
    """Solve each run of points in its own spawned process; record rows as they come."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(problem.document, problem.source, task, run,
                                               queue, k), daemon=True)
             for k, run in enumerate(runs)]
    for p in procs:
        p.start()
    running, errors = set(range(len(procs))), []
    try:
        while running:
            try:
                kind, wid, payload = queue.get(timeout=0.5)
            except queue_module.Empty:
                dead = [k for k in running if not procs[k].is_alive()]
                if dead and queue.empty():
                    time.sleep(0.2)  # a row or "done" may still be in the pipe
                    if queue.empty():
                        codes = ", ".join(str(procs[k].exitcode) for k in dead)
                        raise RuntimeError(f"{len(dead)} sweep worker(s) died (exit code "
                                           f"{codes}); the finished points are kept, run "
                                           "again with resume") from None
                continue
            if kind == "row":
                record(payload)
            elif kind == "error":
                errors.append(payload)
            else:
                running.discard(wid)
    finally:
        for p in procs:
            if p.is_alive():
                p.terminate()
            p.join(timeout=5)
        queue.close()
    if errors:
        raise RuntimeError(f"a sweep worker failed: {errors[0]}")


__all__ = ["Axis", "GridError", "PointSolver", "SweepError", "SweepResult", "SweepSettings",
           "sweep"]
