"""Design optimisation: design space, integer cord count, verified optimum.

The requirements enter the NLP with non-negative slacks under an exact
penalty, so every solve returns a design: one whose slacks vanish is
feasible, and otherwise the slacks say which requirement fails and by how
much.  A free cord count is searched exactly: the relaxation orders the
counts; two solves with the count itself as the objective find the fewest
and the most cords that can meet the requirements; every count between them
is solved, each warm-started from its solved neighbour, and the best
feasible one is re-simulated before it is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .dynamics import PARAMETERS, parameter_values
from .performance import simulator_for
from .problem import Problem, ProblemError
from .schema import DESIGN_VARIABLES
from .simulate import Simulator
from .transcription import (
    NO_LIMIT,
    SETTINGS,
    Grid,
    LaunchNLP,
    Solution,
    Structure,
    scaled_slack,
)
from .verify import Verification, verify

SLACK_WEIGHT = 1e3      # exact penalty on the scaled requirement violations
FEASIBLE_SLACK = 1e-7   # scaled slack below which a solve meets its requirements
MAX_REFINEMENTS = 3
#: design dict key -> problem-file path (the inverse of `schema.DESIGN_VARIABLES`)
DESIGN_PATHS = {name: path for path, name in DESIGN_VARIABLES.items()}
_NLPS: dict[Structure, LaunchNLP] = {}


def nlp_for(structure: Structure) -> LaunchNLP:
    """The NLP of a structure, built on first use and kept for the process."""
    if structure not in _NLPS:
        _NLPS[structure] = LaunchNLP(structure)
    return _NLPS[structure]


@dataclass(frozen=True)
class DesignSpace:
    """Free parameters with bounds and scales, in model units (elevation in rad)."""

    free: tuple[str, ...]
    paths: tuple[str, ...]
    lower: dict
    upper: dict
    scale: np.ndarray

    @classmethod
    def of(cls, problem: Problem) -> DesignSpace:
        paths = tuple(problem.optimisation.variables)
        free = tuple(DESIGN_VARIABLES[path] for path in paths)
        lower, upper = {}, {}
        for path, name in zip(paths, free):
            lo, hi = problem.optimisation.variables[path]
            convert = math.radians if name == "elevation" else float
            lower[name], upper[name] = convert(lo), convert(hi)
        scale = np.array([max(abs(lower[n]), abs(upper[n])) or 1.0 for n in free])
        return cls(free, paths, lower, upper, scale)

    def fixing(self, name: str, value: float) -> tuple[dict, dict]:
        """Bounds with one variable fixed."""
        return {**self.lower, name: value}, {**self.upper, name: value}


@dataclass
class CountResult:
    """The best design found for one cord count.

    ``solution`` is None for a count outside the range the frontier solves
    found feasible: it was not solved, and cannot meet the requirements.
    """

    count: int
    solution: Solution | None
    feasible: bool


@dataclass
class Search:
    """Every solve of one optimisation: the relaxation, the frontier, each cord count.

    ``relaxed`` is None when the search was warm-started from a neighbour's:
    the neighbour's frontier and counts are the better starts, and the
    frontier alone bounds the counts.
    """

    relaxed: Solution | None
    counts: list[CountResult]
    frontier: dict = field(default_factory=dict)
    structure: Structure | None = None
    grid: Grid | None = None
    objective_scale: float = 1.0

    @property
    def converged(self) -> bool:
        """Every solve of the search converged (its answers are local optima)."""
        solves = [self.relaxed, *self.frontier.values(), *(r.solution for r in self.counts)]
        return all(s.success for s in solves if s is not None)


@dataclass
class OptimisationResult:
    """The answer to an optimisation problem.

    Attributes
    ----------
    design : dict
        ``cord_count`` (int), ``brake_force`` (N), ``release_position`` (m),
        ``uav_mass`` (kg), ``stretch`` (-), ``elevation`` (deg).
    objective : float
        The objective's value at the optimum, in its own unit.
    rail_length : float
        Rail the design needs, m.
    feasible : bool
        A design meeting every requirement was found and verified.
    feasible_counts : dict
        Cord count -> objective, for every count that can meet the requirements.
    verified : Verification or None
        The re-simulation of the reported design.
    solver : dict
        Iterations, time, number of solves, build time, grid, refinements.
    diagnosis : list of str
        For an infeasible problem: which requirement fails and by how much.
    """

    problem: Problem
    design: dict
    objective: float
    rail_length: float
    feasible: bool
    feasible_counts: dict
    verified: Verification | None
    solver: dict
    diagnosis: list[str] = field(default_factory=list)
    solution: Solution | None = None
    search: Search | None = None

    @property
    def failed_counts(self) -> dict:
        """Cord count -> IPOPT's status, for counts whose solve did not converge."""
        if self.search is None:
            return {}
        return {r.count: r.solution.status for r in self.search.counts
                if r.solution is not None and not r.solution.success}

    @property
    def count_designs(self) -> dict:
        """Cord count -> the best design the NLP found for it, for every feasible count."""
        if self.search is None:
            return {}
        return {r.count: _design(r.solution.figures["parameters"]) for r in self.search.counts
                if r.feasible}

    def design_problem(self) -> Problem:
        """The problem with the design found put in, ready to simulate or share."""
        return self.problem.with_values({DESIGN_PATHS[name]: value
                                         for name, value in self.design.items()})

    def to_dict(self) -> dict:
        o = self.problem.optimisation
        return {
            "problem": self.problem.name, "fidelity": self.problem.fidelity,
            "objective": {"name": o.objective, "value": self.objective},
            "design": self.design, "rail_length": self.rail_length,
            "feasible": self.feasible,
            "feasible_counts": {str(k): v for k, v in self.feasible_counts.items()},
            "failed_counts": {str(k): v for k, v in self.failed_counts.items()},
            "verified": self.verified.to_dict() if self.verified else None,
            "solver": self.solver, "diagnosis": self.diagnosis,
        }


