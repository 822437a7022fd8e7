"""Sweeps on Dask (dask.distributed): runs of the serpentine order as tasks.

A parallel sweep cuts its ordered grid into contiguous runs (`cut`) and
submits each run as one task, on a LocalCluster started for the sweep
(worker processes of one thread each: IPOPT is not thread-safe) or on an
existing cluster through its scheduler's address or a `distributed.Client`.
A task solves its run's points one after another, each warm-started from
the last (`sweeps.PointSolver`), and puts each row on a queue held by the
scheduler as soon as it is solved, so that rows stream back to the sweep,
which writes them to its CSV as they come.

Faults.  After each row the task records on the scheduler how many points of
its run it has sent.  A worker that dies (kill -9) takes only the point it
was solving with it: Dask runs the task again elsewhere, and the new attempt
starts at the first point not yet sent.  A row sent twice (the worker died
between sending it and recording it) is recorded once by the sweep.  If the
scheduler goes away, the sweep stops with `ClusterError`, every finished
point already in the CSV, and ``resume`` finishes it.  On an interrupt the
sweep tells its tasks to stop after their current point and cancels them.
"""

from __future__ import annotations

import contextlib
import logging
import math
import signal
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from . import __version__, interrupts
from .errors import ClusterError, SweepError

#: most points in one task on a cluster: enough to pay the run's cold first point
#: many times over, few enough that Dask can balance the load
RUN_POINTS = 200
#: seconds between looks at the queue of rows
POLL = 0.02
#: seconds to wait for a scheduler to answer
CONNECT_TIMEOUT = 10.0
INSTALL = "pip install 'catapult-opt[dask]'"


def distributed():
    """The dask.distributed module, or a clear error naming the extra to install."""
    try:
        import distributed as module
    except ImportError:
        raise SweepError("parallel sweeps run on dask.distributed, which is not installed: "
                         f"{INSTALL}") from None
    return module


def cut(pending: list, workers: int) -> list[list]:
    """``pending`` cut into contiguous runs, a multiple of ``workers`` of them, each at most
    `RUN_POINTS` long."""
    workers = max(1, min(workers, len(pending)))
    n = workers * math.ceil(len(pending) / (workers * RUN_POINTS))
    size, extra = divmod(len(pending), n)
    runs, i = [], 0
    for k in range(n):
        j = i + size + (k < extra)
        runs.append(pending[i:j])
        i = j
    return [r for r in runs if r]


# -- on a worker ------------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """One task: a contiguous run of a sweep's points.

    Attributes
    ----------
    key : str
        The sweep's name on the scheduler (its queue of rows, its stop event).
    index : int
        The run's place among the sweep's runs.
    document, source, task
        The base problem's validated document, where it came from, and
        ``"optimise"`` or ``"simulate"`` (see `sweeps.PointSolver`).
    points : tuple of (int, dict)
        ``(point, values)`` in the order to solve them.
    version : str
        catapult_opt's version on the sweep's side; a worker must run the same.
    """

    key: str
    index: int
    document: dict
    source: str
    task: str
    points: tuple
    version: str

    @property
    def sent_name(self) -> str:
        return f"{self.key}-sent-{self.index}"


_RUN_LOCK = threading.Lock()  # one run at a time per process, whatever the worker's threads


def solve_run(run: Run) -> int:
    """Solve the points of ``run`` not yet sent, putting each row on the sweep's queue.

    Executed on a Dask worker.  Returns how many points this attempt solved.
    """
    from distributed import Event, Queue, Variable

    from .sweeps import point_solver

    if run.version != __version__:
        raise ClusterError(f"this worker runs catapult_opt {__version__}, the sweep "
                           f"{run.version}; install the same version on every worker")
    with _RUN_LOCK:
        sent, rows, stop = Variable(run.sent_name), Queue(run.key), Event(f"{run.key}-stop")
        first = int(sent.get())
        solver = point_solver(run.document, run.source, run.task)
        solver.start_run()
        solved = 0
        try:
            for k in range(first, len(run.points)):
                if stop.is_set():
                    break
                point, values = run.points[k]
                rows.put(solver.solve(point, values))
                sent.set(k + 1)
                solved += 1
        finally:
            rows.close()  # this task's hold on the queue; the sweep keeps its own
        return solved


def dask_setup(worker) -> None:
    """Preload of the workers of a sweep's LocalCluster: Ctrl-C is the sweep's to handle.

    A terminal's Ctrl-C reaches every process of the foreground group; the
    sweep stops its workers itself, after keeping every finished point.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


