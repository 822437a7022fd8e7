"""Parameter sweeps and design studies: many optimise or simulate calls over a grid.

The grid (`sweep_grid.serpentine`) is solved in boustrophedon order, each point
warm-started from the one before it (moved on along the sweep by
`continuation.predicted` where the sweep goes straight on).  A point whose
warm-started solve does not give a verified optimum is solved again cold
before it is called infeasible or failed, unless its warm start was itself a
converged infeasible point (one already confirmed cold) and every solve
converged to infeasible again.

One worker solves the points in this process.  More workers are processes
of this machine (`pool`); a cluster's scheduler runs the sweep on Dask
(`cluster`).  Either way the ordered grid is cut into contiguous runs
(`runs_of`), each solved by a `PointSolver` of its own (CasADi objects are
neither thread-safe nor cheap to pickle: workers get the problem document
and their points, and send back plain rows), so the warm starts still chain
within each run.

Finished rows are written to the CSV (atomically, rewritten as each point
finishes; for a CSV so large that rewriting it would cost more than a tenth of
the run, less often, and always when the sweep stops), so an interrupted sweep
keeps them, and ``resume=True`` skips them.  SIGINT and SIGTERM stop a sweep
after the solve in progress (`interrupts`), with `SweepInterrupted`.  The
table and its CSV are `sweep_table`'s.
"""

from __future__ import annotations

import signal
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path

from . import interrupts
from .arguments import (
    callable_arg,
    choice_arg,
    describe,
    flag_arg,
    integer_arg,
    optional_flag_arg,
    path_arg,
    problem_arg,
)
from .continuation import SweepMemory
from .errors import ClusterError, GridError, ProblemError, SweepError
from .problem import Problem, from_dict
from .progress import Progress
from .schema import leaf_spec
from .sweep_csv import SweepCsv, resume_rows
from .sweep_grid import Axis, axes_of, serpentine
from .sweep_table import (
    TASKS,
    SweepResult,
    SweepSettings,
    columns_of,
    design_columns,
    digest,
    figure_columns,
    message_column,
)
from .vocabulary import design_of

#: the most workers a sweep may ask for (the schema's bound on sweep.workers)
MAX_WORKERS = int(leaf_spec("sweep.workers").high)


class SweepInterrupted(interrupts.Interrupted):
    """A sweep stopped by SIGINT or SIGTERM (or a KeyboardInterrupt), its finished points kept.

    Attributes
    ----------
    signum : int
        The signal; `exit_code` is 130 for SIGINT, 143 for SIGTERM.
    finished : int
        Points finished, in this run or read back from the CSV: the rows of
        the CSV, if one was given.
    total : int
        Points in the grid.
    csv_path : Path or None
        Where the finished points are.
    result : SweepResult
        The table of the finished points.
    """

    def __init__(self, signum: int, result: SweepResult, total: int, csv_path):
        self.result, self.finished, self.total = result, len(result.rows), total
        self.csv_path = csv_path
        kept = (f"; they are in {csv_path}, and resume=True continues the sweep"
                if csv_path is not None else "")
        super().__init__(signum, f"sweep stopped by {signal.Signals(signum).name} with "
                                 f"{self.finished} of {total} points finished{kept}")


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
        self.optimiser = Optimiser(fast_verification=True)
        self.tag = digest(self.base, task)
        self.start_run()

    def start_run(self) -> None:
        """Forget the warm starts: the next point begins a run of its own."""
        self.warm = None     # the last converged result of this run
        self.memory = SweepMemory()  # warm starts and certified count sets along the run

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
        from .dynamics import PARAMETERS, parameter_values
        from .performance import simulate

        _, perf = simulate(problem, self.optimiser.simulator(problem))
        status = ("launch fails" if perf.failure else "ok" if perf.feasible
                  else "requirements not met")
        design = design_of(dict(zip(PARAMETERS, parameter_values(problem.launcher))))
        return {"status": status, "verified": perf.feasible, "objective": None,
                **figure_columns(perf), **design_columns(design), "solves": 0,
                "iterations": 0, "solve_time": 0.0, "start": "-",
                "message": message_column(perf.failure or "", perf)}

    def _optimise(self, problem: Problem, values: dict) -> dict:
        attempts = []
        starts = [self.warm, None] if self.warm is not None else [None]
        for warm in starts:
            try:
                start = self.memory.warm_start(values) if warm is not None else None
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
            self.memory.record(values, result)
        status = ("optimal" if result.feasible else "unverified" if result.feasible_counts
                  else "infeasible")
        perf = result.verified.performance if result.verified is not None else None
        figures = (figure_columns(perf, result.verified.scenarios) if perf is not None
                   else {})
        return {"status": status, "verified": bool(result.feasible),
                "objective": result.objective, **figures, **design_columns(result.design),
                "message": message_column("; ".join(result.diagnosis), perf), **counts}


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