class Optimiser:
    """Solves optimisation problems, keeping NLPs and simulators between calls."""

    def __init__(self):
        self._simulators: dict = {}
        self.solves = 0
        self.iterations = 0
        self.solve_time = 0.0

    def simulator(self, problem: Problem) -> Simulator:
        key = (problem.fidelity, problem.simulation)
        if key not in self._simulators:
            self._simulators[key] = simulator_for(problem)
        return self._simulators[key]

    # -- one structure ---------------------------------------------------------
    def _settings(self, problem: Problem, objective_scale: float, weight: float) -> np.ndarray:
        req, uav = problem.requirements, problem.launcher.uav
        values = {"max_acceleration": req.max_acceleration, "stall_margin": req.stall_margin,
                  "stall_speed": uav.stall_speed or 0.0,
                  "max_lift_coefficient": uav.max_lift_coefficient or 1.0,
                  "max_rail_length": req.max_rail_length or NO_LIMIT,
                  "objective_scale": objective_scale, "objective_weight": weight,
                  "slack_weight": SLACK_WEIGHT, "count_weight": 0.0}
        return np.array([values[name] for name in SETTINGS])

    def _solve(self, nlp: LaunchNLP, parameters, bounds, cold: _ColdStart,
               warm: Solution | None = None) -> Solution:
        """Solve from ``warm`` (a neighbouring solution) or cold.

        A warm start that fails is retried cold from the simulated guess, and
        that from a straight-line guess, before the solve counts as failed.
        """
        if warm is not None and warm.success:
            w, lam_x, lam_g = warm.start or (warm.w, warm.lam_x, warm.lam_g)
            sol = nlp.solve(parameters, bounds, w, (lam_x, lam_g))
            self._count(sol)
            if sol.success:
                return sol
        for w0 in (cold.w0(), cold.crude()):
            sol = nlp.solve(parameters, bounds, w0)
            self._count(sol)
            if sol.success:
                break
        return sol

    def _count(self, sol: Solution) -> None:
        self.solves += 1
        self.iterations += sol.iterations
        self.solve_time += sol.time

    @staticmethod
    def _slack(nlp: LaunchNLP, sol: Solution) -> float:
        return float(scaled_slack(nlp.block(sol.w, "slack")))

    def _search(self, problem, space, nlp, parameters, cold, warm: Search | None) -> Search:
        """Solve the allowed cord counts (or the one design) and classify each.

        With a free count, two solves first find the fewest and the most
        cords that can meet the requirements (the count itself the
        objective); only the counts between them are solved one by one, and
        those outside are reported as unable to meet the requirements.  When
        neither can meet them, only the counts either side of the closer one
        are solved, for the diagnosis.  Should a frontier solve fail, or the
        two disagree, or leave no integer between them, every count is
        solved.  A cold search starts from the relaxation (the count
        continuous); a warm one from the neighbour's frontier and counts.
        """
        bounds = nlp.bounds(space.lower, space.upper, space.scale)
        if "cord_count" not in space.free:
            relaxed = self._solve(nlp, parameters, bounds, cold, warm and warm.relaxed)
            n = problem.launcher.cords.count
            return Search(relaxed, [self._classify(nlp, n, relaxed)])
        relaxed = None if warm is not None else self._solve(nlp, parameters, bounds, cold)
        lo, hi = int(space.lower["cord_count"]), int(space.upper["cord_count"])
        j = space.free.index("cord_count")
        frontier = {}
        for sense in (1, -1):
            settings = self._settings(problem, 1.0, 0.0)  # no objective: the count alone
            settings[SETTINGS.index("count_weight")] = float(sense)
            weights = np.concatenate([parameters[:-len(SETTINGS)], settings])
            start = warm.frontier.get(sense) if warm is not None else relaxed
            frontier[sense] = self._solve(nlp, weights, bounds, cold, start)
        candidates = range(lo, hi + 1)
        ends = {s: nlp.block(f.w, "design")[j] * space.scale[j] for s, f in frontier.items()}
        if all(f.success for f in frontier.values()):
            slacks = {s: self._slack(nlp, f) for s, f in frontier.items()}
            if max(slacks.values()) < FEASIBLE_SLACK:
                between = range(max(lo, math.ceil(ends[1] - 1e-6)),
                                min(hi, math.floor(ends[-1] + 1e-6)) + 1)
                if len(between):
                    candidates = between
            elif min(slacks.values()) >= FEASIBLE_SLACK:
                # no count can launch: the diagnosis needs only the counts nearest
                # the design that comes closest
                closest = ends[min(slacks, key=slacks.get)]
                candidates = sorted({min(hi, max(lo, math.floor(closest))),
                                     min(hi, max(lo, math.ceil(closest)))})
        previous = {r.count: r.solution for r in warm.counts
                    if r.solution is not None and r.solution.success} if warm else {}
        if relaxed is not None and relaxed.success:
            centre = nlp.block(relaxed.w, "design")[j] * space.scale[j]
        else:  # the neighbour's best count, else the problem's own
            centre = next((r.count for r in warm.counts if r.feasible), None) if warm else None
            centre = problem.launcher.cords.count if centre is None else centre
        done: dict[int, Solution] = {}
        results = [CountResult(n, None, False) for n in range(lo, hi + 1) if n not in candidates]
        for n in sorted(candidates, key=lambda n: (abs(n - centre), n)):
            near = min(done or previous, key=lambda m: abs(m - n), default=None)
            start = previous.get(n) or done.get(near) or previous.get(near) or relaxed \
                or frontier[1]
            sol = self._solve(nlp, parameters, nlp.bounds(*space.fixing("cord_count", n),
                                                          space.scale), cold, start)
            if sol.success:
                done[n] = sol
            results.append(self._classify(nlp, n, sol))
        return Search(relaxed, sorted(results, key=lambda r: r.count), frontier=frontier)

    def _classify(self, nlp: LaunchNLP, count: int, sol: Solution) -> CountResult:
        return CountResult(count, sol, sol.success and self._slack(nlp, sol) < FEASIBLE_SLACK)

    # -- the whole problem -----------------------------------------------------
    def optimise(self, problem: Problem, warm: OptimisationResult | None = None
                 ) -> OptimisationResult:
        """Optimise the problem's design; verify the answer by simulation.

        Parameters
        ----------
        problem : Problem
            A problem with an ``optimise`` section.
        warm : OptimisationResult, optional
            The result of a neighbouring problem of the same structure (a
            sweep's previous point): every solve starts from its solutions.
        """
        o = problem.optimisation
        if o is None:
            raise ProblemError(problem.source, ["optimise: missing section; add "
                                                "optimise.objective and optimise.variables"])
        space = DesignSpace.of(problem)
        p0 = parameter_values(problem.launcher)
        simulator = self.simulator(problem)
        grid = Grid(*o.intervals, o.substeps)
        if warm is not None and warm.search is not None:
            grid = warm.search.grid
        start = (self.solves, self.iterations, self.solve_time)
        build_time, refinements = 0.0, 0
        while True:
            structure = Structure(problem.fidelity, space.free, o.measure, o.maximise,
                                  problem.launcher.uav.stall_speed is None, grid)
            if warm is not None and (warm.search is None or warm.search.structure != structure):
                warm = None
            built = structure not in _NLPS
            nlp = nlp_for(structure)
            build_time += nlp.build_time if built else 0.0
            cold = _ColdStart(nlp, simulator, p0, space.scale)
            if warm is not None:
                scale = warm.search.objective_scale
            else:
                figures0 = nlp.figures(cold.w0(), np.concatenate(
                    [p0, space.scale, self._settings(problem, 1.0, 1.0)]))
                scale = max(abs(_measure(o.measure, figures0)), 1e-3)
            parameters = np.concatenate([p0, space.scale, self._settings(problem, scale, 1.0)])
            search = self._search(problem, space, nlp, parameters, cold,
                                  warm.search if warm is not None else None)
            search.structure, search.grid, search.objective_scale = structure, grid, scale
            feasible = [r for r in search.counts if r.feasible]
            if not feasible:
                break
            best = min(feasible, key=lambda r: (-1 if o.maximise else 1)
                       * _measure(o.measure, r.solution.figures))
            check = verify(problem, best.solution.figures["parameters"], best.solution.figures,
                           simulator, o.verify_tolerance)
            sol = best.solution
            if check.ok:
                sol, check = self._back_off(problem, space, nlp, parameters, cold, best, check,
                                            simulator)
            if check.ok or refinements == MAX_REFINEMENTS:
                break
            grid, refinements, warm = grid.refined(), refinements + 1, None
        stats = {"solves": self.solves - start[0], "iterations": self.iterations - start[1],
                 "time": self.solve_time - start[2], "build_time": build_time,
                 "grid": {"intervals": list(grid.intervals), "substeps": grid.substeps},
                 "refinements": refinements}
        if not feasible:
            return self._infeasible(problem, nlp, search, simulator, stats)
        counts = {r.count: _measure(o.measure, r.solution.figures) for r in feasible}
        counts[best.count] = _measure(o.measure, sol.figures)
        return OptimisationResult(
            problem, _design(sol.figures["parameters"]), _measure(o.measure, sol.figures),
            sol.figures["rail_length"], check.ok, counts,
            check, stats, [] if check.ok else check.problems, sol, search)

    def _back_off(self, problem, space, nlp, parameters, cold, best, check, simulator):
        """Move each limit the simulation misses by 1.5 times the shortfall; solve again.

        On its shooting grid the NLP puts an active requirement a hair either
        side of its limit (by the RK4 error, within the verification
        tolerance). Solving again, warm, with that limit tightened by the
        shortfall the simulation found gives a design the simulation confirms
        with margins >= 0, for a change in the objective of the same small
        order.  The problem's own limits are what the verification checks.
        """
        sol = best.solution
        settings = parameters[-len(SETTINGS):].copy()
        at = SETTINGS.index
        bounds = (nlp.bounds(*space.fixing("cord_count", best.count), space.scale)
                  if "cord_count" in space.free
                  else nlp.bounds(space.lower, space.upper, space.scale))
        for _ in range(2):
            perf = check.performance
            short = {k: -m for k, m in perf.margins.items() if m < 0}
            if not short:
                break
            if "acceleration" in short:
                settings[at("max_acceleration")] -= 1.5 * short["acceleration"]
            if "release_speed" in short:
                need = problem.requirements.stall_margin * perf.stall_speed
                settings[at("stall_margin")] *= (need + 1.5 * short["release_speed"]) / need
            if "rail_length" in short:
                settings[at("max_rail_length")] -= 1.5 * short["rail_length"]
            again = self._solve(nlp, np.concatenate([parameters[:-len(SETTINGS)], settings]),
                                bounds, cold, sol)
            if not (again.success and self._slack(nlp, again) < FEASIBLE_SLACK):
                break
            recheck = verify(problem, again.figures["parameters"], again.figures, simulator,
                             problem.optimisation.verify_tolerance)
            if not recheck.ok:
                break
            sol, check = again, recheck
        return sol, check

    def _infeasible(self, problem, nlp, search, simulator, stats) -> OptimisationResult:
        """The least-violation design, simulated, and what it fails by."""
        tried = [r for r in search.counts if r.solution is not None]
        solved = [r for r in tried if r.solution.success] or tried
        sol = min(solved, key=lambda r: self._slack(nlp, r.solution)).solution
        p = sol.figures["parameters"]
        check = verify(problem, p, sol.figures, simulator, problem.optimisation.verify_tolerance)
        lines = diagnose(problem, check, sol.success)
        return OptimisationResult(problem, _design(p), _measure(problem.optimisation.measure,
                                                                 sol.figures),
                                  sol.figures["rail_length"], False, {}, check, stats, lines,
                                  sol, search)


