"""What to change when no design meets the requirements: the smallest change of each knob.

For each knob a designer can turn, the problem is solved again with that knob
free (over a wide range) and its change minimised, every other requirement
and design variable as before; the answer is verified by simulation like any
optimum, rounded in the direction that helps, and applied to the original
problem once more to confirm that it then has a verified optimum.

- a design variable or an input that becomes one (the cord count and its
  limit, the cords' free length and start stretch, the release point and
  its bounds, the UAV's mass, the brake force and its limit): objective
  ``minimise change``, ((x - anchor) / scale)^2, the anchor being the value
  given or the bound widened;
- the acceleration limit: the lowest peak acceleration that meets every other
  requirement (objective ``minimise peak_acceleration``, the limit lifted);
- the stall speed (or, when it follows from C_L,max, the wing area): the
  fastest release that meets every other requirement (``maximise
  release_speed``, the speed requirement lifted).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

from .errors import ProblemError
from .optimiser import OptimisationResult, Optimiser
from .problem import Problem, from_dict
from .scenarios import NOMINAL
from .scenarios import problems as scenario_problems
from .vocabulary import CHANGE, DESIGN_VARIABLES, OBJECTIVES

#: how far a knob may go, relative to its value: (lowest, highest) factors
WIDE = (1e-3, 10.0)
LIFTED_ACCELERATION = 1000.0   # g: no acceleration limit
NO_SPEED = 1e-3                # m/s of stall speed: no release-speed requirement


@dataclass(frozen=True)
class Repair:
    """The smallest change of one knob that makes the problem feasible.

    Attributes
    ----------
    knob : str
        What is turned, ``cords.count (limit)``, ``requirements.max_acceleration``.
    unit : str
        Its unit.
    current : float
        Its value now.
    needed : float or None
        The value that makes the problem feasible (None: this knob cannot help).
    relative : float
        |needed - current| / |current| (inf when it cannot help).
    verified : bool
        The problem with the change applied has a verified optimum.
    changes : dict
        Problem-file keys to set (dotted; bounds as ``optimise.variables.<path>.max``).
    text : str
        The advice in words.
    """

    knob: str
    unit: str
    current: float
    needed: float | None
    relative: float
    verified: bool
    changes: dict
    text: str

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def apply(problem: Problem, changes: dict) -> Problem:
    """The problem with ``changes`` set; ``optimise.variables.<path>.min|max`` sets a bound."""
    doc = copy.deepcopy(problem.document)
    for key, value in changes.items():
        if key.startswith("optimise.variables."):
            path, side = key[len("optimise.variables."):].rsplit(".", 1)
            doc["optimise"]["variables"][path] = dict(doc["optimise"]["variables"][path],
                                                      **{side: value})
        else:
            section, name = key.split(".")
            doc[section][name] = value
    return from_dict(doc, problem.source)


def _rounded(value: float, up: bool, integer: bool) -> float:
    """Round to 4 significant figures (integers to whole numbers) in the helpful direction."""
    if integer:
        return float(math.ceil(value - 1e-9) if up else math.floor(value + 1e-9))
    if value == 0:
        return 0.0
    quantum = 10.0 ** (math.floor(math.log10(abs(value))) - 3)
    return (math.ceil if up else math.floor)(value / quantum - 1e-9 * (1 if up else -1)) \
        * quantum


class Repairer:
    """Works out every knob's smallest helpful change for an infeasible problem."""

    def __init__(self, problem: Problem, optimiser: Optimiser | None = None):
        if problem.optimisation is None:
            raise ProblemError(problem.source, ["optimise: missing section; repair advice "
                                                "needs an optimisation problem"])
        self.problem = problem
        self.optimiser = optimiser or Optimiser()

    def _solve(self, problem: Problem) -> OptimisationResult | None:
        try:
            return self.optimiser.optimise(problem)
        except ProblemError:
            return None

    def _confirm(self, changes: dict) -> bool:
        """The original problem, the change applied, has a verified optimum."""
        try:
            return bool(self._solve(apply(self.problem, changes)).feasible)
        except (ProblemError, AttributeError):
            return False

    def _variant(self, variables: dict, objective=None, anchor=None, **values) -> Problem | None:
        """The problem with other design variables, objective, anchor and key values."""
        doc = copy.deepcopy(self.problem.document)
        doc["optimise"]["variables"] = {p: {"min": lo, "max": hi}
                                        for p, (lo, hi) in variables.items()}
        for key, value in values.items():
            section, name = key.replace("__", ".").split(".")
            doc[section][name] = value
        try:
            problem = from_dict(doc, self.problem.source)
        except ProblemError:
            return None
        o = dataclasses.replace(problem.optimisation,
                                objective=objective or problem.optimisation.objective,
                                anchor=anchor)
        return dataclasses.replace(problem, optimisation=o)

    # -- knobs -----------------------------------------------------------------------
    def knobs(self) -> list[tuple[str, str]]:
        """(path, side) of each design-variable knob: side None for a fixed value."""
        out = []
        variables = self.problem.optimisation.variables
        for path in ("cords.count", "cords.free_length", "cords.stretch",
                     "catapult.release_position", "uav.mass", "catapult.brake_force"):
            out += [(path, "max"), (path, "min")] if path in variables else [(path, None)]
        return out

    def _range(self, path: str) -> tuple[float, float]:
        """The widest values a knob may take, in the key's unit."""
        group, key = path.split(".")
        value = self.problem.document[group][key]
        if path == "cords.count":
            return 1.0, 200.0
        if path == "cords.stretch":
            return 0.01 + self.problem.document["cords"]["pre_stretch"], \
                self.problem.document["cords"]["max_stretch"]
        if path == "catapult.release_position":  # past (1), and not far past the bounds given
            bounds = self.problem.optimisation.variables.get(path, (value, value))
            return 2 * min(bounds[0], value) - 0.5, -0.01
        if path == "catapult.brake_force":
            return 0.0, max(10 * value, 20000.0)
        return value * WIDE[0], value * WIDE[1]

    def design_knob(self, path: str, side: str | None) -> Repair:
        variable = DESIGN_VARIABLES[path]
        variables = dict(self.problem.optimisation.variables)
        group, key = path.split(".")
        lo, hi = self._range(path)
        if side is None:
            current = self.problem.document[group][key]
            knob = path
        else:
            current = variables[path][1 if side == "max" else 0]
            knob = f"{path} ({'limit' if path == 'cords.count' and side == 'max' else side})"
            lo, hi = (current, hi) if side == "max" else (lo, current)
        variables[path] = (lo, hi)
        # the first guess is the anchor itself: the value given, or the bound widened
        problem = self._variant(variables, CHANGE, (variable.parameter, variable.to_si(current)),
                                **{path.replace(".", "__"): current})
        result = self._solve(problem) if problem is not None else None
        if result is None or not result.feasible:
            return self._cannot(knob, variable.unit, current, result)
        found = result.design[variable.parameter]
        up = found > current
        needed = _rounded(found, up, variable.integer)
        changes = {f"optimise.variables.{path}.{side}": needed} if side else {path: needed}
        return self._repair(knob, variable.unit, current, needed, changes)

    def acceleration_knob(self, with_count: bool = False) -> Repair:
        """The acceleration limit needed; ``with_count``: the cord count free as well."""
        current = self.problem.requirements.max_acceleration
        variables = dict(self.problem.optimisation.variables)
        knob = "requirements.max_acceleration"
        if with_count:
            lo = variables.get("cords.count", (1, 0))[0]
            variables["cords.count"] = (lo, self._range("cords.count")[1])
            knob += " with cords.count free"
        problem = self._variant(variables, OBJECTIVES["minimise peak_acceleration"],
                                requirements__max_acceleration=LIFTED_ACCELERATION)
        result = self._solve(problem) if problem is not None else None
        if result is None or not result.feasible:
            return self._cannot(knob, "g", current, result)
        # a robust design: the limit must hold in its hardest scenario
        peak = max(perf.peak_acceleration_g for _, perf in self._launches(result))
        needed = _rounded(peak, True, False)
        changes = {"requirements.max_acceleration": needed}
        if with_count:
            count = result.design["cord_count"]
            changes["optimise.variables.cords.count.max" if "cords.count" in
                    self.problem.optimisation.variables else "cords.count"] = count
            knob += f" ({count} cords)"
        return self._repair(knob, "g", current, needed, changes)

    def stall_knob(self) -> Repair:
        uav = self.problem.launcher.uav
        lifted = {"uav__stall_speed": NO_SPEED} if uav.stall_speed is not None else {
            "uav__stall_speed": NO_SPEED, "uav__max_lift_coefficient": None}
        problem = self._variant(dict(self.problem.optimisation.variables),
                                OBJECTIVES["maximise release_speed"], **lifted)
        result = self._solve(problem) if problem is not None else None
        feasible = result is not None and result.feasible
        # the stall speed every scenario's release (airspeed, its own wind and margin) allows
        stall = min((perf.release_speed + case.launcher.environment.headwind)
                    / case.requirements.stall_margin
                    for case, perf in self._launches(result)) if feasible else None
        if uav.stall_speed is not None:
            if not feasible:
                return self._cannot("uav.stall_speed", "m/s", uav.stall_speed)
            needed = _rounded(stall, False, False)
            return self._repair("uav.stall_speed", "m/s", uav.stall_speed, needed,
                                {"uav.stall_speed": needed})
        area = uav.reference_area
        if not feasible:
            return self._cannot("uav.reference_area", "m^2", area)
        # v_stall = sqrt(2 m g / (rho A C_L,max)): the wing area for that stall speed
        env, mass = self.problem.launcher.environment, result.design["uav_mass"]
        needed = _rounded(2 * mass * env.gravity / (env.air_density * stall**2
                                                    * uav.max_lift_coefficient), True, False)
        return self._repair("uav.reference_area", "m^2", area, needed,
                            {"uav.reference_area": needed})

    def _launches(self, result: OptimisationResult) -> list[tuple[Problem, object]]:
        """(scenario's problem, its re-simulated performance) of every scenario of the
        problem, the nominal one first; the nominal alone without scenarios."""
        checks = result.verified.scenarios or {NOMINAL: result.verified}
        return [(case, checks[name].performance)
                for name, case in scenario_problems(self.problem)]

    # -- results ---------------------------------------------------------------------
    def _cannot(self, knob: str, unit: str, current: float,
                result: OptimisationResult | None = None) -> Repair:
        if result is not None and result.search is not None and not result.search.converged:
            why = "not found: the solver did not converge; try it by hand"
        else:
            why = "cannot help on its own (no value in its range meets every requirement)"
        return Repair(knob, unit, current, None, math.inf, False, {}, f"{knob}: {why}")

    def _repair(self, knob: str, unit: str, current: float, needed: float,
                changes: dict) -> Repair:
        relative = abs(needed - current) / abs(current) if current else math.inf
        verified = self._confirm(changes)
        change = f"{needed - current:+.4g}" if current else ""
        text = (f"{knob}: {current:g} -> {needed:g} {'' if unit == '-' else unit}".rstrip()
                + f" ({change}, {relative:.1%})"
                + ("" if verified else "; not confirmed: the problem with this change "
                   "still has no verified optimum"))
        return Repair(knob, unit, current, needed, relative, verified, changes, text)

    def repairs(self, progress: bool | None = None) -> list[Repair]:
        """Every knob's repair, the smallest relative change first; those that cannot help last."""
        from .progress import Progress

        knobs = self.knobs()
        bar = Progress(len(knobs) + 2, label="repair advice", unit="knobs", enabled=progress)
        out = []
        for path, side in knobs:
            out.append(self.design_knob(path, side))
            bar.update(len(out))
        out += [self.acceleration_knob(), self.stall_knob()]
        bar.close()
        count = [r for r in out if r.knob == "cords.count (limit)" or r.knob == "cords.count"]
        if out[-2].needed is None and count and count[0].needed is None:
            # neither alone: the count limit may be what holds the acceleration back
            out.append(self.acceleration_knob(with_count=True))
        return sorted(out, key=lambda r: (r.needed is None, not r.verified, r.relative))


def repairs(problem: Problem, optimiser: Optimiser | None = None,
            progress: bool | None = None) -> list[Repair]:
    """What to change to make an infeasible problem feasible (see `Repairer`)."""
    return Repairer(problem, optimiser).repairs(progress)


