"""10,000 launches of the paper's example, scattered as paper_reliability's uncertainty section.

    python benchmarks/bench_reliability.py [--samples 10000] [--runs 5] [--peer 200]

Times, in one run of this script on the same samples:

* the batch simulator (`catapult_opt.batch`, Monte Carlo grade, compiled C): all
  launches from the pin's release to the farthest point (3); the median of
  --runs runs with the functions loaded (set-up excluded), then the set-up
  alone: building the CasADi functions and loading the compiled library
  from the disk cache, and compiling it from an empty cache (in a fresh
  process, each once);
* the same in CasADi's virtual machine (no C compiler), one run;
* a loop of the event-driven simulator (`catapult_opt.simulation`, CVODES at
  the problem's tolerance 1e-10, events located by Newton's method) over
  every sample: the reference that every batch figure is checked against;
* a scipy peer, solve_ivp RK45 with events (rtol = atol = 1e-8) on the paper's
  eq. (32) written in numpy, over the first --peer samples (its time for all
  is extrapolated from them, and said so);
* `catapult_opt.reliability()` end to end (drawing and validating the
  samples, the batch, the settling of close calls), one run.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

import catapult_opt
from catapult_opt import batch_functions
from catapult_opt.batch import BatchSimulator
from catapult_opt.dynamics import parameter_values
from catapult_opt.performance import evaluate
from catapult_opt.reliability import changes_of, draws, launch_problem, sample_problem
from catapult_opt.settings import MONTE_CARLO, BatchSettings
from catapult_opt.simulation import Simulator

PEER_RTOL = PEER_ATOL = 1e-8


class ScipyLaunch:
    """Eq. (32) of the paper in numpy, with the cords' force scale and a headwind."""

    def __init__(self, problem):
        launcher = problem.launcher
        u, c, k, e = launcher.uav, launcher.catapult, launcher.cords, launcher.environment
        s = k.model.reference_length / k.free_length  # equal strain: the curve scaled
        self.lower, self.upper = ((k.force_scale * f.a1 * s, k.force_scale * f.a2 * s**2,
                                   k.force_scale * f.a3 * s**3)
                                  for f in (k.model.unloading, k.model.loading))
        self.n, self.brake, self.x_release = k.count, c.brake_force, c.release_position
        self.m_uav, self.m_lt = u.mass, c.trolley_mass
        self.mu, self.d, self.g = c.friction, c.pulley_offset, e.gravity
        self.alpha = math.radians(c.elevation)
        self.thrust, self.cx, self.cz = u.thrust, u.drag_coefficient, u.lift_coefficient
        self.rho_area, self.wind = e.air_density * u.reference_area, e.headwind
        self.x0 = 2 * k.stretch * k.free_length

    def accel(self, x, v, aboard):
        a1, a2, a3 = self.lower if x > 0 else self.upper
        x1 = x / 2
        fe = self.n * (a1 * x1 + a2 * x1**2 + a3 * x1**3)
        s = -1.0 if v <= 0 else 1.0
        m = self.m_uav + self.m_lt if aboard else self.m_lt
        f = (-(abs(x) + self.mu * self.d) / (2 * math.hypot(x, self.d)) * fe
             - self.mu * m * self.g * math.cos(self.alpha) * s + m * self.g * math.sin(self.alpha))
        if aboard:
            air = self.wind - v  # the air's velocity relative to the UAV, along +x
            f += (self.cx * air * abs(air) + self.mu * self.cz * s * air**2) * self.rho_area / 2
            f -= self.thrust
        else:
            f -= self.mu * self.brake * s
        return f / m

    def launch(self):
        """(release speed m/s, peak acceleration g, rail length m) to the farthest point."""
        def run(y0, t0, aboard, event):
            event.terminal = True
            sol = solve_ivp(lambda t, y: [y[1], self.accel(y[0], y[1], aboard)],
                            (t0, t0 + 5.0), y0, method="RK45", events=event,
                            rtol=PEER_RTOL, atol=PEER_ATOL)
            return sol, sol.t_events[0][0], sol.y_events[0][0]

        def stopped(t, y):
            return y[1]

        stopped.direction = 1
        peak, y, t = 0.0, [self.x0, 0.0], 0.0
        for target in (0.0, self.x_release):
            def reach(t, y, target=target):
                return y[0] - target
            sol, t, y = run(y, t, True, reach)
            peak = max(peak, max(abs(self.accel(x, v, True)) for x, v in zip(*sol.y)))
        v_release = -y[1]
        _, _, y = run(y, t, False, stopped)
        return v_release, peak / self.g, self.x0 - y[0]