class _ColdStart:
    """The initial guess from a simulation of the problem's own design, made when needed."""

    def __init__(self, nlp: LaunchNLP, simulator: Simulator, p0: np.ndarray, scale):
        self._args, self._w0 = (nlp, simulator, p0, scale), None

    def w0(self) -> np.ndarray:
        if self._w0 is None:
            nlp, simulator, p0, scale = self._args
            # the NLP ends at the farthest point (3); the guess needs no more
            self._w0 = nlp.initial_guess(simulator.run(p0, until="farthest"), p0, scale)
        return self._w0

    def crude(self) -> np.ndarray:
        """A straight-line guess through the phases, independent of any simulation."""
        nlp, _, p0, scale = self._args
        return nlp.initial_guess(None, p0, scale)


def diagnose(problem: Problem, check: Verification, converged: bool) -> list[str]:
    """In the engineer's terms: which requirement cannot be met, and by how much."""
    perf, req = check.performance, problem.requirements
    lines = ["no design within the bounds meets every requirement; at the best design "
             "found (re-simulated):"]
    if not converged:
        lines.append("(the solver did not converge; these are the figures of its last design)")
    if perf.failure:
        lines.append(f"the launch fails: {perf.failure}")
    need = req.stall_margin * perf.stall_speed
    m = perf.margins
    # a shortfall within the verification tolerance is the NLP's rounding, not a cause
    failing = perf.failing(req, problem.optimisation.verify_tolerance)
    if "acceleration" in failing:
        lines.append(f"peak acceleration {perf.peak_acceleration_g:.2f} g exceeds the "
                     f"{req.max_acceleration:g} g limit by {-m['acceleration']:.2f} g")
    if "release_speed" in failing:
        lines.append(f"release speed {perf.release_speed:.2f} m/s is {-m['release_speed']:.2f}"
                     f" m/s short of the {need:.2f} m/s needed ({req.stall_margin:g} x "
                     f"v_stall {perf.stall_speed:.2f} m/s)")
    if "rail_length" in failing:
        lines.append(f"the rail needed, {perf.rail_length:.3f} m, is {-m['rail_length']:.3f} m"
                     f" longer than the {req.max_rail_length:g} m allowed")
    if len(lines) == 1:
        lines.append("every requirement holds in the simulation, but the NLP could not "
                     "confirm it; try a finer grid (optimise.intervals)")
    return lines


def _measure(measure: str, figures: dict) -> float:
    """The objective's value in its own unit from a figures dict."""
    p = figures["parameters"]
    if measure == "uav_mass":
        return float(p[PARAMETERS.index("uav_mass")])
    if measure == "cord_count":
        return float(p[PARAMETERS.index("cord_count")])
    if measure == "peak_acceleration":
        return figures["peak_acceleration_g"]
    return figures[measure]


def _design(p: np.ndarray) -> dict:
    """The design vector in the problem file's units."""
    v = dict(zip(PARAMETERS, map(float, p)))
    return {"cord_count": int(round(v["cord_count"])), "brake_force": v["brake_force"],
            "release_position": v["release_position"], "uav_mass": v["uav_mass"],
            "stretch": v["stretch"], "elevation": round(math.degrees(v["elevation"]), 10)}


_DEFAULT = Optimiser()


def optimise(problem: Problem, warm: OptimisationResult | None = None,
             optimiser: Optimiser | None = None) -> OptimisationResult:
    """Optimise a problem's design (see `Optimiser.optimise`)."""
    return (optimiser or _DEFAULT).optimise(problem, warm)