# -- on the sweep's side ------------------------------------------------------------
@contextmanager
def client_for(scheduler, workers: int) -> Iterator[object]:
    """A Client: of ``scheduler`` (a Client, or an address), else of a new LocalCluster.

    A LocalCluster listens on 127.0.0.1 only and is closed at the end; a
    Client passed in is left open.
    """
    dd = distributed()
    if isinstance(scheduler, dd.Client):
        yield scheduler
        return
    if scheduler is not None:
        try:
            client = dd.Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, ValueError, TypeError) as err:
            raise SweepError(f"scheduler {scheduler!r}: cannot connect ({err}); expected the "
                             "address of a running `dask scheduler`, such as "
                             "tcp://HOST:8786") from None
        try:
            yield client
        finally:
            _quietly(client.close, timeout=2)
        return
    cluster = dd.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              host="127.0.0.1", dashboard_address=None,
                              silence_logs=logging.ERROR, preload=[__name__])
    client = dd.Client(cluster)
    try:
        yield client
    finally:
        _quietly(client.close, timeout=2)
        _quietly(cluster.close, timeout=5)


def worker_threads(client) -> int:
    """The threads the cluster's workers have between them (at least 1)."""
    info = client.scheduler_info()
    return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))


def solve_runs(client, runs: list[list], document: dict, source: str, task: str,
               record: Callable[[dict], None]) -> None:
    """Solve every run as a task on ``client``'s cluster; ``record`` each row as it comes.

    Raises `ClusterError` when the scheduler goes away or a task fails, and
    `interrupts.Interrupted` on a signal; either way the tasks are told to
    stop after their current point and are cancelled.
    """
    dd = distributed()
    key = f"catapult-sweep-{uuid.uuid4().hex[:16]}"
    specs = [Run(key, i, document, source, task, tuple(run), __version__)
             for i, run in enumerate(runs)]
    names = [s.sent_name for s in specs]
    futures: list = []
    try:
        queue = dd.Queue(key, client=client)
        for name in names:
            dd.Variable(name, client=client).set(0)
        futures = [client.submit(solve_run, s, key=f"{key}-run-{s.index}", pure=False)
                   for s in specs]
        while True:
            interrupts.check()
            finished = all(f.done() for f in futures)  # rows of a finished task are queued
            for row in queue.get(batch=True):
                record(row)
            failed = next((f for f in futures if f.status == "error"), None)
            if failed is not None:
                err = failed.exception()
                raise ClusterError(f"a run of the sweep failed on the cluster: "
                                   f"{type(err).__name__}: {err}")
            if finished:
                return
            time.sleep(POLL)
    except (OSError, dd.comm.CommClosedError) as err:
        raise ClusterError(f"lost the scheduler ({type(err).__name__}: {err})") from None
    finally:
        _quietly(lambda: dd.Event(f"{key}-stop", client=client).set())
        _quietly(client.cancel, futures)
        for name in names:
            _quietly(lambda name=name: dd.Variable(name, client=client).delete())
        _quietly(lambda: dd.Queue(key, client=client).close())


def _quietly(fn, *args, **kwargs) -> None:
    """Clean up, best effort: the scheduler may be gone already."""
    with contextlib.suppress(Exception):  # nothing to add to the error already in flight
        fn(*args, **kwargs)
