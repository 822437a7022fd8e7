"""The paper's model beside the full one, and what each correction contributes.

`compare` takes a problem of fidelity ``full`` and evaluates it through the
same simulation and optimisation code under

- ``paper``: the paper's model, with the inputs it has no use for removed
  (the air density is the one given, sea level if none: the ISA density at
  the altitude is the atmosphere correction's contribution);
- ``full``: every correction the problem switches on;
- each correction alone (on top of the paper's model) and each correction
  left out (of the full model), so that interactions show.

For every variant it reports the release speed, peak acceleration, rail
length and efficiency of the launch as given, and the heaviest UAV it
launches at the required speed: an optimisation ``maximise uav.mass``
(verified by re-simulation) under the problem's requirements, and again with
the acceleration limit lifted, which separates what the energy allows from
what the acceleration limit allows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .dynamics import CORRECTIONS, corrections_of
from .errors import ProblemError
from .optimiser import Optimiser
from .performance import Performance, simulate
from .problem import FULL_ONLY, Problem
from .progress import Progress
from .vocabulary import required_release_speed

#: the acceleration limit, in g, that stands for "no limit" in the mass search
NO_ACCELERATION_LIMIT = 1000.0


@dataclass
class LaunchMass:
    """The heaviest UAV a variant launches at the required speed.

    Attributes
    ----------
    mass : float or None
        kg, None when no design meets the requirements.
    verified : bool
        The optimum was confirmed by re-simulation.
    peak_acceleration_g : float
        Peak acceleration of the (best) design, from the re-simulation, g.
    note : str
        The diagnosis when there is no verified optimum.
    """

    mass: float | None
    verified: bool
    peak_acceleration_g: float
    note: str = ""


@dataclass
class Variant:
    """One fidelity's figures."""

    label: str
    fidelity: str
    performance: Performance
    launch_mass: LaunchMass
    free_launch_mass: LaunchMass

    def row(self) -> dict:
        perf = self.performance
        return {"fidelity": self.fidelity, "release_speed": perf.release_speed,
                "release_time": perf.release_time,
                "peak_acceleration_g": perf.peak_acceleration_g,
                "rail_length": perf.rail_length, "rest_time": perf.rest_time,
                "efficiency": perf.energy.efficiency if perf.energy else float("nan"),
                "energy_residual_relative": (perf.energy.residual / perf.energy.supplied
                                             if perf.energy else float("nan")),
                "launch_mass": self.launch_mass.__dict__,
                "launch_mass_no_acceleration_limit": self.free_launch_mass.__dict__}


@dataclass
class Comparison:
    """The paper and full variants, and the corrections one at a time."""

    problem: Problem
    required_speed: float
    paper: Variant
    full: Variant
    alone: dict = field(default_factory=dict)
    left_out: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"problem": self.problem.name, "required_speed": self.required_speed,
                "paper": self.paper.row(), "full": self.full.row(),
                "alone": {k: v.row() for k, v in self.alone.items()},
                "left_out": {k: v.row() for k, v in self.left_out.items()}}


def paper_problem(problem: Problem) -> Problem:
    """The problem under fidelity paper: full-only inputs removed.

    Its air density is the one given (sea level if none), as in every variant
    without the atmosphere correction, so that "atmosphere alone" carries the
    whole effect of the altitude and no other row does.
    """
    changes: dict = {"fidelity": "paper"}
    changes.update({f"corrections.{c}": None for c in CORRECTIONS})
    changes.update({path: None for path in FULL_ONLY})
    return problem.with_values(changes)


def with_corrections(problem: Problem, on) -> Problem:
    """The problem under fidelity full with exactly the corrections ``on``."""
    return problem.with_values({"fidelity": "full", **{f"corrections.{c}": c in on
                                                       for c in CORRECTIONS}})


def compare(problem: Problem | str, optimiser: Optimiser | None = None,
            breakdown: bool = True) -> Comparison:
    """Evaluate the paper and full variants of a full-fidelity problem.

    ``problem`` may be a Problem, a path or a shipped name (``paper_vs_full``);
    ``breakdown`` adds each correction alone and left out.
    """
    from .arguments import flag_arg, instance_arg, problem_arg

    problem = problem_arg(problem)
    instance_arg(optimiser, "optimiser", Optimiser, "a catapult_opt Optimiser")
    breakdown = flag_arg(breakdown, "breakdown")
    if problem.fidelity == "paper":
        raise ProblemError(problem.source, ["fidelity = 'paper': the comparison needs a "
                                            "problem of fidelity full"])
    if problem.optimisation is None or "uav.mass" not in problem.optimisation.variables:
        raise ProblemError(problem.source, ["optimise: the comparison's launch-mass search "
                                            "needs optimise.variables.uav.mass {min, max}"])
    optimiser = optimiser or Optimiser()
    on = corrections_of(problem.fidelity)
    base = paper_problem(problem)
    speed = required_release_speed(problem.requirements.stall_margin,
                                   problem.launcher.stall_speed(),
                                   problem.launcher.environment.headwind)

    chosen = [c for c in CORRECTIONS if c in on] if breakdown else []
    progress = Progress(2 + 2 * len(chosen), label="compare", unit="variants")
    finished = 0

    def variant(label: str, p: Problem) -> Variant:
        nonlocal finished
        _, perf = simulate(p, optimiser.simulator(p))
        v = Variant(label, p.fidelity, perf, _launch_mass(p, optimiser),
                    _launch_mass(p.with_values({"requirements.max_acceleration":
                                                NO_ACCELERATION_LIMIT}), optimiser))
        finished += 1
        progress.update(finished)
        return v

    try:
        result = Comparison(problem, speed, variant("paper", base), variant("full", problem))
        for c in chosen:
            result.alone[c] = variant(c, with_corrections(problem, {c}))
            result.left_out[c] = variant(c, with_corrections(problem, on - {c}))
    finally:
        progress.close()
    return result


