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


def robust(spread: float, wind: float) -> dict:
    """robust_min_rail with MAX_SCENARIOS scenarios: cord force scales over +-spread and
    winds from -wind to +wind m/s (spread 0.05 and wind 1: no design meets them all)."""
    doc = yaml.safe_load(resolve("robust_min_rail").read_text())
    n = limits.MAX_SCENARIOS
    doc["scenarios"] = {f"s{i}": {"cords.force_scale": 1 - spread + 2 * spread * i / (n - 1),
                                  "environment.headwind": -wind + 2 * wind * (i % 4) / 3}
                        for i in range(n)}
    return doc


def most_scenarios() -> None:
    assert opt.Optimiser().optimise(from_dict(robust(0.01, 0.25))).feasible


def most_scenarios_infeasible() -> None:
    """An infeasible robust design and its advice: a re-optimisation per knob."""
    from catapult_opt.repair import repairs

    optimiser = opt.Optimiser()
    problem = from_dict(robust(0.05, 1.0))
    assert not optimiser.optimise(problem).feasible
    repairs(problem, optimiser, progress=False)


def most_launches() -> None:
    from catapult_opt.reliability import reliability

    design = opt.Optimiser().optimise(load_problem("robust_min_rail")).design_problem()
    reliability(design, samples=limits.MAX_LAUNCHES, progress=False)


def most_record_samples() -> None:
    """A calibration of one record of MAX_RECORD_SAMPLES samples (175 kg, about 18.5 kHz)."""
    from catapult_opt.atmosphere import STANDARD_GRAVITY
    from catapult_opt.calibration import Calibrator
    from catapult_opt.synthetic_records import synthetic_record

    base = load_problem("paper_calibration")
    truth = base.with_values({"catapult.friction": 0.12, "cords.force_scale": 0.95,
                              "uav.drag_coefficient": 0.5, "uav.mass": 175.0})
    noise = {"position": 0.002, "acceleration": 0.03 * STANDARD_GRAVITY}
    record = synthetic_record(truth, 500.0, noise, 1)
    rate = 500.0 * limits.MAX_RECORD_SAMPLES / len(record)
    record = synthetic_record(truth, rate, noise, 1, source="run_175kg.csv")
    assert len(record) <= limits.MAX_RECORD_SAMPLES
    doc = copy.deepcopy(base.document)
    doc["calibrate"]["runs"] = {"run_175kg.csv": {"uav.mass": 175.0}}
    Calibrator().calibrate(from_dict(doc, base.source), records=[record])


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
    (f"robust design of {limits.MAX_SCENARIOS} scenarios + nominal, feasible", most_scenarios),
    (f"robust design of {limits.MAX_SCENARIOS} scenarios + nominal, infeasible, with its "
     "advice", most_scenarios_infeasible),
    (f"reliability of {limits.MAX_LAUNCHES:,} launches (robust_min_rail's design)",
     most_launches),
    (f"calibration of {limits.MAX_RECORD_SAMPLES:,} record samples", most_record_samples),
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
