"""A 36-point mass sweep of paper_min_rail: catapult_opt (1 and 2 workers) and the scipy peer.

    python benchmarks/bench_sweep.py [--runs 3] [--points 36] [--sizes 24,96,240]
                                     [--envelope-runs 5] [--envelope-only | --sizes-only]

uav.mass runs from 120 to 190 kg.  catapult_opt solves each point the way
``optimise`` does (the relaxation, the two frontier solves that bound the
feasible cord counts, every count between them, the optimum verified by
re-simulation),
warm-started along the sweep (the quadratic predictor of `catapult_opt.continuation`);
with 2 workers each process takes half the grid and builds its own NLP, and
the time includes starting the processes.  The peer (benchmarks/peer.py:
SLSQP over solve_ivp, count relaxed, rounded up and re-solved) solves the
points one after another, as a careful user would loop over it.  The
contenders take turns for --runs rounds, so that a slow spell of the shared
machine falls on all of them: in each round the peer's sweep is cut into six
runs of points with a whole 1-worker catapult_opt sweep before each (its
time in the round is the mean of the six, taken over the same stretch of
time as the peer's), then come the warm-started peer and the 2-worker
sweep.  Every figure is the median over the rounds, with the spread
(min-max) beside it, and the speed-up is also given round by round.

The answers must agree: at every point both find a design meeting the
requirements, or neither does; where both do, the same cord count and rail
lengths within 0.1 %.

Then the 164-point envelope study on this machine's parallel engines
(benchmarks/bench_envelope.py): one worker in this process, the process pool
and a Dask LocalCluster on 1 and 2 workers.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from peer import solve_min_rail  # noqa: E402

import catapult_opt  # noqa: E402
from catapult_opt.optimiser import _NLPS  # noqa: E402

AGREE = 1e-3  # relative agreement demanded of the rail lengths (0.1 %)
SLICES = 6    # catapult_opt sweeps per round, spread over the peer's sweep


def timed(fn, runs: int) -> tuple[list[float], object]:
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def spread(times: list[float]) -> str:
    return f"{statistics.median(times):8.3f} s  (min {min(times):.3f}, max {max(times):.3f})"


def peer_feasible(answer: dict, need: float, limit: float) -> bool:
    """The peer's design meets the requirements (to 1e-6, its own figures)."""
    return (answer["success"] and answer["release_speed"] >= need * (1 - 1e-6)
            and answer["peak_acceleration_g"] <= limit * (1 + 1e-6))


#: the peer as a user would first write it: looser tolerances than the strict peer above,
#: and no cache shared by the objective and the constraints
USER_RTOL, USER_FTOL = 1e-8, 1e-6


