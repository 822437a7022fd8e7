"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    trajectory, performance = simulate(problem)   # one launch, to rest
"""

from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, simulate
from .problem import Problem, ProblemError, load_problem

__all__ = ["OptimisationResult", "Optimiser", "Performance", "Problem", "ProblemError",
           "load_problem", "optimise", "simulate"]
