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
    trajectory : Trajectory
        The simulated launch.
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

    def to_dict(self) -> dict:
        return {"ok": self.ok, "agreement": self.agreement, "problems": self.problems,
                **self.performance.to_dict()}


def verify(problem: Problem, p: np.ndarray, nlp_figures: dict, simulator: Simulator,
           tolerance: float) -> Verification:
    """Simulate the design ``p`` and compare with the NLP's ``nlp_figures``."""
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
