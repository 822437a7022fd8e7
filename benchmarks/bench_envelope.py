"""The 164-point envelope study (study_envelope) on each parallel engine of a sweep.

    python benchmarks/bench_envelope.py [--runs 5]
    (also run at the end of benchmarks/bench_sweep.py)

In each round, one after another so that a slow spell of the shared machine
falls on all of them:

- one worker, in this process (the NLP built before the first round, so not
  timed: a sweep builds it once per process);
- the process pool (``workers=2``): two spawned processes, each importing
  catapult_opt, building its NLP and solving its run; process start included;
- a Dask LocalCluster of 1 and of 2 worker processes (one thread each, on
  127.0.0.1), as a user starts one and hands ``sweep(scheduler=client)`` its
  Client: timed with the cluster's start and close ("total"), and the sweep
  alone ("sweep": the workers import catapult_opt and build their NLP during
  it); then a second sweep on the same cluster ("again": the workers' NLPs
  built, as on a long-running cluster).

Medians over the rounds with the spread (min-max), and ratios against one
worker.  The tables must agree: the pool's and Dask's two workers solve the
same two runs, so to the last digit; one worker solves one run, so to
IPOPT's tolerance (1e-6 relative on the objective).  No scipy peer: this
compares catapult_opt's own engines (bench_sweep.py's mass sweep has the peer).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import time

import catapult_opt

N_POINTS = 164


def _cluster(n: int):
    from distributed import Client, LocalCluster

    # loopback only, its HTTP servers too (Dask serves health routes even without a dashboard)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0",
                           worker_dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    return cluster, Client(cluster)


def _dask_round(problem, n: int) -> tuple[dict, object]:
    t0 = time.perf_counter()
    cluster, client = _cluster(n)
    t1 = time.perf_counter()
    table = catapult_opt.sweep(problem, scheduler=client)
    t2 = time.perf_counter()
    catapult_opt.sweep(problem, scheduler=client)
    t3 = time.perf_counter()
    client.close()
    cluster.close()
    t4 = time.perf_counter()
    return {"total": (t2 - t1) + (t1 - t0) + (t4 - t3), "sweep": t2 - t1, "again": t3 - t2,
            "start": t1 - t0, "close": t4 - t3}, table


def spread(times: list[float]) -> str:
    return f"{statistics.median(times):7.2f} s  ({min(times):.2f}-{max(times):.2f})"


def _worst(a, b) -> float:
    return max((abs(x["objective"] - y["objective"]) / abs(y["objective"])
                for x, y in zip(a.rows, b.rows) if x["verified"] and y["verified"]), default=0.0)


def envelope(runs: int) -> None:
    problem = catapult_opt.load_problem("study_envelope")
    t0 = time.perf_counter()
    reference = catapult_opt.sweep(problem, workers=1)  # builds this process's NLP
    first = time.perf_counter() - t0
    times: dict[str, list[float]] = {}
    agree = {"pool": 0.0, "dask1": 0.0, "dask2": 0.0, "pool-dask2": 0.0}
    for _ in range(runs):
        t0 = time.perf_counter()
        one = catapult_opt.sweep(problem, workers=1)
        times.setdefault("one", []).append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        pool = catapult_opt.sweep(problem, workers=2)
        times.setdefault("pool", []).append(time.perf_counter() - t0)
        for n in (1, 2):
            phases, table = _dask_round(problem, n)
            for k, v in phases.items():
                times.setdefault(f"dask{n}.{k}", []).append(v)
            agree[f"dask{n}"] = max(agree[f"dask{n}"], _worst(table, one))
            if n == 2:
                agree["pool-dask2"] = max(agree["pool-dask2"], _worst(table, pool))
        agree["pool"] = max(agree["pool"], _worst(pool, one))
    assert len(one.rows) == N_POINTS
    m = {k: statistics.median(v) for k, v in times.items()}
    print(f"\nstudy_envelope, {N_POINTS} points ({one.count('optimal')} optimal), medians of "
          f"{runs} rounds on this machine")
    print(f"  one worker, in this process                 {spread(times['one'])}"
          f"   {m['one'] / N_POINTS * 1e3:6.1f} ms/point  (first sweep, NLP build "
          f"included: {first:.2f} s)")
    print(f"  process pool, 2 workers (incl. start-up)    {spread(times['pool'])}")
    for n in (1, 2):
        print(f"  Dask LocalCluster, {n} worker(s): total     {spread(times[f'dask{n}.total'])}"
              f"   (start {m[f'dask{n}.start']:.2f} s, close {m[f'dask{n}.close']:.2f} s)")
        print(f"                               sweep alone {spread(times[f'dask{n}.sweep'])}")
        print(f"                    again, NLPs built      {spread(times[f'dask{n}.again'])}")
    print("  ratios (one worker's time / each; > 1 is faster than one worker):")
    for key, label in (("pool", "process pool, 2 workers"),
                       ("dask1.total", "Dask, 1 worker, total"),
                       ("dask2.total", "Dask, 2 workers, total"),
                       ("dask2.sweep", "Dask, 2 workers, sweep alone"),
                       ("dask2.again", "Dask, 2 workers, again")):
        print(f"    {label:<32} {m['one'] / m[key]:5.2f}x")
    print(f"  Dask 2 workers, total / process pool: {m['dask2.total'] / m['pool']:.2f} "
          f"(sweep alone {m['dask2.sweep'] / m['pool']:.2f})")
    print(f"  tables: pool and Dask 2 workers agree to {agree['pool-dask2']:.1e} (same runs); "
          f"against one worker: pool {agree['pool']:.1e}, Dask 1 {agree['dask1']:.1e}, "
          f"Dask 2 {agree['dask2']:.1e} (relative objective)")
    assert max(agree.values()) < 1e-6, agree
    assert _worst(reference, one) < 1e-12


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    envelope(ap.parse_args().runs)