def setup_seconds(cache_dir: str | None) -> float:
    """Seconds to build the functions and load (or compile) them, in a fresh process."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["CATAPULT_OPT_CACHE"] = cache_dir
    code = ("import time; t = time.perf_counter(); import catapult_opt.batch_functions as f; "
            "i = time.perf_counter(); f.functions('paper', True); "
            "print(time.perf_counter() - i)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--peer", type=int, default=200, help="samples the scipy peer runs")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    n = args.samples

    problem = catapult_opt.load_problem("paper_reliability")
    t0 = time.perf_counter()
    inputs = draws(problem, n, args.seed)
    base = launch_problem(problem)
    samples = [sample_problem(base, changes_of(inputs, i)) for i in range(n)]
    params = np.column_stack([parameter_values(q.launcher) for q in samples])
    t_samples = time.perf_counter() - t0
    print(f"{problem.name}: {n} samples, seed {args.seed}; inputs scatter as")
    for d in problem.uncertainty.inputs:
        print(f"  {d.path:<22} {d.describe()}")
    print(f"drawing and validating the samples, building their parameter vectors: "
          f"{t_samples:.2f} s (not in the batch times below)\n")

    t0 = time.perf_counter()
    sim = BatchSimulator(problem.fidelity, MONTE_CARLO, problem.simulation.max_time)
    t_setup_here = time.perf_counter() - t0
    times = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        result = sim.run(params)
        times.append(time.perf_counter() - t0)
    batch_time = statistics.median(times)
    print(f"batch simulator, Monte Carlo grade (RK4 step {1e3 * result.step:g} ms, "
          f"{'compiled C' if result.compiled else 'virtual machine'}; error estimate "
          f"{result.estimated_error:.1e}):")
    print(f"  {n} launches to the farthest point: median {batch_time:.3f} s over "
          f"{args.runs} runs (min {min(times):.3f}, max {max(times):.3f}), set-up excluded: "
          f"{n / batch_time:,.0f} launches/s")

    with tempfile.TemporaryDirectory() as empty:
        compile_time = setup_seconds(empty)
    load_time = setup_seconds(None)
    print(f"  set-up, each in a fresh process: build the functions and load the cached "
          f"library {load_time:.3f} s; with an empty cache, build and compile "
          f"{compile_time:.2f} s (this process: {t_setup_here:.3f} s)")
    print(f"  with set-up: {batch_time + load_time:.3f} s (cache present), "
          f"{batch_time + compile_time:.2f} s (first use on a machine)")

    table, _ = batch_functions.functions(problem.fidelity, False)
    vm = BatchSimulator(problem.fidelity, BatchSettings(**{**MONTE_CARLO.__dict__,
                                                         "compile": False}))
    t0 = time.perf_counter()
    vm_result = vm.run(params)
    vm_time = time.perf_counter() - t0
    assert not vm_result.compiled and table
    same = max(np.max(np.abs(getattr(vm_result, f) - getattr(result, f))
                      / np.abs(getattr(result, f)))
               for f in ("release_speed", "peak_acceleration_g", "rail_length"))
    print(f"  in CasADi's virtual machine (no C compiler): {vm_time:.2f} s, one run "
          f"({vm_time / batch_time:.1f}x the compiled time); figures equal to {same:.0e}\n")

    reference = Simulator(problem.fidelity, problem.simulation)
    ref = {"release_speed": [], "peak_acceleration_g": [], "rail_length": []}
    t0 = time.perf_counter()
    for q, p in zip(samples, params.T):
        perf = evaluate(reference.run(p, until="farthest"), q, p)
        for k in ref:
            ref[k].append(getattr(perf, k))
    loop_time = time.perf_counter() - t0
    errors = {k: float(np.max(np.abs(getattr(result, k) - v) / np.abs(v)))
              for k, v in ref.items()}
    print(f"event-driven simulator (CVODES, tolerance {problem.simulation.tolerance:g}), a loop "
          f"over the same {n} samples: {loop_time:.1f} s, {1e3 * loop_time / n:.2f} ms a "
          f"launch")
    print("  batch against it, largest relative difference over every sample: "
          + ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))

    m = min(args.peer, n)
    t0 = time.perf_counter()
    peer = [ScipyLaunch(q).launch() for q in samples[:m]]
    peer_time = (time.perf_counter() - t0) / m * n
    peer_err = {k: float(np.max(np.abs(np.array([p[i] for p in peer]) - np.array(v[:m]))
                                / np.abs(v[:m])))
                for i, (k, v) in enumerate(ref.items())}
    print(f"scipy peer (solve_ivp RK45 with events, rtol = atol = {PEER_RTOL:g}), the first "
          f"{m} samples: {1e3 * peer_time / n:.2f} ms a launch, {peer_time:.0f} s for {n} "
          "(extrapolated)")
    print("  peer against the event-driven simulator: "
          + ", ".join(f"{k} {v:.1e}" for k, v in peer_err.items()))

    t0 = time.perf_counter()
    check = catapult_opt.reliability(problem, samples=n, seed=args.seed, progress=False)
    rel_time = time.perf_counter() - t0
    lo, hi = check.interval()
    print(f"\ncatapult_opt.reliability(), end to end: {rel_time:.2f} s (samples "
          f"{check.timing['samples']:.2f} s, batch {check.timing['batch']:.2f} s, "
          f"event-driven {check.timing['event_driven']:.2f} s; "
          f"{len(check.settled['verification'])} close calls at the verification grade, "
          f"{len(check.settled['event_driven'])} by the event-driven simulator); "
          f"P(every requirement) = {check.probability():.4f} [{lo:.4f}, {hi:.4f}]")

    print("\nratios (set-up excluded / included with the cache present):")
    for label, seconds in (("event-driven loop", loop_time), ("scipy peer", peer_time)):
        print(f"  batch simulator vs {label}: {seconds / batch_time:,.0f}x / "
              f"{seconds / (batch_time + load_time):,.0f}x")
    met = batch_time < 3.0 and max(errors["release_speed"],
                                   errors["peak_acceleration_g"]) <= 1e-4
    verdict = ("MET" if met else "NOT MET") if n == 10000 else f"not judged at {n} samples"
    print(f"\ntarget (10,000 launches under 3 s, set-up excluded; release speed and peak "
          f"acceleration within 1e-4 of the event-driven simulator on every sample): {verdict}")


if __name__ == "__main__":
    main()