def size_sweeps(runs: int, sizes: list[int]) -> None:
    """The mass sweep of paper_min_rail, 150-178 kg, at several sizes, build included.

    Each catapult_opt sweep starts without an NLP in memory (as a new process
    would: the build, or the load from the disk cache, is timed), one worker.
    The peer (solve_ivp RK45 with events at rtol 1e-8, SLSQP at ftol 1e-6, the
    count relaxed and rounded up; the objective and each constraint simulate the
    launch themselves) solves the points one after another.  The
    two take turns size by size in each of ``runs`` rounds.  Every sweep
    answer is then checked against a cold exact `optimise` of its point.
    """
    problem = catapult_opt.load_problem("paper_min_rail")
    grids = {n: [float(m) for m in np.linspace(150.0, 178.0, n)] for n in sizes}
    ours, theirs, tables = {n: [] for n in sizes}, {n: [] for n in sizes}, {}
    for _ in range(runs):
        for n, masses in grids.items():
            _NLPS.clear()
            t, tables[n] = timed(lambda m=masses: catapult_opt.sweep(problem, {"uav.mass": m}),
                                 1)
            ours[n] += t
            t, _ = timed(lambda m=masses: [solve_min_rail(
                problem.with_values({"uav.mass": x}), rtol=USER_RTOL, atol=USER_RTOL,
                ftol=USER_FTOL, memo=False) for x in m], 1)
            theirs[n] += t
    from catapult_opt import nlp_cache
    from catapult_opt.optimiser import structure_of

    how = ("loaded from `catapult-opt compile`'s library" if nlp_cache.load(
        structure_of(problem)) is not None else "built in CasADi (no compiled NLP cached)")
    print(f"paper_min_rail, uav.mass = 150..178 kg, build included, one process; medians of "
          f"{runs} rounds; peer: solve_ivp RK45 rtol {USER_RTOL:g}, SLSQP ftol {USER_FTOL:g}, "
          f"no shared cache; the NLP {how}")
    print(f"  {'points':>6} {'catapult_opt':>22} {'ms/point':>9} {'peer':>22} {'ms/point':>9} "
          f"{'ratio':>7} {'solves/pt':>9}")
    for n in sizes:
        a, b = statistics.median(ours[n]), statistics.median(theirs[n])
        solves = statistics.mean(tables[n].column("solves"))
        print(f"  {n:>6} {spread(ours[n]):>22} {a / n * 1e3:9.1f} {spread(theirs[n]):>22} "
              f"{b / n * 1e3:9.1f} {b / a:6.1f}x {solves:9.2f}")
    targets = {96: 20.0, 240: 30.0}
    for n, target in targets.items():
        if n in ours:
            ratio = statistics.median(theirs[n]) / statistics.median(ours[n])
            print(f"  target {target:g}x at {n} points: {'met' if ratio >= target else 'NOT met'}"
                  f" ({ratio:.1f}x)")
    worst, wrong = 0.0, 0
    exact = catapult_opt.Optimiser()
    for table in tables.values():
        for row in table.rows:
            single = exact.optimise(problem.with_values({"uav.mass": row["uav.mass"]}))
            if row["verified"] != single.feasible or (single.feasible and row[
                    "design.cord_count"] != single.design["cord_count"]):
                wrong += 1
                continue
            if single.feasible:
                worst = max(worst, abs(row["objective"] - single.objective) / single.objective)
    print(f"  against the exact search point by point: {wrong} count disagreements, objective "
          f"within {worst:.1e} (demanded 1e-6)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--points", type=int, default=36)
    ap.add_argument("--sizes", default="24,96,240",
                    help="point counts of the build-included mass sweeps (empty: skip them)")
    ap.add_argument("--envelope-runs", type=int, default=5,
                    help="rounds of the 164-point envelope study (0: skip it)")
    ap.add_argument("--envelope-only", action="store_true",
                    help="only the envelope study, not the mass sweeps against the peers")
    ap.add_argument("--sizes-only", action="store_true",
                    help="only the build-included mass sweeps at --sizes")
    args = ap.parse_args()
    if args.sizes and not args.envelope_only:
        size_sweeps(args.runs, [int(n) for n in args.sizes.split(",")])
        print()
        if args.sizes_only:
            return
    if not args.envelope_only:
        mass_sweep(args)
    if args.envelope_runs:
        from bench_envelope import envelope  # noqa: E402 - this directory's

        envelope(args.envelope_runs)


