"""paper_min_rail by catapult_opt and by a scipy peer, in one run; prints times and ratios.

    python benchmarks/bench_optimise.py [--runs 7]

catapult_opt is timed three ways, from the smallest unit of work to the whole job:

* one NLP: a single IPOPT solve of the multiple-shooting NLP at the optimum's
  cord count (cold: from the simulated guess; warm: from the previous optimum);
* relax + round: the peer's own algorithm with catapult_opt's NLP, the relaxation
  then the rounded-up count (two IPOPT solves);
* optimise(): everything the tool does before it reports: the relaxation, the
  two frontier solves that bound the feasible cord counts (fewest, most), every
  count between them, and the re-simulation of the optimum.

The peer (benchmarks/peer.py) is SLSQP over solve_ivp RK45 with events, its
count rounded up and re-solved.  Medians over --runs repetitions.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from peer import solve_min_rail  # noqa: E402

import catapult_opt  # noqa: E402
from catapult_opt import optimiser as opt_module  # noqa: E402
from catapult_opt.dynamics import parameter_values  # noqa: E402
from catapult_opt.transcription import LaunchNLP  # noqa: E402


def median_time(fn, runs: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    runs = ap.parse_args().runs
    problem = catapult_opt.load_problem("paper_min_rail")

    # -- the peer ------------------------------------------------------------
    t_peer, peer = median_time(lambda: solve_min_rail(problem), max(3, runs // 2))

    # -- catapult_opt ----------------------------------------------------------
    optimiser = opt_module.Optimiser()
    first = optimiser.optimise(problem)        # also warms the simulator's integrators
    structure = first.search.structure

    def build():
        return LaunchNLP(structure)
    t_build, nlp = median_time(build, 3)
    opt_module._NLPS[structure] = nlp

    space = opt_module.DesignSpace.of(problem)
    p0 = parameter_values(problem.launcher)
    params = opt_module.nlp_parameters(nlp, problem, space, first.search.objective_scale)
    n = first.design["cord_count"]
    fixed = nlp.bounds(*space.fixing("cord_count", n), space.scale)
    free = nlp.bounds(space.lower, space.upper, space.scale)
    w0 = nlp.initial_guess(optimiser.simulator(problem).run(p0), p0, space.scale)
    optimum = next(r.solution for r in first.search.counts if r.count == n)

    t_one_cold, one_cold = median_time(lambda: nlp.solve(params, fixed, w0), runs)
    t_one_warm, one_warm = median_time(
        lambda: nlp.solve(params, fixed, optimum.w, (optimum.lam_x, optimum.lam_g)), runs)

    def relax_round(warm: bool):
        start = first.search.relaxed
        relaxed = nlp.solve(params, free, start.w, (start.lam_x, start.lam_g)) if warm \
            else nlp.solve(params, free, w0)
        j = space.free.index("cord_count")
        count = math.ceil(nlp.block(relaxed.w, "design")[j] * space.scale[j] - 1e-6)
        bounds = nlp.bounds(*space.fixing("cord_count", count), space.scale)
        return nlp.solve(params, bounds, relaxed.w, (relaxed.lam_x, relaxed.lam_g))
    t_rr_cold, rr = median_time(lambda: relax_round(False), runs)
    t_rr_warm, _ = median_time(lambda: relax_round(True), runs)

    t_full_cold, full = median_time(lambda: opt_module.Optimiser().optimise(problem), runs)
    t_full_warm, _ = median_time(lambda: optimiser.optimise(problem, warm=first), runs)

    # -- the same answer? --------------------------------------------------------
    rail = full.rail_length
    print("paper_min_rail: minimise rail_length, n in [1, 20], brake in [0, 4000] N, "
          "release in [-3, -0.5] m")
    print(f"  catapult_opt : {full.design['cord_count']} cords, brake "
          f"{full.design['brake_force']:.1f} N, release {full.design['release_position']:.4f} m,"
          f" rail {rail:.6f} m (verified: {full.verified.ok}, "
          f"simulated {full.verified.performance.rail_length:.6f} m)")
    print(f"  scipy peer   : {peer['cord_count']} cords, brake {peer['brake_force']:.1f} N, "
          f"release {peer['release_position']:.4f} m, rail {peer['rail_length']:.6f} m "
          f"({peer['evaluations']} SLSQP evaluations, relaxed n = {peer['relaxed_count']:.3f})")
    same = (peer["cord_count"] == full.design["cord_count"]
            and abs(peer["rail_length"] - rail) <= 1e-3 * rail
            and abs(one_warm.figures["rail_length"] - rail) <= 1e-3 * rail
            and abs(rr.figures["rail_length"] - rail) <= 1e-3 * rail)
    print(f"  same answer (count equal, rail within 0.1 %): {same}")
    print()
    print(f"medians over {runs} runs (peer: {max(3, runs // 2)}); lower is better")
    print(f"  symbolic build (NLP + IPOPT set-up)        {t_build:8.4f} s")
    print(f"  scipy peer, SLSQP + round up + re-solve     {t_peer:8.4f} s")
    rows = [("one NLP at the optimum count", t_one_cold, t_one_warm, one_cold.iterations,
             one_warm.iterations),
            ("relax + round (the peer's algorithm)", t_rr_cold, t_rr_warm, None, None),
            ("optimise(): exact count search + verify", t_full_cold, t_full_warm,
             full.solver["iterations"], None)]
    print(f"  {'catapult_opt':<42} {'cold':>8} {'warm':>8} {'peer/warm':>10} "
          f"{'(build+cold)/peer':>18}")
    for name, cold, warm, _, _ in rows:
        print(f"  {name:<42} {cold:8.4f} {warm:8.4f} {t_peer / warm:9.1f}x "
              f"{(t_build + cold) / t_peer:17.2f}x")
    print(f"  iterations: one NLP cold {one_cold.iterations}, warm {one_warm.iterations}; "
          f"optimise() {full.solver['solves']} solves, {full.solver['iterations']} iterations")
    compiled_nlp(structure, problem, params, fixed, w0, optimum, runs, t_peer, full)


def compiled_nlp(structure, problem, params, fixed, w0, optimum, runs, t_peer, built) -> None:
    """The same with the NLP loaded from `catapult-opt compile`'s library, if there is one."""
    from catapult_opt import nlp_cache

    if nlp_cache.load(structure) is None:
        print("\n  (no compiled NLP: run `catapult-opt compile paper_min_rail` first to time it)")
        return
    t_load, nlp = median_time(lambda: nlp_cache.load(structure), 3)
    t_cold, cold = median_time(lambda: nlp.solve(params, fixed, w0), runs)
    t_warm, _ = median_time(
        lambda: nlp.solve(params, fixed, optimum.w, (optimum.lam_x, optimum.lam_g)), runs)

    def optimise_cold():
        opt_module._NLPS.clear()  # loaded again, as a fresh process would
        return opt_module.Optimiser().optimise(problem)
    t_full, full = median_time(optimise_cold, runs)
    same = (full.design == built.design and full.verified.ok)
    print(f"\ncompiled NLP (catapult-opt compile): load {t_load:.4f} s; same optimum: {same}")
    print(f"  {'one NLP at the optimum count':<42} {t_cold:8.4f} {t_warm:8.4f} "
          f"{t_peer / t_warm:9.1f}x {(t_load + t_cold) / t_peer:17.2f}x")
    print(f"  {'optimise(), load included':<42} {t_full:8.4f} {'':>8} {'':>10} "
          f"{t_full / t_peer:17.2f}x")


if __name__ == "__main__":
    main()
