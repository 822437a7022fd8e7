"""The batch simulator's error against the event-driven simulator, step by step.

    python benchmarks/batch_accuracy.py [--launches 20]

For the paper's example and paper_vs_full (the full model, with its
dead-centre spike of acceleration at x = 0), random launches (UAV mass,
cord force scale, headwind, elevation, release position, brake force
scattered) are simulated one by one by the event-driven simulator (CVODES,
tolerance 1e-10) and all at once by the batch simulator at fixed RK4 steps
(no step halving), and the largest relative difference of release speed,
peak acceleration and rail length is printed with RK4's own error estimate.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from catapult_opt.batch import BatchSimulator
from catapult_opt.dynamics import parameter_values
from catapult_opt.performance import evaluate
from catapult_opt.problem import load_problem
from catapult_opt.settings import BatchSettings
from catapult_opt.simulation import Simulator

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references import scattered  # noqa: E402  (the test suite's random launches)

FIGURES = ("release_speed", "peak_acceleration_g", "rail_length")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--launches", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    print(f"{'problem':<15} {'step ms':>7} {'release speed':>14} {'peak accel.':>12} "
          f"{'rail length':>12} {'RK4 estimate':>13}")
    for name in ("paper_example", "paper_vs_full"):
        problems = scattered(load_problem(name), args.launches, args.seed)
        sim = Simulator(problems[0].fidelity, problems[0].simulation)
        params = np.column_stack([parameter_values(q.launcher) for q in problems])
        ref = [evaluate(sim.run(p, until="farthest"), q, p) for q, p in zip(problems, params.T)]
        for step in (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4):
            result = BatchSimulator(problems[0].fidelity,
                                    BatchSettings(step=step, tolerance=1.0)).run(params)
            errors = [np.max(np.abs(getattr(result, f) - [getattr(r, f) for r in ref])
                             / np.abs([getattr(r, f) for r in ref])) for f in FIGURES]
            print(f"{name:<15} {1e3 * step:>7g} " + " ".join(f"{e:>12.1e}  " for e in errors)
                  + f"{result.estimated_error:>11.1e}")


if __name__ == "__main__":
    main()
