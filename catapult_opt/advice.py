"""What an optimum is worth: which limits bind, and the sensitivity to every input.

Sensitivities come from the envelope theorem: at a local optimum of the NLP,
with the active set held, the derivative of the optimal objective with
respect to a parameter p is the partial derivative of the Lagrangian,
dV/dp = df/dp + lam_g' dg/dp.  That needs one gradient of the Lagrangian at
the solution (`LaunchNLP.lagrangian_gradient`), not a re-solve or a KKT
factorisation per input, and it gives exactly the derivative of the
objective, which is what a designer asks for (CasADi's parametric
sensitivities would give the derivative of every variable, at the cost of a
KKT solve).  An input of the problem file reaches the NLP through its
parameter vector; the change of that vector per unit of the input is taken
by a central difference of the parameter vectors themselves (exact for the
inputs that enter linearly).  A bound of a design variable enters through
its multiplier, dV/d(bound) = -lam_x.

At an integer cord count the sensitivity is that of the continuous optimum at
that count.  Each binding limit's predicted gain is checked by re-solving the
NLP, warm, with the limit moved.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .errors import ProblemError
from .optimiser import DesignSpace, OptimisationResult, nlp_parameters
from .scenarios import OVERRIDABLE
from .schema import Number, walk
from .transcription import NlpParameters, Solution, suffix
from .vocabulary import DESIGN_VARIABLES, REQUIREMENTS

#: elasticities below this are an inactive limit's residual interior-point multiplier
#: (IPOPT leaves about mu / slack on every inequality), reported as no effect
QUIET = 1e-6


@dataclass(frozen=True)
class Sensitivity:
    """The optimum's sensitivity to one input.

    Attributes
    ----------
    path : str
        The problem-file key.
    unit : str
        Its unit.
    value : float
        Its value in the problem.
    derivative : float
        d(objective)/d(input), objective unit per input unit.
    elasticity : float
        % change of the objective per % change of the input (NaN at 0).
    switch : str or None
        Where a small change of the input would change the best cord count.
    """

    path: str
    unit: str
    value: float
    derivative: float
    elasticity: float
    switch: str | None = None

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class BindingLimit:
    """A requirement or design bound the optimum sits on, and what relaxing it is worth.

    Attributes
    ----------
    name : str
        ``requirements.max_acceleration`` or ``catapult.brake_force (max)``.
    scenario : str
        Where it binds (``nominal`` without scenarios).
    step, unit : float, str
        The relaxation quoted, in the limit's own unit.
    predicted : float
        Objective change for that relaxation, from the multiplier.
    reoptimised : float
        The same from re-solving the NLP with the limit moved.
    text : str
        The advice in words.
    """

    name: str
    scenario: str
    step: float
    unit: str
    predicted: float
    reoptimised: float
    text: str

    def to_dict(self) -> dict:
        return asdict(self)


def nice_step(value: float, unit: str) -> float:
    """A round step of about a tenth of ``value``: 1 g for 10 g, 100 N for 4000 N."""
    if unit == "-" and value >= 1 and float(value).is_integer():
        return 1.0
    size = abs(value) or 1.0
    return 10.0 ** math.floor(math.log10(0.1 * size) + 1e-9)


def input_paths(problem) -> dict[str, Number]:
    """Every numeric input of the problem an optimum depends on: set, and not a design variable."""
    free = set(problem.optimisation.variables)
    out = {}
    for path, spec in walk():
        section, _, key = path.partition(".")
        if section not in OVERRIDABLE or not isinstance(spec, Number) or path in free:
            continue
        if problem.document[section].get(key) is not None:
            out[path] = spec
    return out


class Advisor:
    """Sensitivities and binding limits of one verified optimum."""

    def __init__(self, result: OptimisationResult):
        if result.solution is None or result.search is None:
            raise ValueError("result: expected an optimisation result with its solution")
        self.result = result
        self.problem = result.problem
        self.solution = result.solution
        self.nlp = self.solution.nlp
        self.space = DesignSpace.of(self.problem)
        self.scale = result.search.objective_scale
        self.objective = self.problem.optimisation.objective

    # -- the parameter vector of a changed problem ------------------------------
    def _vector(self, problem) -> np.ndarray:
        """The NLP's parameter vector of ``problem``, the solve's own tightenings kept."""
        fresh = nlp_parameters(self.nlp, problem, self.space, self.scale)
        kept = {n: self.solution.parameters[n] for n in fresh.names if n.startswith("tighten.")}
        return fresh.replace(kept).pack()

    def parameter_change(self, path: str) -> np.ndarray | None:
        """d(parameter vector)/d(input), per unit of the input (None: no effect)."""
        value = self.problem.document[path.split(".")[0]][path.split(".")[1]]
        spec = input_paths(self.problem)[path]
        h = 1.0 if spec.integer else 1e-4 * max(abs(value), 1e-2)
        sides = []
        for sign in (1, -1):
            try:
                sides.append((sign, self._vector(self.problem.with_values(
                    {path: value + sign * h}))))
            except ProblemError:
                continue
        if not sides:
            return None
        if len(sides) == 2:
            change = (sides[0][1] - sides[1][1]) / (2 * h)
        else:
            change = sides[0][0] * (sides[0][1] - self._vector(self.problem)) / h
        return change if np.any(change) else None

    # -- derivatives of the objective -------------------------------------------
    def _value_gradient(self, sol: Solution) -> NlpParameters:
        """d(objective, in its unit)/d(each NLP parameter) at a solution."""
        dv = self.nlp.lagrangian_gradient(sol)
        return NlpParameters(dv.names, self.objective.sense * self.scale * dv.pack())

    def derivative(self, path: str, sol: Solution | None = None) -> float | None:
        """d(objective)/d(input) at the optimum (or at another count's ``sol``)."""
        change = self.parameter_change(path)
        if change is None:
            return None
        return float(self._value_gradient(sol or self.solution).pack() @ change)

    def sensitivities(self) -> list[Sensitivity]:
        """Every input's sensitivity, largest elasticity first."""
        value = self.result.objective
        others = self._other_counts()
        out = []
        for path, spec in input_paths(self.problem).items():
            change = self.parameter_change(path)
            if change is None:
                continue
            x = self.problem.document[path.split(".")[0]][path.split(".")[1]]
            d = float(self._value_gradient(self.solution).pack() @ change)
            elasticity = d * x / value if value and x else float("nan")
            if abs(elasticity) < QUIET:  # an inactive limit's interior-point multiplier
                d, elasticity = 0.0, 0.0
            out.append(Sensitivity(path, spec.unit, float(x), d, elasticity,
                                   self._switch(path, spec.unit, x, d, change, others)))
        return sorted(out, key=lambda s: -abs(s.elasticity) if s.elasticity == s.elasticity
                      else 0.0)

    def _other_counts(self) -> list:
        """(count, objective, solution) of every other feasible count."""
        best = self.result.design["cord_count"]
        return [(r.count, self.problem.optimisation.value(r.solution.figures), r.solution)
                for r in self.result.search.counts if r.feasible and r.count != best]

    def _switch(self, path, unit, x, d, change, others) -> str | None:
        """The smallest change of the input after which another count is better (linear)."""
        best, value = self.result.design["cord_count"], self.result.objective
        candidates = []
        for count, other, sol in others:
            d_other = float(self._value_gradient(sol).pack() @ change)
            if d != d_other:
                dx = (other - value) / (d - d_other)
                candidates.append((abs(dx), dx, count, "the best"))
        frontier = self.result.search.frontier.get(1)
        if frontier is not None and frontier.success and best - 1 >= self.space.lower.get(
                "cord_count", best):
            j = self.space.free.index("cord_count") if "cord_count" in self.space.free else None
            if j is not None:
                n_min = self.nlp.block(frontier.w, "design")[j] * self.space.scale[j]
                grad = self.nlp.lagrangian_gradient(frontier).pack() * self.space.scale[j]
                rate = float(grad @ change)
                if math.ceil(n_min - 1e-6) == best and rate:
                    dx = (best - 1 - n_min) / rate
                    candidates.append((abs(dx), dx, best - 1, "able to launch"))
        if not candidates:
            return None
        size, dx, count, what = min(candidates)
        if size > 0.5 * max(abs(x), 1e-9):
            return None
        return (f"{count} cords become {what} at {path} {'+' if dx > 0 else '-'}{abs(dx):.3g} "
                f"{unit} (linear estimate)")

    # -- binding limits ----------------------------------------------------------
    def reoptimised(self, parameters: NlpParameters | None = None, bounds=None) -> float:
        """The objective after re-solving the optimum's NLP, warm, with changes."""
        sol = self.solution
        count = self.result.design["cord_count"] if "cord_count" in self.space.free else None
        fixed = self.space.fixing("cord_count", count) if count is not None else (
            self.space.lower, self.space.upper)
        bounds = bounds or self.nlp.bounds(*fixed, self.space.scale)
        again = self.nlp.solve(parameters or sol.parameters, bounds, sol.start[0],
                               (sol.start[1], sol.start[2]))
        return self.problem.optimisation.value(again.figures) if again.success else float("nan")

    def binding_limits(self) -> list[BindingLimit]:
        """Every requirement and design bound that binds, with its worth, re-optimised.

        A requirement binds where the re-simulation puts it within the
        verification tolerance of its limit (`Verification.binding`).
        """
        out = []
        grad = self._value_gradient(self.solution)
        check, o = self.result.verified, self.objective
        index = {name: k for k, name in enumerate(check.scenarios or {"nominal": check})}
        for name, req, _ in check.binding(self.problem.optimisation.verify_tolerance):
            r = REQUIREMENTS[req]
            if req not in self.nlp.structure.requirements:
                continue
            key = f"tighten.{req}{suffix(index[name])}"
            rate = -grad[key]   # relaxing the limit moves it outward: tighten decreases
            limit = (check.scenarios[name] if check.scenarios else check).performance.limits[req]
            step = nice_step(limit, r.unit)
            moved = self.solution.parameters.replace({key: self.solution.parameters[key] - step})
            again = self.reoptimised(moved) - self.result.objective
            where = "" if name == "nominal" else f" in {name!r}"
            out.append(BindingLimit(
                f"requirements.{r.setting}", name, step, r.unit, rate * step, again,
                f"{r.label} binds{where}: {step:g} {r.unit} "
                f"{'less required' if r.at_least else 'more allowed'} would change the "
                f"{o.quantity} by {rate * step:+.4g} {o.unit} (re-optimised {again:+.4g})"))
        return out + self._bounds()

    def _bounds(self) -> list[BindingLimit]:
        """Design-variable bounds the optimum sits on: dV/d(bound) = -lam_x."""
        out = []
        design = self.nlp._blocks["design"]
        lam = self.solution.lam_x[design]
        z = self.nlp.block(self.solution.w, "design")
        for j, name in enumerate(self.space.free):
            variable = next(v for v in DESIGN_VARIABLES.values() if v.parameter == name)
            if name == "cord_count" or abs(lam[j]) < 1e-9:
                continue
            side = "max" if lam[j] > 0 else "min"
            bound_si = (self.space.upper if side == "max" else self.space.lower)[name]
            if abs(z[j] * self.space.scale[j] - bound_si) > 1e-6 * max(abs(bound_si), 1.0):
                continue
            # d objective / d bound in SI, then per unit of the file's unit
            per_si = -lam[j] / self.space.scale[j] * self.objective.sense * self.scale
            per_unit = per_si * (variable.to_si(1.0) - variable.to_si(0.0))
            bound = variable.from_si(bound_si)
            step = nice_step(bound, variable.unit)
            outward = step if side == "max" else -step
            lower, upper = dict(self.space.lower), dict(self.space.upper)
            (upper if side == "max" else lower)[name] = variable.to_si(bound + outward)
            count = self.result.design["cord_count"] if "cord_count" in self.space.free \
                else None
            if count is not None:
                lower["cord_count"] = upper["cord_count"] = count
            again = self.reoptimised(bounds=self.nlp.bounds(lower, upper, self.space.scale))
            again -= self.result.objective
            predicted = per_unit * outward
            o = self.objective
            out.append(BindingLimit(
                f"{variable.path} ({side})", "nominal", step, variable.unit, predicted, again,
                f"{variable.label} at its {side}: {step:g} {variable.unit} "
                f"{'more' if side == 'max' else 'less'} would change the {o.quantity} by "
                f"{predicted:+.4g} {o.unit} (re-optimised {again:+.4g})"))
        return out
