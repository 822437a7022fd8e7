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
from dataclasses import asdict, dataclass, field

import numpy as np

from . import interrupts
from .dynamics import parameter_values
from .errors import ProblemError
from .performance import evaluate, simulator_for
from .problem import Problem
from .scenarios import problems as scenario_problems
from .settings import SearchSettings, ShootingGrid
from .simulation import Simulator
from .transcription import NO_LIMIT, LaunchNLP, NlpParameters, Solution, Structure, suffix
from .verify import Verification, verify_scenarios
from .vocabulary import BY_PARAMETER, DESIGN_VARIABLES, REQUIREMENTS, design_of

_NLPS: dict[Structure, LaunchNLP] = {}


def nlp_for(structure: Structure) -> LaunchNLP:
    """The NLP of a structure: compiled code from the disk cache (`nlp_cache`) if there is
    any for it, else built; kept for the process."""
    if structure not in _NLPS:
        from . import nlp_cache

        _NLPS[structure] = nlp_cache.load(structure) or LaunchNLP(structure)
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
        variables = [DESIGN_VARIABLES[path] for path in paths]
        free = tuple(v.parameter for v in variables)
        lower, upper = {}, {}
        for v in variables:
            lo, hi = problem.optimisation.variables[v.path]
            lower[v.parameter], upper[v.parameter] = v.to_si(lo), v.to_si(hi)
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
    grid: ShootingGrid | None = None
    objective_scale: float = 1.0
    #: the cord count's bounds, (min, max)
    count_bounds: tuple = ()
    #: the count set came from a certificate (frontier and other counts not solved)
    certified: bool = False
    #: a prediction of the next point's count set (see `continuation.Certificate`)
    certificate: object = None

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
    simulator: Simulator | None = field(default=None, repr=False, compare=False)
    _loads: dict | None = field(default=None, repr=False, compare=False)

    def loads(self) -> dict:
        """Scenario name -> the loads of the design's launch there, simulated to rest.

        One name, ``nominal``, without scenarios.  Simulated on first use.
        """
        if self._loads is None:
            simulator = self.simulator or simulator_for(self.problem)
            self._loads = {}
            for name, case in scenario_problems(self.design_problem()):
                p = parameter_values(case.launcher)
                self._loads[name] = evaluate(simulator.run(p), case, p, loads=True).loads
        return self._loads

    @property
    def warnings(self) -> tuple:
        """Where the reported design lies outside the model's range (`validity`)."""
        return self.verified.performance.warnings if self.verified is not None else ()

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
        return {r.count: design_of(r.solution.figures) for r in self.search.counts
                if r.feasible}

    def design_problem(self) -> Problem:
        """The problem with the design found put in, ready to simulate or share."""
        return self.problem.with_values({BY_PARAMETER[name].path: value
                                         for name, value in self.design.items()})

    def to_dict(self) -> dict:
        o = self.problem.optimisation
        return {
            "problem": self.problem.name, "fidelity": self.problem.fidelity,
            "objective": {"name": o.objective.text, "value": self.objective},
            "design": self.design, "rail_length": self.rail_length,
            "feasible": self.feasible,
            "feasible_counts": {str(k): v for k, v in self.feasible_counts.items()},
            "failed_counts": {str(k): v for k, v in self.failed_counts.items()},
            "verified": self.verified.to_dict() if self.verified else None,
            "binding": [{"scenario": case, "requirement": req, "margin": margin}
                        for case, req, margin in self.verified.binding(o.verify_tolerance)]
            if self.verified else [],
            "loads": {name: v.to_dict() for name, v in self.loads().items()}
            if self.feasible else None,
            "warnings": [w.to_dict() for w in self.warnings],
            "solver": self.solver, "diagnosis": self.diagnosis,
        }


