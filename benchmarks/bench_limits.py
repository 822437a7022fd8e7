"""What the largest accepted inputs cost: the figures behind `catapult_opt.limits`.

    python benchmarks/bench_limits.py [--runs N]

Each case runs the project at (or next to) one limit and prints the median wall time
of N runs and the peak memory of the process.  Two cases force the worst path on
purpose: the cord-count search with both frontier solves failing (every count is then
solved), and a verification that never confirms the NLP (every refinement is built).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import dataclasses
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

import yaml

from catapult_opt import limits
from catapult_opt import optimiser as opt
from catapult_opt.cords import CordCurve, CordModel
from catapult_opt.dynamics import parameter_values
from catapult_opt.errors import ProblemError
from catapult_opt.hardware import Catapult, CordSet, Environment, Launcher, Uav
from catapult_opt.performance import simulate
from catapult_opt.problem import from_dict, load_problem, resolve
from catapult_opt.settings import SimulationSettings
from catapult_opt.simulation import Simulator

EXAMPLE = resolve("paper_example").read_text()
MIN_RAIL = yaml.safe_load(resolve("paper_min_rail").read_text())


def timed(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def big_file() -> None:
    """A file just under MAX_FILE_BYTES: a list in a number key, read and refused."""
    n = (limits.MAX_FILE_BYTES - len(EXAMPLE)) // 5 - 10
    text = EXAMPLE.replace("mass: 175.0", "mass: [" + "1.0, " * n + "1.0]")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.yaml"
        path.write_text(text)
        with contextlib.suppress(ProblemError):  # refused, as it should be
            load_problem(path)


def alias_bomb() -> None:
    text = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 10)}]\n"
        for i in range(9))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bomb.yaml"
        path.write_text(text)
        with contextlib.suppress(ProblemError):  # refused, as it should be
            load_problem(path)


def most_cords() -> None:
    simulate(load_problem("paper_example").with_values({"cords.count": limits.MAX_CORDS}))


def most_swings() -> None:
    linear = CordModel("linear", CordCurve(1500.0, 0.0, 0.0), CordCurve(1500.0, 0.0, 0.0),
                       5.0, 5.5)
    launcher = Launcher(Uav(175.0, 0.0, 0.0, 0.0, 2.9, 26.0),
                        Catapult(20.0, 0.0, 1e-6, 1e-7, 0.0, -0.6737),
                        CordSet(limits.MAX_CORDS, 5.0, 0.8, linear), Environment())
    Simulator(settings=SimulationSettings(max_time=600.0)).run(parameter_values(launcher))


def most_samples() -> None:
    """One cord, little friction: the trolley swings until max_time, step 1e-5 s."""
    step = 1e-5
    simulate(load_problem("paper_example").with_values({
        "cords.count": 1, "catapult.friction": 0.001, "simulation.step": step,
        "simulation.max_time": limits.MAX_SAMPLES * step}))


def every_count() -> None:
    doc = copy.deepcopy(MIN_RAIL)
    doc["optimise"]["variables"]["cords.count"]["max"] = limits.MAX_CORDS
    original = opt.Optimiser._solve

    def frontier_fails(self, ctx, parameters, bounds, warm=None):
        sol = original(self, ctx, parameters, bounds, warm)
        return dataclasses.replace(sol, success=False) if parameters["count_weight"] else sol

    opt.Optimiser._solve = frontier_fails
    try:
        opt.Optimiser().optimise(from_dict(doc))
    finally:
        opt.Optimiser._solve = original


def finest_ladder() -> None:
    doc = copy.deepcopy(MIN_RAIL)
    steps = 40  # the default grid: 12 + 4 + 4 intervals x 2 RK4 steps
    doc["optimise"]["refinements"] = (limits.MAX_RK4_STEPS // steps).bit_length() - 1
    original = opt.SearchContext.verify

    def never_confirmed(self, sol):
        return dataclasses.replace(original(self, sol), ok=False, problems=["forced"])

    opt.SearchContext.verify = never_confirmed
    opt._NLPS.clear()  # every level built, as on a first run
    try:
        opt.Optimiser().optimise(from_dict(doc))
    finally:
        opt.SearchContext.verify = original


def largest_sweep_check() -> None:
    from catapult_opt.sweeps import _validate_points

    problem = load_problem("paper_min_rail")
    points = [{"uav.mass": 100.0 + i * 1e-3} for i in range(limits.MAX_SWEEP_POINTS)]
    _validate_points(problem, points)


CASES = [
    (f"problem file of {limits.MAX_FILE_BYTES:,} bytes (a list in uav.mass)", big_file),
    (f"alias bomb, refused at {limits.MAX_NODES:,} values", alias_bomb),
    (f"{limits.MAX_CORDS} cords (paper-d30) simulated to rest", most_cords),
    (f"{limits.MAX_SWINGS} turning points ({limits.MAX_CORDS} stiff cords, mu = 1e-6)",
     most_swings),
    (f"{limits.MAX_SAMPLES:,} output samples (step 1e-5 s)", most_samples),
    (f"optimise solving every count 1-{limits.MAX_CORDS} (frontier failed)", every_count),
    (f"refinement ladder to {limits.MAX_RK4_STEPS} RK4 steps, never confirmed",
     finest_ladder),
    (f"{limits.MAX_SWEEP_POINTS:,} sweep points checked before the first solve",
     largest_sweep_check),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--only", help="run the cases whose label contains this text")
    args = parser.parse_args()
    print(f"| case | median of {args.runs} (s) | peak memory so far (MB) |")
    print("| --- | --- | --- |")
    for label, fn in CASES:
        if args.only and args.only not in label:
            continue
        seconds = timed(fn, args.runs)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"| {label} | {seconds:.2f} | {peak:.0f} |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
