"""Verification of an optimum by event-driven re-simulation.

A design is verified when the simulation, at tight tolerance and with events
located exactly, agrees with the NLP's figures to a relative tolerance and
meets every requirement (to the same tolerance), with the acceleration limit
checked on the simulation's dense output rather than on shooting nodes only.

The simulation runs through release and braking to the farthest point (3),
which fixes every requirement: later swings cannot reach further, because
after release friction and the brake only take energy out, and past position
(1) both the cords and gravity pull the trolley back (its potential grows
monotonically with the distance past (1)), so each later turning point on that
side lies nearer (1) than (3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .performance import Performance, evaluate
from .problem import Problem
from .simulation import Simulator, Trajectory
from .vocabulary import REQUIREMENTS

#: NLP figure -> Performance attribute it is checked against
COMPARED = {"rail_length": "rail_length", "release_speed": "release_speed",
            "peak_acceleration_g": "peak_acceleration_g"}


@dataclass
class Verification:
    """The outcome of re-simulating a design.

    Attributes
    ----------
    ok : bool
        The simulation agrees with the NLP and meets every requirement.
    performance : Performance
        The simulation's figures and margins.
    trajectory : Trajectory or None
        The simulated launch (None when the batch simulator's fast check
        verified it).
    agreement : dict
        Relative difference of each compared figure, NLP against simulation.
    problems : list of str
        What failed, in words.
    """

    ok: bool
    performance: Performance
    trajectory: Trajectory
    agreement: dict
    problems: list[str]
    #: robust design: every scenario's own verification by name (the nominal one's
    #: figures are the ones above); None for a single launch
    scenarios: dict | None = None

    def to_dict(self) -> dict:
        out = {"ok": self.ok, "agreement": self.agreement, "problems": self.problems,
               **self.performance.to_dict()}
        if self.scenarios:
            out["scenarios"] = {name: {"ok": v.ok, "agreement": v.agreement,
                                       "problems": v.problems, **v.performance.to_dict()}
                                for name, v in self.scenarios.items()}
        return out

    @property
    def rail_length(self) -> float:
        """The rail the design needs in simulation: the longest launch of every scenario."""
        if not self.scenarios:
            return self.performance.rail_length
        return max(v.performance.rail_length for v in self.scenarios.values())

    def binding(self, tolerance: float) -> list[tuple[str, str, float]]:
        """``(scenario, requirement, margin)`` of each requirement that binds.

        A requirement binds where its margin lies within ``tolerance`` of its
        limit; for each requirement only the scenario with the smallest margin
        (relative to the limit) counts.
        """
        cases = self.scenarios or {"nominal": self}
        out = []
        names = dict.fromkeys(n for v in cases.values() for n in v.performance.margins)
        for name in names:
            scored = [(v.performance.margins[name] / abs(v.performance.limits[name] or 1.0),
                       case, v.performance.margins[name]) for case, v in cases.items()
                      if name in v.performance.margins]
            relative, case, margin = min(scored)
            if relative <= tolerance:
                out.append((case, name, margin))
        return out


def fast_check_applies(problem: Problem) -> bool:
    """The batch simulator can verify this problem's designs.

    It computes the launch's figures and margins but no energy audit (the
    efficiency objective needs one) and no structural loads (their limits).
    """
    o = problem.optimisation
    if o is not None and o.objective.figure == "efficiency":
        return False
    return not any(getattr(problem.requirements, r.setting) is not None
                   for r in REQUIREMENTS.values() if r.optional)


def verify(problem: Problem, p: np.ndarray, nlp_figures: dict, simulator: Simulator,
           tolerance: float, fast: bool = False) -> Verification:
    """Simulate the design ``p`` and compare with the NLP's ``nlp_figures``.

    With ``fast``, the batch simulator's compiled fixed-step integration
    (verification grade, within 1e-6 of the event-driven simulator) checks the
    design first; a close call (a margin within its error of a limit) or a
    failed launch is simulated again by the event-driven simulator, which
    stays the reference.  The fast check keeps no trajectory.
    """
    trajectory = None
    if fast and fast_check_applies(problem):
        from .batch import performances

        perfs, close = performances(problem, np.asarray(p, float)[:, None])
        perf = None if close[0] else perfs[0]
    else:
        perf = None
    if perf is None:
        trajectory = simulator.run(p, until="farthest")
        perf = evaluate(trajectory, problem, p)
    problems = []
    if perf.failure:
        problems.append(f"the simulated launch fails: {perf.failure}")
    agreement = {}
    for name, attr in COMPARED.items():
        sim = getattr(perf, attr)
        agreement[name] = abs(nlp_figures[name] - sim) / max(abs(sim), 1e-9)
        if not agreement[name] <= tolerance:
            problems.append(f"{name}: NLP {nlp_figures[name]:.6g}, simulation {sim:.6g} "
                            f"(relative difference {agreement[name]:.2e} > {tolerance:g})")
    for name in perf.failing(tolerance):
        problems.append(f"requirement {name} fails in the simulation: margin "
                        f"{perf.margins[name]:.4g}")
    return Verification(not problems, perf, trajectory, agreement, problems)


def verify_scenarios(cases: list, nlp_figures: dict, simulator: Simulator,
                     tolerance: float, fast: bool = False) -> Verification:
    """Verify a design in every scenario: ``cases`` are ``(name, Problem)``, nominal first.

    ``nlp_figures`` are the NLP's (with ``scenarios``, one figures dict each).
    The result carries the nominal scenario's figures, every scenario's
    verification in ``scenarios`` and every problem found, named by scenario.
    """
    if len(cases) == 1:
        return verify(cases[0][1], nlp_figures["parameters"], nlp_figures, simulator, tolerance,
                      fast)
    each = {name: verify(problem, figures["parameters"], figures, simulator, tolerance, fast)
            for (name, problem), figures in zip(cases, nlp_figures["scenarios"])}
    nominal = each[cases[0][0]]
    problems = [f"scenario {name}: {text}" for name, v in each.items() for text in v.problems]
    return Verification(not problems, nominal.performance, nominal.trajectory,
                        nominal.agreement, problems, each)
