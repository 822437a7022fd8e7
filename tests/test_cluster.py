"""Sweeps on a real Dask cluster: a scheduler and two workers started here, on 127.0.0.1.

The cluster's table must equal the one-process table; a worker killed with
kill -9 mid-sweep costs no finished point and writes none twice; the
scheduler going away ends the sweep with exit 1 and a CSV that --resume
finishes.  Every process is started by the test and stopped after it.  Last,
the same kill -9 for a worker of the process pool of ``--workers``.
"""

import csv
import io
import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.cluster import RUN_POINTS
from catapult_opt.sweep_grid import axis, serpentine
from catapult_opt.sweeps import PointSolver, runs_of

SPEEDS = "uav.stall_speed=22:26:{}"  # m/s, paper_max_mass: every point optimal
#: the cluster's table against one process solving the same runs: the same
#: computation, so only the transport could differ
TOLERANCE = 1e-9
#: against one process solving the grid as one run (a cold start where the
#: cluster's second run begins, warm there): IPOPT's tolerance (test_sweep.REL)
REL = 1e-6
NUMERIC = ("objective", "rail_length", "release_speed", "required_release_speed",
           "peak_acceleration_g", "margin.acceleration", "margin.release_speed",
           "design.brake_force", "design.release_position", "design.uav_mass")


def _start(args, log):
    return subprocess.Popen([sys.executable, "-m", *args], stdout=log, stderr=log,
                            start_new_session=True)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


class Cluster:
    """A `dask scheduler` and ``n`` `dask worker` processes (no nanny), on 127.0.0.1 only.

    Their HTTP servers too: with --no-dashboard Dask still serves its health
    routes, on every interface unless told otherwise.
    """

    LOOPBACK = ["--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]

    def __init__(self, tmp, n):
        self.log = open(tmp / "dask.log", "w")  # noqa: SIM115 - open while the cluster runs
        self.workers, self.scheduler = [], None
        try:
            self._start(tmp, n)
        except BaseException:
            self.close()
            raise

    def _start(self, tmp, n):
        distributed = pytest.importorskip("distributed")
        info = tmp / "scheduler.json"
        info.unlink(missing_ok=True)
        self.scheduler = _start(["distributed.cli.dask_scheduler", *self.LOOPBACK, "--port", "0",
                                 "--scheduler-file", str(info)], self.log)
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            assert self.scheduler.poll() is None, "the scheduler did not start"
            time.sleep(0.05)
        time.sleep(0.1)  # written, not necessarily flushed
        self.address = json.loads(info.read_text())["address"]
        assert self.address.startswith("tcp://127.0.0.1:")
        self.workers = [_start(["distributed.cli.dask_worker", self.address, *self.LOOPBACK,
                                "--nthreads", "1", "--no-nanny"], self.log) for _ in range(n)]
        with distributed.Client(self.address, timeout=30) as client:
            client.wait_for_workers(n, timeout=60)

    def close(self):
        _stop([p for p in [*self.workers, self.scheduler] if p is not None])
        self.log.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("dask"), 2)
    yield c
    c.close()


