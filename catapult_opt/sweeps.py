"""Parameter sweeps and design studies: many optimise or simulate calls over a grid.

The grid (`sweep_grid.serpentine`) is solved in boustrophedon order, each point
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
keeps them, and ``resume=True`` skips them.  The table and its CSV are
`sweep_table`'s.
"""

from __future__ import annotations

import multiprocessing as mp
import queue as queue_module
import signal
import time
from collections.abc import Callable
from pathlib import Path

from .continuation import DEGREE, positions_on_line, predicted
from .errors import GridError, ProblemError, SweepError
from .problem import Problem, from_dict, load_problem
from .progress import Progress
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
        figures = figure_columns(perf) if perf is not None else {}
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
    section = problem.sweep
    if vary is None:
        if section is None:
            raise SweepError(f"{problem.source}: nothing to vary; give vary (--vary "
                             "PATH=START:STOP:COUNT) or a sweep section in the problem file")
        axes = list(section.axes)
    else:
        axes = vary if isinstance(vary, list) else axes_of(dict(vary))
    task = task or (section and section.task) or ("optimise" if problem.optimisation
                                                  else "simulate")
    if task not in TASKS:
        raise SweepError(f"task {task!r}: expected one of {', '.join(TASKS)}")
    if task == "optimise" and problem.optimisation is None:
        raise ProblemError(problem.source, ["optimise: missing section; a sweep with task "
                                            "optimise needs optimise.objective and "
                                            "optimise.variables"])
    workers = int(workers or (section and section.workers) or 1)
    if workers < 1:
        raise SweepError(f"workers = {workers}: expected an integer >= 1")
    plot = section.plot if section is not None else {}
    for key in ("x", "y", "series"):
        if plot.get(key) and plot[key] not in columns_of(axes):
            raise SweepError(f"sweep.plot.{key} = {plot[key]!r}: not a column of this sweep "
                             f"(columns: {', '.join(columns_of(axes))})")
    points = serpentine(axes)
    problems = _validate_points(problem, points)
    tag = digest(problem, task)
    done: dict[int, dict] = {}
    if resume and csv_path is None:
        raise SweepError("resume needs the CSV of the sweep to continue (--csv OUT)")
    store = SweepCsv(csv_path, columns_of(axes))  # locked: a second writer is refused
    try:
        if resume and Path(csv_path).exists():
            done = resume_rows(csv_path, axes, points, tag, task)
    except BaseException:
        store.close([])
        raise
    settings = SweepSettings(task, workers)
    result = SweepResult(problem, axes, settings, [], resumed=len(done))
    pending = [(i, values) for i, values in enumerate(points) if i not in done]
    bar = Progress(len(points), f"sweep {problem.name}", enabled=progress)
    t0 = time.perf_counter()

    def record(row: dict) -> None:
        done[row["point"]] = row
        result.solved.append(row["point"])
        store.save([done[i] for i in sorted(done)])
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
        # also on Ctrl-C or an error: every finished point written (or rescued)
        store.close([done[i] for i in sorted(done)])
        bar.close()
        result.wall_time = time.perf_counter() - t0
    store.check()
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