@dataclass
class SearchContext:
    """Everything the solves of one optimisation share.

    Attributes
    ----------
    problem : Problem
        The problem being optimised.
    cases : list of (str, Problem)
        Its scenarios, the nominal one (the problem itself) first.
    space : DesignSpace
        Its free parameters, bounds and scales.
    nlp : LaunchNLP
        The NLP of its structure.
    parameters : NlpParameters
        The NLP's parameters for this problem (objective weight 1).
    cold : ColdStart
        Initial guesses for a solve with no neighbour to start from.
    simulator : Simulator
        The verifying simulator.
    settings : SearchSettings
        Tolerances, penalty and repair settings.
    """

    problem: Problem
    cases: list
    space: DesignSpace
    nlp: LaunchNLP
    parameters: NlpParameters
    cold: ColdStart
    simulator: Simulator
    settings: SearchSettings
    fast: bool = False

    def feasible(self, sol: Solution) -> bool:
        """The solve converged with every requirement met (to the feasibility slack)."""
        return sol.success and sol.violation < self.settings.feasible_slack

    def bounds(self, count: int | None = None):
        """The design bounds, with the cord count fixed at ``count`` if given."""
        space = self.space
        if count is None:
            return self.nlp.bounds(space.lower, space.upper, space.scale)
        return self.nlp.bounds(*space.fixing("cord_count", count), space.scale)

    def verify(self, sol: Solution) -> Verification:
        """Re-simulate a solution's design in every scenario against its figures."""
        return verify_scenarios(self.cases, sol.figures, self.simulator,
                                self.settings.verify_tolerance, self.fast)


