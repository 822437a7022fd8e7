"""Sweeps on Dask (dask.distributed): runs of the serpentine order as tasks.

A sweep on a cluster cuts its ordered grid into contiguous runs
(`sweeps.runs_of`, at most `RUN_POINTS` each, a multiple of the cluster's
worker threads) and submits each run as one task, through the scheduler's
address or a `distributed.Client` (of a LocalCluster too: its workers should
have one thread each, since IPOPT is not thread-safe; a process runs one
run at a time whatever its threads).
A task solves its run's points one after another, each warm-started from
the last (`sweeps.PointSolver`), and puts each row on a queue held by the
scheduler as soon as it is solved, so that rows stream back to the sweep,
which writes them to its CSV as they come.

Faults.  For each run the sweep keeps on the scheduler how many of its
points have come back (updated as rows arrive, every `POLL` seconds).  A
worker that dies (kill -9) takes with it the point it was solving (and any
row still on its way): Dask runs the task again on another worker, and the
new attempt starts at the first point that has not come back.  A row that
comes back twice is recorded once.  If the scheduler goes away, the sweep
stops with `ClusterError`, every finished point already in the CSV, and
``resume`` finishes it.  On an interrupt the sweep tells its tasks to stop
(they look every `STOP_LOOK` seconds) and cancels them.
"""

from __future__ import annotations

import contextlib
import logging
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
#: seconds between the sweep's looks at the queue of rows
POLL = 0.1
#: seconds between a task's looks at the sweep's stop event
STOP_LOOK = 0.25
#: seconds to wait for a scheduler to answer a connection
CONNECT_TIMEOUT = 10.0
#: seconds to wait for the scheduler's answer to one request during the sweep
ANSWER = 1.0
INSTALL = "pip install 'catapult-opt[dask]'"


def distributed():
    """The dask.distributed module, or a clear error naming the extra to install."""
    try:
        import distributed as module
    except ImportError:
        raise SweepError("sweeps on a cluster run on dask.distributed, which is not installed: "
                         f"{INSTALL}") from None
    return module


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
    """Solve the points of ``run`` not yet recorded, putting each row on the sweep's queue.

    Executed on a Dask worker.  Returns how many points this attempt solved.
    """
    from distributed import Event, Queue, Variable

    from .sweeps import point_solver

    if run.version != __version__:
        raise ClusterError(f"this worker runs catapult_opt {__version__}, the sweep "
                           f"{run.version}; install the same version on every worker")
    with _RUN_LOCK:
        rows, stop = Queue(run.key), Event(f"{run.key}-stop")
        # > 0 when Dask runs the task again; gone (a timeout) once the sweep has ended
        first = int(Variable(run.sent_name).get(timeout=10 * ANSWER))
        solver = point_solver(run.document, run.source, run.task)
        solver.start_run()
        solved, looked = 0, time.monotonic()
        try:
            for point, values in run.points[first:]:
                if time.monotonic() - looked > STOP_LOOK:
                    if stop.is_set():
                        break
                    looked = time.monotonic()
                rows.put(solver.solve(point, values))
                solved += 1
        finally:
            rows.close()  # this task's hold on the queue; the sweep keeps its own
        return solved


# -- on the sweep's side ------------------------------------------------------------
@contextmanager
def client_for(scheduler) -> Iterator[object]:
    """A Client of ``scheduler``: the Client itself (left open), or one to its address."""
    dd = distributed()
    if isinstance(scheduler, dd.Client):
        yield scheduler
        return
    try:
        client = dd.Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, ValueError, TypeError) as err:
        raise SweepError(f"scheduler {scheduler!r}: cannot connect ({err}); expected the "
                         "address of a running `dask scheduler`, such as "
                         "tcp://HOST:8786") from None
    try:
        yield client
    finally:
        if client.status == "running":
            _quietly(client.close, timeout=ANSWER)
        else:
            # its reconnection, given up here, logs a traceback when it is cancelled
            # (perhaps only as the process ends): the sweep has said what happened
            logging.getLogger("distributed.client").setLevel(logging.CRITICAL + 1)
            _quietly(client.close, timeout=0.1)


def worker_threads(client) -> int:
    """The threads the cluster's workers have between them (at least 1)."""
    info = client.scheduler_info()
    return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))


def solve_runs(client, runs: list[list], document: dict, source: str, task: str,
               record: Callable[[dict], None]) -> None:
    """Solve every run as a task on ``client``'s cluster; ``record`` each row as it comes.

    For each run the sweep keeps on the scheduler how many of its points are
    recorded (a Variable), which is where a task that Dask runs again starts.
    Raises `ClusterError` when the scheduler goes away or a task fails, and
    `interrupts.Interrupted` on a signal; either way the tasks are told to
    stop after their current point and are cancelled.
    """
    dd = distributed()
    key = f"catapult-sweep-{uuid.uuid4().hex[:16]}"
    specs = [Run(key, i, document, source, task, tuple(run), __version__)
             for i, run in enumerate(runs)]
    run_of = {point: i for i, run in enumerate(runs) for point, _ in run}
    seen: set[int] = set()      # points whose rows came back
    recorded = [0] * len(runs)  # leading points of each run that came back
    futures: list = []
    try:
        queue = dd.Queue(key, client=client)
        progress = [dd.Variable(s.sent_name, client=client) for s in specs]
        for v in progress:
            v.set(0)
        futures = [client.submit(solve_run, s, key=f"{key}-run-{s.index}", pure=False)
                   for s in specs]
        while True:
            interrupts.check()
            if client.status != "running":  # the connection to the scheduler is lost
                raise OSError(f"the client is {client.status}")
            finished = all(f.done() for f in futures)  # rows of a finished task are queued
            advanced = set()
            try:
                batch = queue.get(batch=True, callback_timeout=ANSWER)
            except TimeoutError:
                continue  # a busy scheduler; one that went away shows in client.status
            for row in batch:
                record(row)
                seen.add(row["point"])
                advanced.add(run_of[row["point"]])
            for i in advanced:
                points = runs[i]
                n = recorded[i]
                while n < len(points) and points[n][0] in seen:
                    n += 1
                if n > recorded[i]:
                    recorded[i] = n
                    with contextlib.suppress(TimeoutError):  # set again with the next row
                        progress[i].set(n, callback_timeout=ANSWER)
            failed = next((f for f in futures if f.status == "error"), None)
            if failed is not None:
                err = failed.exception()
                raise ClusterError(f"a run of the sweep failed on the cluster: "
                                   f"{type(err).__name__}: {err}")
            if finished:
                return
            time.sleep(POLL)
    except (OSError, dd.comm.CommClosedError) as err:
        where = getattr(getattr(client, "scheduler", None), "address", "?")
        raise ClusterError(f"lost the scheduler at {where} ({type(err).__name__})") from None
    finally:
        if client.status == "running":  # else the scheduler and what it held are gone
            _quietly(lambda: dd.Event(f"{key}-stop", client=client).set(
                callback_timeout=ANSWER))
            _quietly(client.cancel, futures)
            for s in specs:
                _quietly(lambda s=s: dd.Variable(s.sent_name, client=client).delete())
            _quietly(lambda: dd.Queue(key, client=client).close())


def _quietly(fn, *args, **kwargs) -> None:
    """Clean up, best effort: the scheduler may be gone already."""
    with contextlib.suppress(Exception):  # nothing to add to the error already in flight
        fn(*args, **kwargs)
