"""Sweeps on this machine's cores: one spawned process per run of the serpentine order.

``sweep --workers N`` cuts the ordered grid into N contiguous runs and
solves each in a process of its own (spawned, so safe on every platform),
which builds its `sweeps.PointSolver` and sends back each row as soon as it
is solved.  This pool, rather than a Dask LocalCluster, serves local
workers because it starts and stops faster: on the 164-point envelope study
a LocalCluster of two workers took longer than the pool (docs/cluster.md
has the figures); Dask serves sweeps on a cluster (`cluster`).

Faults.  A worker process that dies (kill -9, out of memory) loses only
the point it was solving: a new process takes over the run's points that
have not come back, up to `ATTEMPTS` times per run.  On an interrupt the
processes are ended after the rows already sent are recorded.
"""

from __future__ import annotations

import multiprocessing as mp
import queue as queue_module
import signal
import time
from collections import deque
from collections.abc import Callable

from . import interrupts
from .errors import ClusterError

#: processes a run may use up before the sweep gives up on it
ATTEMPTS = 3
#: seconds between the sweep's looks for a signal or a dead process
POLL = 0.1


def _worker(document: dict, source: str, task: str, points: list, rows, run: int) -> None:
    """A worker process: solve a contiguous run of points, sending each row back."""
    from .sweeps import point_solver

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the sweep's to handle
    try:
        solver = point_solver(document, source, task)
        for point, values in points:
            rows.put(("row", run, solver.solve(point, values)))
    except BaseException as err:
        rows.put(("error", run, f"{type(err).__name__}: {err}"))
    rows.put(("done", run, None))


def solve_runs(runs: list[list], document: dict, source: str, task: str,
               record: Callable[[dict], None]) -> None:
    """Solve each run in its own process; ``record`` each row as it comes.

    Raises `ClusterError` when a run's processes died `ATTEMPTS` times or a
    worker failed, and `interrupts.Interrupted` on a signal; either way every
    process is ended and every row received is recorded.
    """
    ctx = mp.get_context("spawn")
    rows = ctx.Queue()
    left = {k: deque(run) for k, run in enumerate(runs)}  # points not yet back
    attempts = dict.fromkeys(left, 0)
    procs: dict[int, mp.Process] = {}

    def start(k: int) -> None:
        attempts[k] += 1
        procs[k] = ctx.Process(target=_worker, args=(document, source, task, list(left[k]),
                                                     rows, k), daemon=True)
        procs[k].start()

    for k in left:
        start(k)
    running, errors = set(left), []
    try:
        while running:
            interrupts.check()
            try:
                kind, k, payload = rows.get(timeout=POLL)
            except queue_module.Empty:
                _restart_dead(running, procs, left, attempts, rows, start)
                continue
            if kind == "row":
                record(payload)
                if left[k] and left[k][0][0] == payload["point"]:
                    left[k].popleft()
            elif kind == "error":
                errors.append(payload)
            else:
                running.discard(k)
    finally:
        for p in procs.values():
            if p.is_alive():
                p.terminate()
        for p in procs.values():
            p.join(timeout=5)
        rows.close()
    if errors:
        raise ClusterError(f"a sweep worker failed: {errors[0]}")


def _restart_dead(running: set, procs: dict, left: dict, attempts: dict, rows,
                  start: Callable[[int], None]) -> None:
    """Give the run of each process that died a new process for its points not yet back."""
    dead = [k for k in running if not procs[k].is_alive()]
    if not dead:
        return
    time.sleep(0.2)  # a row or "done" may still be in the pipe
    if not rows.empty():
        return
    for k in dead:
        if not left[k]:
            running.discard(k)
        elif attempts[k] < ATTEMPTS:
            start(k)
        else:
            raise ClusterError(f"the worker processes of a run died {ATTEMPTS} times (last "
                               f"exit code {procs[k].exitcode}); {len(left[k])} of its points "
                               "are not solved")