class Optimiser:
    """Solves optimisation problems, keeping NLPs and simulators between calls.

    Parameters
    ----------
    fast_verification : bool
        Verify optima with the batch simulator first (`verify.verify`), the
        event-driven simulator only for close calls: what pays over a sweep,
        once the batch simulator's set-up (about 0.1 s) is spent.
    """

    def __init__(self, fast_verification: bool = False):
        self.fast_verification = fast_verification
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
    def _solve(self, ctx: SearchContext, parameters: NlpParameters, bounds,
               warm: Solution | None = None) -> Solution:
        """Solve from ``warm`` (a neighbouring solution) or cold.

        A warm start that fails is retried cold from the simulated guess, and
        that from a straight-line guess, before the solve counts as failed.
        """
        nlp = ctx.nlp
        if warm is not None and warm.success:
            w, lam_x, lam_g = warm.start or (warm.w, warm.lam_x, warm.lam_g)
            sol = nlp.solve(parameters, bounds, w, (lam_x, lam_g))
            self._count(sol)
            if sol.success:
                return sol
        for w0 in (ctx.cold.w0(), ctx.cold.crude()):
            sol = nlp.solve(parameters, bounds, w0)
            self._count(sol)
            if sol.success:
                break
        return sol

    def _count(self, sol: Solution) -> None:
        self.solves += 1
        self.iterations += sol.iterations
        self.solve_time += sol.time

    def _search(self, ctx: SearchContext, warm: Search | None) -> Search:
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
        space, nlp, parameters = ctx.space, ctx.nlp, ctx.parameters
        bounds = ctx.bounds()
        if "cord_count" not in space.free:
            relaxed = self._solve(ctx, parameters, bounds, warm and warm.relaxed)
            n = ctx.problem.launcher.cords.count
            return Search(relaxed, [self._classify(ctx, n, relaxed)])
        lo, hi = int(space.lower["cord_count"]), int(space.upper["cord_count"])
        if warm is not None and warm.certificate is not None:
            certified = self._certified(ctx, warm, lo, hi)
            if certified is not None:
                return certified
        relaxed = None if warm is not None else self._solve(ctx, parameters, bounds)
        j = space.free.index("cord_count")
        frontier = {}
        for sense in (1, -1):
            # no objective: the count alone, fewest (+1) or most (-1)
            weights = parameters.replace({"objective_scale": 1.0, "objective_weight": 0.0,
                                          "count_weight": float(sense)})
            start = warm.frontier.get(sense) if warm is not None else relaxed
            frontier[sense] = self._solve(ctx, weights, bounds, start)
        candidates = range(lo, hi + 1)
        ends = {s: nlp.block(f.w, "design")[j] * space.scale[j] for s, f in frontier.items()}
        if all(f.success for f in frontier.values()):
            slacks = {s: f.violation for s, f in frontier.items()}
            if max(slacks.values()) < ctx.settings.feasible_slack:
                between = range(max(lo, math.ceil(ends[1] - 1e-6)),
                                min(hi, math.floor(ends[-1] + 1e-6)) + 1)
                if len(between):
                    candidates = between
            elif min(slacks.values()) >= ctx.settings.feasible_slack:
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
            centre = ctx.problem.launcher.cords.count if centre is None else centre
        done: dict[int, Solution] = {}
        results = [CountResult(n, None, False) for n in range(lo, hi + 1) if n not in candidates]
        for n in sorted(candidates, key=lambda n: (abs(n - centre), n)):
            near = min(done or previous, key=lambda m: abs(m - n), default=None)
            start = previous.get(n) or done.get(near) or previous.get(near) or relaxed \
                or frontier[1]
            sol = self._solve(ctx, parameters, ctx.bounds(n), start)
            if sol.success:
                done[n] = sol
            results.append(self._classify(ctx, n, sol))
        return Search(relaxed, sorted(results, key=lambda r: r.count), frontier=frontier,
                      count_bounds=(lo, hi))

    def _certified(self, ctx: SearchContext, warm: Search, lo: int, hi: int) -> Search | None:
        """The count search from a certificate: only the predicted best count solved.

        None when the certificate does not single out the count set and the
        best count, or the best count's solve does not land in its predicted
        band: the exact search then runs.
        """
        from .continuation import SAFETY

        cert, sense = warm.certificate, ctx.problem.optimisation.objective.sense
        ends = []
        for end, rounding in ((1, math.ceil), (-1, math.floor)):
            e = cert.ends.get(end)
            if e == "bound":
                ends.append(lo if end == 1 else hi)
                continue
            if e is None:
                return None
            low, high = (rounding(e.value + k * SAFETY * e.error + end * 1e-6)
                         for k in (-1, 1))
            if low != high:
                return None
            ends.append(min(hi, max(lo, low)))
        counts = range(ends[0], ends[1] + 1)
        if not counts or any(n not in cert.objectives for n in counts):
            return None
        band = {n: cert.objectives[n] for n in counts}
        best = min(counts, key=lambda n: sense * band[n].value)
        b = band[best]
        for n in counts:
            if n != best and not sense * (band[n].value - b.value) > SAFETY * (
                    band[n].error + b.error):
                return None
        previous = {r.count: r.solution for r in warm.counts if r.solution is not None}
        sol = self._solve(ctx, ctx.parameters, ctx.bounds(best), previous.get(best))
        value = ctx.problem.optimisation.value(sol.figures) if sol.success else math.nan
        if not (ctx.feasible(sol) and abs(value - b.value) <= SAFETY * b.error
                + 1e-9 * max(abs(value), 1.0)):
            return None
        results = [CountResult(n, previous.get(n), False) for n in range(lo, hi + 1)
                   if n != best]
        results.append(CountResult(best, sol, True))
        return Search(None, sorted(results, key=lambda r: r.count), frontier=warm.frontier,
                      count_bounds=(lo, hi), certified=True)

    @staticmethod
    def _classify(ctx: SearchContext, count: int, sol: Solution) -> CountResult:
        return CountResult(count, sol, ctx.feasible(sol))

    # -- the whole problem -----------------------------------------------------
    def optimise(self, problem: Problem, warm: OptimisationResult | None = None
                 ) -> OptimisationResult:
        """Optimise the problem's design; verify the answer by simulation.

        Parameters
        ----------
        problem : Problem, or a path or shipped name
            A problem with an ``optimise`` section.
        warm : OptimisationResult, optional
            The result of a neighbouring problem of the same structure (a
            sweep's previous point): every solve starts from its solutions.
        """
        from .arguments import instance_arg, problem_arg

        problem = problem_arg(problem)
        instance_arg(warm, "warm", OptimisationResult,
                     "the OptimisationResult of a neighbouring problem")
        o = problem.optimisation
        if o is None:
            raise ProblemError(problem.source, ["optimise: missing section; add "
                                                "optimise.objective and optimise.variables"])
        settings = o.search
        space = DesignSpace.of(problem)
        cases = scenario_problems(problem)
        p0 = [parameter_values(case.launcher) for _, case in cases]
        simulator = self.simulator(problem)
        grid = o.grid
        if warm is not None and warm.search is not None:
            grid = warm.search.grid
        start = (self.solves, self.iterations, self.solve_time)
        build_time, refinements, compiled = 0.0, 0, True
        while True:
            structure = structure_of(problem, grid)
            if warm is not None and (warm.search is None or warm.search.structure != structure):
                warm = None
            built = structure not in _NLPS
            nlp = nlp_for(structure)
            build_time += nlp.build_time if built else 0.0
            compiled = compiled and nlp.is_compiled
            cold = ColdStart(nlp, simulator, p0, space.scale)
            if warm is not None:
                scale = warm.search.objective_scale
            elif o.anchor is not None:  # a change of the order of the variable's own scale
                scale = 1.0
            else:
                probe = nlp_parameters(nlp, problem, space, 1.0)
                scale = max(abs(o.value(nlp.figures(cold.w0(), probe))), 1e-3)
            parameters = nlp_parameters(nlp, problem, space, scale)
            ctx = SearchContext(problem, cases, space, nlp, parameters, cold, simulator,
                                settings, self.fast_verification)
            search = self._search(ctx, warm.search if warm is not None else None)
            search.structure, search.grid, search.objective_scale = structure, grid, scale
            feasible = [r for r in search.counts if r.feasible]
            if not feasible:
                break
            best = min(feasible, key=lambda r: o.objective.sense * o.value(r.solution.figures))
            check = ctx.verify(best.solution)
            sol = best.solution
            if check.ok:
                sol, check = self._back_off(ctx, best, check)
            if check.ok or refinements == settings.refinements:
                break
            grid, refinements, warm = grid.refined(), refinements + 1, None
        stats = {"solves": self.solves - start[0], "iterations": self.iterations - start[1],
                 "time": self.solve_time - start[2], "build_time": build_time,
                 "compiled": compiled,
                 "grid": {"intervals": list(grid.intervals), "substeps": grid.substeps},
                 "refinements": refinements}
        if not feasible:
            return self._infeasible(ctx, search, stats)
        counts = {r.count: o.value(r.solution.figures) for r in feasible}
        counts[best.count] = o.value(sol.figures)
        return OptimisationResult(
            problem, design_of(sol.figures), o.value(sol.figures),
            sol.figures["rail_length_needed"], check.ok, counts,
            check, stats, [] if check.ok else check.problems, sol, search, simulator)

    def _back_off(self, ctx: SearchContext, best: CountResult, check: Verification):
        """Move each limit the simulation misses inward by a multiple of the shortfall.

        On its shooting grid the NLP puts an active requirement a hair either
        side of its limit (by the RK4 error, within the verification
        tolerance).  Solving again, warm, with that limit tightened by
        `SearchSettings.back_off_factor` times the shortfall the simulation
        found gives a design the simulation confirms with margins >= 0, for a
        change in the objective of the same small order.  The problem's own
        limits are what the verification checks.
        """
        sol, settings = best.solution, ctx.settings
        parameters = ctx.parameters
        bounds = ctx.bounds(best.count if "cord_count" in ctx.space.free else None)
        for _ in range(settings.back_off_rounds):
            checks = list((check.scenarios or {"": check}).values())
            short = {f"tighten.{name}{suffix(k)}": -m for k, v in enumerate(checks)
                     for name, m in v.performance.margins.items()
                     if m < 0 and name in ctx.nlp.structure.requirements}
            if not short:
                break
            parameters = parameters.replace({
                key: parameters[key] + settings.back_off_factor * s for key, s in short.items()})
            again = self._solve(ctx, parameters, bounds, sol)
            if not ctx.feasible(again):
                break
            recheck = ctx.verify(again)
            if not recheck.ok:
                break
            sol, check = again, recheck
        return sol, check

    def _infeasible(self, ctx: SearchContext, search: Search, stats: dict
                    ) -> OptimisationResult:
        """The least-violation design, simulated, and what it fails by."""
        tried = [r for r in search.counts if r.solution is not None]
        solved = [r for r in tried if r.solution.success] or tried
        sol = min(solved, key=lambda r: r.solution.violation).solution
        check = ctx.verify(sol)
        lines = diagnose(ctx.problem, check, sol.success)
        return OptimisationResult(ctx.problem, design_of(sol.figures),
                                  ctx.problem.optimisation.value(sol.figures),
                                  sol.figures["rail_length_needed"], False, {}, check, stats,
                                  lines, sol, search, ctx.simulator)