_SOLVERS: OrderedDict = OrderedDict()  # a process's PointSolvers, by problem and task


def point_solver(document: dict, source: str, task: str) -> PointSolver:
    """The process's `PointSolver` for a problem and task, built on first use.

    All that a worker sets up (the problem, the optimiser with its NLPs and
    simulators) happens here, once per process, however many runs it solves.
    """
    key = (digest(from_dict(document, source), task), source)
    if key not in _SOLVERS:
        _SOLVERS[key] = PointSolver(document, source, task)
        while len(_SOLVERS) > 4:
            _SOLVERS.popitem(last=False)
    _SOLVERS.move_to_end(key)
    return _SOLVERS[key]


def runs_of(pending: list, workers: int, longest: int | None = None) -> list[list]:
    """``pending`` cut into contiguous runs of nearly equal length, one per worker.

    With ``longest``, into a multiple of ``workers`` runs, each at most that long.
    """
    workers = max(1, min(workers, len(pending)))
    n = workers * (-(-len(pending) // (workers * longest)) if longest else 1)
    size, extra = divmod(len(pending), n)
    runs, i = [], 0
    for k in range(n):
        j = i + size + (k < extra)
        runs.append(pending[i:j])
        i = j
    return [r for r in runs if r]


# -- the sweep --------------------------------------------------------------------
def sweep(problem: Problem | str | Path, vary: Mapping | list[Axis] | None = None,
          task: str | None = None, workers: int | None = None, *,
          scheduler=None, csv_path: str | Path | None = None, resume: bool = False,
          on_row: Callable[[dict, int, int], None] | None = None,
          progress: bool | None = None) -> SweepResult:
    """Solve a problem over the full-factorial grid of ``vary``.

    Parameters
    ----------
    problem : Problem, or a path or shipped name
        The base problem; each point changes the swept keys only.
    vary : mapping or list of Axis, optional
        Dotted problem-file path -> values, in the key's own unit: numbers (a
        list, a numpy array, a range, a pandas Series), ``"START:STOP:COUNT"``
        or ``"V1,V2"``; e.g. ``{"uav.mass": np.linspace(150, 160, 3)}`` (kg).
        Default: the problem file's ``sweep.vary``.
    task : {"optimise", "simulate"}, optional
        Default: ``sweep.task``, else optimise if the problem has an
        ``optimise`` section, else simulate.
    workers : int, optional
        1 solves in this process; more start that many worker processes on
        this machine.  Default ``sweep.workers`` or 1.
    scheduler : str or distributed.Client, optional
        Run on an existing Dask cluster instead: its scheduler's address
        (``"tcp://host:8786"``) or a Client.  Default ``sweep.scheduler``.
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
        The table, rows in the serpentine order of the grid (`SweepResult.to_pandas`
        gives them in grid order).

    Raises
    ------
    SweepInterrupted
        On SIGINT or SIGTERM (or a KeyboardInterrupt), after the solve in
        progress, every finished point kept (in the CSV, and in its ``result``).
    ClusterError
        When the cluster's scheduler goes away or a task fails there; the
        finished points are in the CSV.
    """
    with interrupts.deferred():
        return _sweep(problem, vary, task, workers, scheduler, csv_path, resume, on_row,
                      progress)


def _arguments(problem, vary, task, workers, scheduler, csv_path, resume, on_row, progress):
    """Every argument of `sweep` checked, with its defaults from the problem's sweep section."""
    problem = problem_arg(problem)
    task = choice_arg(task, "task", TASKS)
    csv_path = path_arg(csv_path, "csv_path")
    resume = flag_arg(resume, "resume")
    on_row = callable_arg(on_row, "on_row", "a function on_row(row, done, total)")
    progress = optional_flag_arg(progress, "progress")
    if workers is not None:
        workers = integer_arg(workers, "workers", 1, MAX_WORKERS)
    if scheduler is not None and not isinstance(scheduler, str):
        from .cluster import distributed

        if not isinstance(scheduler, distributed().Client):
            raise TypeError("scheduler: expected a Dask scheduler's address (such as "
                            "'tcp://host:8786') or a distributed.Client, got "
                            f"{describe(scheduler)}")
    if isinstance(scheduler, str) and not scheduler.strip():
        raise ValueError("scheduler = '': expected a Dask scheduler's address, such as "
                         "'tcp://host:8786'")
    if scheduler is not None and workers is not None:
        raise ValueError(f"workers = {workers} and scheduler = {scheduler!r}: give one; on a "
                         "cluster the sweep uses the cluster's workers")
    section = problem.sweep
    if vary is None:
        if section is None:
            raise SweepError(f"{problem.source}: nothing to vary; give vary (--vary "
                             "PATH=START:STOP:COUNT) or a sweep section in the problem file")
        axes = list(section.axes)
    elif isinstance(vary, Mapping):
        axes = axes_of(dict(vary))
    elif isinstance(vary, (list, tuple)) and all(isinstance(a, Axis) for a in vary):
        axes = list(vary)
        if not axes:
            raise GridError("vary = []: nothing to vary; give at least one key and its values")
    else:
        raise TypeError("vary: expected a mapping of dotted problem-file paths to values, "
                        "such as {'uav.mass': np.linspace(120, 190, 36)}, or a list of Axis, "
                        f"got {describe(vary)}")
    if len({a.path for a in axes}) < len(axes):
        raise GridError("vary: the same key is given twice")
    task = task or (section and section.task) or ("optimise" if problem.optimisation
                                                  else "simulate")
    if task == "optimise" and problem.optimisation is None:
        raise ProblemError(problem.source, ["optimise: missing section; a sweep with task "
                                            "optimise needs optimise.objective and "
                                            "optimise.variables"])
    if scheduler is None and workers is None:
        scheduler = section.scheduler if section is not None else None
        workers = None if scheduler else (section.workers if section is not None else 1)
    if resume and csv_path is None:
        raise SweepError("resume needs the CSV of the sweep to continue (--csv OUT)")
    return problem, axes, task, workers, scheduler, csv_path, resume, on_row, progress


def _sweep(*args) -> SweepResult:
    problem, axes, task, workers, scheduler, csv_path, resume, on_row, progress = \
        _arguments(*args)
    section = problem.sweep
    plot = section.plot if section is not None else {}
    for key in ("x", "y", "series"):
        if plot.get(key) and plot[key] not in columns_of(axes):
            raise SweepError(f"sweep.plot.{key} = {plot[key]!r}: not a column of this sweep "
                             f"(columns: {', '.join(columns_of(axes))})")
    points = serpentine(axes)
    problems = _validate_points(problem, points)
    tag = digest(problem, task)
    done: dict[int, dict] = {}
    store = SweepCsv(csv_path, columns_of(axes))  # locked: a second writer is refused
    try:
        if resume and Path(csv_path).exists():
            done = resume_rows(csv_path, axes, points, tag, task)
    except BaseException:
        store.close([])
        raise
    settings = SweepSettings(task, workers or 1, scheduler_name(scheduler))
    result = SweepResult(problem, axes, settings, [], resumed=len(done))
    pending = [(i, values) for i, values in enumerate(points) if i not in done]
    bar = Progress(len(points), f"sweep {problem.name}", enabled=progress)
    t0 = time.perf_counter()

    def record(row: dict) -> None:
        if row["point"] in done:  # sent again by a task that Dask ran a second time
            return
        done[row["point"]] = row
        result.solved.append(row["point"])
        store.save([done[i] for i in sorted(done)])
        bar.update(len(done))
        if on_row is not None:
            on_row(row, len(done), len(points))

    try:
        interrupts.check()
        if scheduler is None and (workers == 1 or len(pending) <= 1):
            solver = point_solver(problem.document, problem.source, task)
            solver.start_run()
            for point, values in pending:
                record(solver.solve(point, values, problems[point]))
                interrupts.check()
        elif scheduler is None:
            from . import pool

            pool.solve_runs(runs_of(pending, workers), problem.document, problem.source,
                            task, record)
        elif pending:
            from . import cluster

            with cluster.client_for(scheduler) as client:
                interrupts.check()
                n = cluster.worker_threads(client)
                result.settings = replace(settings, workers=n)
                cluster.solve_runs(client, runs_of(pending, n, cluster.RUN_POINTS),
                                   problem.document, problem.source, task, record)
    except KeyboardInterrupt as err:
        signum = getattr(err, "signum", signal.SIGINT)
        result.rows = [done[i] for i in sorted(done)]  # the CSV: written as the sweep ends
        raise SweepInterrupted(signum, result, len(points), csv_path) from None
    finally:
        # also on Ctrl-C or an error: every finished point written (or rescued)
        store.close([done[i] for i in sorted(done)])
        bar.close()
        result.wall_time = time.perf_counter() - t0
    store.check()
    result.rows = [done[i] for i in sorted(done)]
    return result


def scheduler_name(scheduler) -> str | None:
    """The address a sweep runs on, for its report: None for this machine's own workers."""
    if scheduler is None or isinstance(scheduler, str):
        return scheduler
    return getattr(scheduler, "scheduler", None) and scheduler.scheduler.address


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


__all__ = ["Axis", "ClusterError", "GridError", "PointSolver", "SweepError",
           "SweepInterrupted", "SweepResult", "SweepSettings", "point_solver", "sweep"]
