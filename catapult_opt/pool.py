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
import signal
from collections import deque
from collections.abc import Callable
from multiprocessing.connection import wait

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
            rows.send(("row", run, solver.solve(point, values)))
    except BaseException as err:
        rows.send(("error", run, f"{type(err).__name__}: {err}"))
    rows.send(("done", run, None))
    rows.close()


def solve_runs(runs: list[list], document: dict, source: str, task: str,
               record: Callable[[dict], None]) -> None:
    """Solve each run in its own process; ``record`` each row as it comes.

    Each process writes to a pipe of its own: a process killed in the middle
    of a write breaks only its own pipe (a queue shared by every process
    would stay locked, and every other writer with it).  Raises
    `ClusterError` when a run's processes died `ATTEMPTS` times or a worker
    failed, and `interrupts.Interrupted` on a signal; either way every
    process is ended and every row received is recorded.
    """
    ctx = mp.get_context("spawn")
    left = {k: deque(run) for k, run in enumerate(runs)}  # points not yet back
    attempts = dict.fromkeys(left, 0)
    procs: dict[int, mp.Process] = {}
    readers: dict = {}  # reading end -> run

    def start(k: int) -> None:
        attempts[k] += 1
        reader, writer = ctx.Pipe(duplex=False)
        procs[k] = ctx.Process(target=_worker, args=(document, source, task, list(left[k]),
                                                     writer, k), daemon=True)
        procs[k].start()
        writer.close()  # the child's now: its death closes the pipe
        readers[reader] = k

    for k in left:
        start(k)
    running, errors = set(left), []
    try:
        while running:
            interrupts.check()
            for reader in wait(list(readers), timeout=POLL):
                k = readers[reader]
                try:
                    kind, _, payload = reader.recv()
                except (EOFError, OSError):  # the process died: the rest of its run again
                    del readers[reader]
                    reader.close()
                    procs[k].join(timeout=5)
                    _restart(k, running, procs, left, attempts, start)
                    continue
                if kind == "row":
                    record(payload)
                    if left[k] and left[k][0][0] == payload["point"]:
                        left[k].popleft()
                elif kind == "error":
                    errors.append(payload)
                else:
                    running.discard(k)
                    del readers[reader]
                    reader.close()
    finally:
        for p in procs.values():
            if p.is_alive():
                p.terminate()
        for p in procs.values():
            p.join(timeout=5)
        for reader in readers:
            reader.close()
    if errors:
        raise ClusterError(f"a sweep worker failed: {errors[0]}")


def _restart(k: int, running: set, procs: dict, left: dict, attempts: dict,
             start: Callable[[int], None]) -> None:
    """Give a dead process's run a new process for its points not yet back."""
    if not left[k]:
        running.discard(k)
    elif attempts[k] < ATTEMPTS:
        start(k)
    else:
        raise ClusterError(f"the worker processes of a run died {ATTEMPTS} times (last exit "
                           f"code {procs[k].exitcode}); {len(left[k])} of its points are not "
                           "solved")