def mass_sweep(args) -> None:
    """The 36-point mass sweep of paper_min_rail against the scipy peer."""
    problem = catapult_opt.load_problem("paper_min_rail")
    masses = [float(m) for m in np.linspace(120.0, 190.0, args.points)]
    vary = {"uav.mass": masses}
    n = len(masses)

    # -- the peer: point after point, or each point from the previous answer --------
    def peer_sweep_warm():
        """The peer again, each point started from the previous feasible answer."""
        need = problem.requirements.stall_margin * problem.launcher.stall_speed()
        out, previous = [], None
        for m in masses:
            point = problem.with_values({"uav.mass": m})
            if previous is not None:
                point = point.with_values({
                    "cords.count": previous["cord_count"],
                    "catapult.brake_force": float(previous["brake_force"]),
                    "catapult.release_position": float(previous["release_position"])})
            out.append(solve_min_rail(point))
            if peer_feasible(out[-1], need, problem.requirements.max_acceleration):
                previous = out[-1]
        return out

    # -- catapult_opt: one worker in this process, then two processes ---------------
    _NLPS.clear()
    t0 = time.perf_counter()
    first = catapult_opt.sweep(problem, vary, workers=1)  # builds the NLP: timed apart
    t_first = time.perf_counter() - t0
    # The contenders take turns, so that a slow spell of the (shared) machine
    # falls on all of them alike.  Within a round the peer's sweep is cut into
    # SLICES runs of points, and a whole 1-worker sweep of catapult_opt runs
    # before each: its time in the round is the mean of those, taken over the
    # same stretch of time as the peer's.
    def one_sweep():
        return catapult_opt.sweep(problem, vary, workers=1)

    t_peer, t_one, t_peer_warm, t_two = [], [], [], []
    slices = np.array_split(np.arange(n), SLICES)
    for _ in range(args.runs):
        peer_time, ours, peer = 0.0, [], []
        for part in slices:
            t, one = timed(one_sweep, 1)
            ours += t
            t0 = time.perf_counter()
            peer += [solve_min_rail(problem.with_values({"uav.mass": masses[i]}))
                     for i in part]
            peer_time += time.perf_counter() - t0
        t_peer.append(peer_time)
        t_one.append(statistics.mean(ours))
        t, _ = timed(peer_sweep_warm, 1)
        t_peer_warm += t
        t, two = timed(lambda: catapult_opt.sweep(problem, vary, workers=2), 1)
        t_two += t
    ratios = [a / b for a, b in zip(t_peer, t_one)]
    cold_iterations = sum(catapult_opt.Optimiser().optimise(
        problem.with_values({"uav.mass": m})).solver["iterations"] for m in masses[:6])

    # -- the same answers? ------------------------------------------------------------
    need = problem.requirements.stall_margin * problem.launcher.stall_speed()
    limit = problem.requirements.max_acceleration
    disagree, worst, both = [], 0.0, 0
    for row, row2, p in zip(one.rows, two.rows, peer):
        ours, theirs = row["verified"], peer_feasible(p, need, limit)
        if row2["verified"] != ours or (ours and abs(row2["objective"] - row["objective"])
                                        > 1e-6 * row["objective"]):
            disagree.append(f"{row['uav.mass']:.1f} kg: 1 and 2 workers differ")
        if ours != theirs:
            disagree.append(f"{row['uav.mass']:.1f} kg: catapult_opt "
                            f"{'feasible' if ours else 'infeasible'}, peer "
                            f"{'feasible' if theirs else 'infeasible'}")
            continue
        if ours:
            both += 1
            rel = abs(p["rail_length"] - row["objective"]) / row["objective"]
            worst = max(worst, rel)
            if rel > AGREE or p["cord_count"] != row["design.cord_count"]:
                disagree.append(f"{row['uav.mass']:.1f} kg: catapult_opt "
                                f"{row['design.cord_count']} cords {row['objective']:.5f} m, "
                                f"peer {p['cord_count']} cords {p['rail_length']:.5f} m")

    iters = [r["iterations"] for r in one.rows]
    solves = [r["solves"] for r in one.rows]
    evaluations = [p["evaluations"] for p in peer]
    feasible = sum(r["verified"] for r in one.rows)
    m_peer, m_one, m_two = (statistics.median(t) for t in (t_peer, t_one, t_two))
    print(f"paper_min_rail, uav.mass = {masses[0]:g}..{masses[-1]:g} kg, {n} points "
          f"({feasible} feasible); medians of {args.runs} runs on this machine")
    print(f"  scipy peer (SLSQP + solve_ivp), point after point  {spread(t_peer)}"
          f"   {m_peer / n * 1e3:7.1f} ms/point")
    m_peer_warm = statistics.median(t_peer_warm)
    print(f"  scipy peer, each point from the previous answer     {spread(t_peer_warm)}"
          f"   {m_peer_warm / n * 1e3:7.1f} ms/point")
    print(f"  catapult_opt, 1 worker                              {spread(t_one)}"
          f"   {m_one / n * 1e3:7.1f} ms/point")
    print(f"  catapult_opt, 2 workers (incl. process start-up)    {spread(t_two)}"
          f"   {m_two / n * 1e3:7.1f} ms/point")
    print(f"  catapult_opt, 1 worker, first sweep incl. NLP build {t_first:8.3f} s")
    print()
    print(f"  speed-up over the peer: 1 worker {m_peer / m_one:.2f}x (run by run: median "
          f"{statistics.median(ratios):.2f}x, min {min(ratios):.2f}x, max {max(ratios):.2f}x),"
          f" 2 workers {m_peer / m_two:.2f}x")
    print(f"  target 20x with 1 worker: {'met' if m_peer / m_one >= 20 else 'NOT met'}")
    print(f"  speed-up over the warm-started peer: 1 worker {m_peer_warm / m_one:.2f}x")
    print(f"  scaling 1 -> 2 workers: {m_one / m_two:.2f}x")
    print(f"  per point, catapult_opt: {statistics.mean(solves):.1f} IPOPT solves "
          f"(relaxation, frontier, counts), {statistics.mean(iters):.1f} iterations (median "
          f"{statistics.median(iters):g}), "
          f"{statistics.mean(r['solve_time'] for r in one.rows) * 1e3:.1f} ms in IPOPT, "
          f"{statistics.mean(r['time'] for r in one.rows) * 1e3:.1f} ms in all")
    starts = {k: sum(r["start"] == k for r in one.rows) for k in ("cold", "warm",
                                                                   "cold after warm")}
    print(f"  warm starts: the first 6 points cost {sum(iters[:6])} iterations warm, "
          f"{cold_iterations} cold; points started {starts}")
    print(f"  per point, peer: {statistics.mean(evaluations):.1f} SLSQP evaluations "
          f"(each a solve_ivp launch; median {statistics.median(evaluations):g})")
    print(f"  answers: {both} points feasible for both, rail lengths agree to "
          f"{worst:.1e} (demanded {AGREE:g}); "
          f"{'all agree' if not disagree else f'{len(disagree)} disagreements:'}")
    for line in disagree:
        print(f"    {line}")
    print(f"  first sweep {first.wall_time:.3f} s wall in sweep()")


if __name__ == "__main__":
    main()