def _launch_mass(problem: Problem, optimiser: Optimiser) -> LaunchMass:
    """maximise uav.mass, alone, from the problem's optimise.variables.uav.mass bounds."""
    lo, hi = problem.optimisation.variables["uav.mass"]
    p = problem.with_values({"optimise.objective": "maximise uav.mass",
                             "optimise.variables": {"uav.mass": {"min": lo, "max": hi}}})
    r = optimiser.optimise(p)
    peak = r.verified.performance.peak_acceleration_g if r.verified else float("nan")
    if r.feasible:
        return LaunchMass(r.design["uav_mass"], True, peak)
    return LaunchMass(None, False, peak, "; ".join(r.diagnosis[1:]))


def _cell(value, spec: str) -> str:
    return "n/a" if value is None or value != value else format(value, spec)


def _kg(m: LaunchMass) -> str:
    return f"{m.mass:.1f}" if m.mass is not None else "none"


def _mass(m: LaunchMass) -> str:
    return f"{m.mass:.1f} kg" if m.mass is not None else "none"


def comparison_report(c: Comparison) -> str:
    """The text report of `catapult-opt compare`."""
    rows = [("release speed (m/s)", "release_speed", ".3f"),
            ("release time (s)", "release_time", ".4f"),
            ("peak acceleration (g)", "peak_acceleration_g", ".2f"),
            ("rail length (m)", "rail_length", ".3f"),
            ("rest time (s)", "rest_time", ".3f"),
            ("efficiency E_KF/(A_C+A_T)", "efficiency", ".4f")]
    p, f = c.paper.row(), c.full.row()
    lines = [f"{c.problem.name}: fidelity paper vs {c.full.fidelity}", "",
             "The launch as given",
             f"  {'figure':<30} {'paper':>10} {'full':>10} {'change':>10}"]
    for label, key, spec in rows:
        change = f[key] - p[key]
        lines.append(f"  {label:<30} {_cell(p[key], spec):>10} {_cell(f[key], spec):>10} "
                     f"{_cell(change, '+' + spec):>10}")
    lines += ["", f"Heaviest UAV launched at {c.required_speed:.2f} m/s "
                  "(maximise uav.mass, verified by simulation)"]
    limit = c.problem.requirements.max_acceleration
    for label, v in (("paper", c.paper), ("full", c.full)):
        m, free = v.launch_mass, v.free_launch_mass
        lines.append(f"  {label:<6} under {limit:g} g: {_mass(m):>9}"
                     f"{'' if m.verified or m.mass is None else ' (unverified)'};  "
                     f"no acceleration limit: {_mass(free):>9} "
                     f"(peak {_cell(free.peak_acceleration_g, '.2f')} g)")
        if m.mass is None and m.note:
            lines.append(f"         {m.note}")
    if c.alone:
        lines += ["", "Each correction: alone (on the paper's model) / left out (of the full "
                      "model), change against paper / full",
                  f"  {'correction':<15} {'v_F m/s':>15} {'peak g':>13} {'rail m':>13} "
                  f"{'rest s':>13} {'eta':>15} {'mass@limit kg':>15} {'mass, no limit':>15}"]
        for name in c.alone:
            a, o = c.alone[name].row(), c.left_out[name].row()
            cells = []
            for key, spec in (("release_speed", "+.3f"), ("peak_acceleration_g", "+.2f"),
                              ("rail_length", "+.3f"), ("rest_time", "+.3f"),
                              ("efficiency", "+.4f")):
                cells.append(f"{_cell(a[key] - p[key], spec)}/{_cell(o[key] - f[key], spec)}")
            for attr in ("launch_mass", "free_launch_mass"):
                ma, mo = getattr(c.alone[name], attr), getattr(c.left_out[name], attr)
                cells.append(f"{_kg(ma)}/{_kg(mo)}")
            lines.append(f"  {name:<15} {cells[0]:>15} {cells[1]:>13} {cells[2]:>13} "
                         f"{cells[3]:>13} {cells[4]:>15} {cells[5]:>15} {cells[6]:>15}")
    return "\n".join(lines)