class ColdStart:
    """The initial guess from simulations of the problem's own design, made when needed.

    ``p0`` holds every scenario's parameter vector, the nominal one first.
    """

    def __init__(self, nlp: LaunchNLP, simulator: Simulator, p0: list, scale):
        self._args, self._w0 = (nlp, simulator, p0, scale), None

    def w0(self) -> np.ndarray:
        if self._w0 is None:
            nlp, simulator, p0, scale = self._args
            # the NLP ends at the farthest point (3); the guess needs no more
            runs = [simulator.run(p, until="farthest") for p in p0]
            self._w0 = nlp.initial_guess(runs, p0, scale)
        return self._w0

    def crude(self) -> np.ndarray:
        """A straight-line guess through the phases, independent of any simulation."""
        nlp, _, p0, scale = self._args
        return nlp.initial_guess([None] * len(p0), p0, scale)


def nlp_settings(problem: Problem, objective_scale: float, weight: float = 1.0) -> dict:
    """The NLP's settings by name: a scenario's requirements, the objective's weighting."""
    uav = problem.launcher.uav
    req = asdict(problem.requirements)
    for key in ("max_rail_length", "max_rope_tension", "max_trolley_deceleration"):
        req[key] = req[key] or NO_LIMIT
    return {**req, "stall_speed": uav.stall_speed or 0.0,
            "max_lift_coefficient": uav.max_lift_coefficient or 1.0,
            "objective_scale": objective_scale, "objective_weight": weight,
            "slack_weight": problem.optimisation.search.slack_weight, "count_weight": 0.0,
            "anchor": problem.optimisation.anchor[1] if problem.optimisation.anchor else 0.0}