def _rows(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


def one_process(count, starts):
    """The rows of the sweep solved in this process, in runs beginning at ``starts``."""
    problem = catapult_opt.load_problem("paper_max_mass")
    points = list(enumerate(serpentine([axis("uav.stall_speed", f"22:26:{count}")])))
    solver = PointSolver(problem.document, problem.source, "optimise")
    rows = []
    for start, stop in zip(starts, [*starts[1:], count]):
        solver.start_run()
        rows += [solver.solve(point, values) for point, values in points[start:stop]]
    return rows


def _assert_same_table(rows, reference, tolerance):
    assert [int(r["point"]) for r in rows] == [r["point"] for r in reference]
    for row, one in zip(rows, reference):
        assert row["status"] == one["status"] == "optimal"
        assert int(row["design.cord_count"]) == one["design.cord_count"]
        for key in NUMERIC:
            assert math.isclose(float(row[key]), one[key], rel_tol=tolerance,
                                abs_tol=tolerance), (key, row["point"], row[key], one[key])


def test_cluster_sweep_gives_the_one_process_table(cluster, tmp_path, capsys):
    out = tmp_path / "cluster.csv"
    assert main(["sweep", "paper_max_mass", "--vary", SPEEDS.format(16), "--scheduler",
                 cluster.address, "--csv", str(out)]) == 0
    assert "with 2 worker(s)" in capsys.readouterr().out
    rows = _rows(out)
    # two runs of eight, each warm-started along its run
    assert [r["start"] for r in rows] == ["cold"] + ["warm"] * 7 + ["cold"] + ["warm"] * 7
    assert [len(run) for run in runs_of(list(range(16)), 2, RUN_POINTS)] == [8, 8]
    _assert_same_table(rows, one_process(16, [0, 8]), TOLERANCE)
    _assert_same_table(rows, one_process(16, [0]), REL)  # the grid as a single run


def test_a_worker_killed_mid_sweep_costs_no_finished_point(cluster, tmp_path):
    """kill -9 of a worker in the middle of its run: Dask runs the rest of it elsewhere."""
    out = tmp_path / "killed.csv"
    victim = cluster.workers[0]

    def kill_once(row, done, total):
        if done == 12 and victim.poll() is None:
            os.kill(victim.pid, signal.SIGKILL)

    table = catapult_opt.sweep("paper_max_mass", {"uav.stall_speed": "22:26:60"},
                               scheduler=cluster.address, csv_path=out, on_row=kill_once)
    assert victim.wait(timeout=10) == -signal.SIGKILL
    rows = _rows(out)
    assert [int(r["point"]) for r in rows] == list(range(60))  # every point, each once
    assert [r["point"] for r in table.rows] == list(range(60))
    assert sorted(table.solved) == list(range(60))  # none recorded twice
    assert all(r["status"] == "optimal" for r in rows)
    # the killed run went on from its first point not yet back, cold, on the other
    # worker: three cold starts, the third inside one of the two runs of thirty
    cold = [int(r["point"]) for r in rows if r["start"] == "cold"]
    assert len(cold) == 3 and cold[:1] == [0] and 30 in cold, cold
    restart = next(p for p in cold if p not in (0, 30))
    assert restart % 30 > 0  # mid-run: the run's finished points were not solved again
    # each point as one process solves it: the killed run counts as two runs
    _assert_same_table(rows, one_process(60, sorted([0, 30, restart])), TOLERANCE)


def test_the_scheduler_going_away_ends_the_sweep_with_exit_1_and_resume_finishes(tmp_path,
                                                                                  capsys):
    lonely = Cluster(tmp_path, 1)
    out = tmp_path / "away.csv"
    args = [sys.executable, "-m", "catapult_opt", "sweep", "paper_max_mass", "--vary",
            SPEEDS.format(60), "--csv", str(out)]
    try:
        proc = subprocess.Popen([*args, "--scheduler", lonely.address], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and len(out.read_text().splitlines()) >= 4:  # header + 3 points
                break
            time.sleep(0.02)
        lonely.scheduler.kill()
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=60)
        stopped = time.monotonic() - t0
    finally:
        lonely.close()
    assert proc.returncode == 1, err
    assert stopped < 5, stopped
    assert "lost the scheduler" in err and "continue with --resume" in err
    assert "Traceback" not in err, err
    kept = _rows(out)
    points = [int(r["point"]) for r in kept]
    assert 3 <= len(points) < 60 and points == sorted(set(points))  # intact, each once
    assert all(r["status"] == "optimal" and r["problem_digest"] for r in kept)
    before = out.read_text().splitlines()
    assert main([*args[3:], "--resume"]) == 0  # in this process, on one worker
    assert f"({len(kept)} read back from the CSV)" in capsys.readouterr().out
    after = out.read_text().splitlines()
    assert [int(r["point"]) for r in _rows(out)] == list(range(60))
    assert set(before[1:]) <= set(after)  # the kept rows, byte for byte


def test_a_pool_worker_killed_mid_sweep_is_replaced_for_its_points_not_back(tmp_path):
    """--workers: a process killed with kill -9 is replaced for the rest of its run."""
    import multiprocessing

    out = tmp_path / "pool.csv"
    killed = []

    seen = {0: 0, 1: 0}  # rows back from each run of 30 points

    def kill_once(row, done, total):
        # Kill the process of the run this row came from, three rows into it: mid-run
        # however far ahead the other process is. The pool starts run k's process k-th,
        # and a process's name numbers it in the order made.
        k = row["point"] // 30
        seen[k] += 1
        if not killed and seen[k] == 3:
            alive = sorted(multiprocessing.active_children(),
                           key=lambda p: int(p.name.rsplit("-", 1)[1]))
            victim = alive[k] if len(alive) == 2 else alive[0]  # the other run may be over
            os.kill(victim.pid, signal.SIGKILL)
            killed.append(victim)

    table = catapult_opt.sweep("paper_max_mass", {"uav.stall_speed": "22:26:60"}, workers=2,
                               csv_path=out, on_row=kill_once)
    assert killed and killed[0].exitcode == -signal.SIGKILL
    rows = _rows(out)
    assert [int(r["point"]) for r in rows] == list(range(60))
    assert sorted(table.solved) == list(range(60)) and table.ok
    cold = [int(r["point"]) for r in rows if r["start"] == "cold"]
    assert len(cold) == 3 and cold[:1] == [0] and 30 in cold, cold
    restart = next(p for p in cold if p not in (0, 30))
    assert restart % 30 > 0  # the replacement began where the killed process stopped
    _assert_same_table(rows, one_process(60, sorted([0, 30, restart])), TOLERANCE)