def nlp_parameters(nlp: LaunchNLP, problem: Problem, space: DesignSpace,
                   objective_scale: float) -> NlpParameters:
    """The parameters of ``problem``'s NLP: every scenario's model and requirements."""
    cases = scenario_problems(problem)
    return nlp.parameters([parameter_values(c.launcher) for _, c in cases], space.scale,
                          [nlp_settings(c, objective_scale) for _, c in cases])


def structure_of(problem: Problem, grid: ShootingGrid | None = None) -> Structure:
    """The NLP structure of an optimisation problem, on its own grid or on ``grid``."""
    o = problem.optimisation
    cases = scenario_problems(problem)
    return Structure(problem.fidelity, DesignSpace.of(problem).free, o.objective.text,
                     problem.launcher.uav.stall_speed is None, grid or o.grid, o.search.ipopt,
                     len(cases), o.worst, nlp_requirements(cases),
                     o.anchor[0] if o.anchor else None)


def nlp_requirements(cases: list) -> tuple[str, ...]:
    """The requirements an NLP needs: the core ones, and the optional ones any scenario sets."""
    return tuple(name for name, r in REQUIREMENTS.items() if not r.optional or any(
        getattr(case.requirements, r.setting) is not None for _, case in cases))


def diagnose(problem: Problem, check: Verification, converged: bool) -> list[str]:
    """In the engineer's terms: which requirement cannot be met, and by how much.

    For a robust design, each line names the scenario it happens in.
    """
    lines = ["no design within the bounds meets every requirement; at the best design "
             "found (re-simulated):"]
    if not converged:
        lines.append("(the solver did not converge; these are the figures of its last design)")
    cases = dict(scenario_problems(problem))
    for name, v in (check.scenarios or {"": check}).items():
        perf, case = v.performance, cases.get(name, problem)
        where = f"in scenario {name!r}: " if name else ""
        if perf.failure:
            lines.append(f"{where}the launch fails: {perf.failure}")
        # a shortfall within the verification tolerance is the NLP's rounding, not a cause
        failing = perf.failing(problem.optimisation.verify_tolerance)
        settings, figures = asdict(case.requirements), perf.figures()
        for req, r in REQUIREMENTS.items():
            if req in failing:
                lines.append(where + r.shortfall(figures, perf.limits[req], perf.margins[req],
                                                 settings))
    if len(lines) == 1:
        lines.append("every requirement holds in the simulation, but the NLP could not "
                     "confirm it; try a finer grid (optimise.intervals)")
    return lines


_DEFAULT = Optimiser()


@interrupts.stoppable
def optimise(problem: Problem | str, warm: OptimisationResult | None = None,
             optimiser: Optimiser | None = None) -> OptimisationResult:
    """Optimise a problem's design and verify it by simulation (see `Optimiser.optimise`).

    ``problem`` may be a Problem, a path to a problem file or a shipped
    problem's name; ``warm`` the result of a neighbouring problem of the same
    structure; ``optimiser`` one to reuse (its NLPs and simulators are kept).
    """
    from .arguments import instance_arg

    instance_arg(optimiser, "optimiser", Optimiser, "a catapult_opt Optimiser")
    return (optimiser or _DEFAULT).optimise(problem, warm)
