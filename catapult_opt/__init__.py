"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    trajectory, performance = simulate(problem)   # one launch, to rest
    table = sweep(problem, vary={"uav.mass": "120:190:8"})  # a warm-started grid
    check = reliability("paper_reliability", samples=1000, seed=0)  # Monte Carlo
"""

from .errors import ProblemError
from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, simulate
from .problem import Problem, load_problem
from .reliability import ReliabilityResult, reliability
from .sweep_table import SweepResult
from .sweeps import sweep

__all__ = ["OptimisationResult", "Optimiser", "Performance", "Problem", "ProblemError",
           "ReliabilityResult", "SweepResult", "load_problem", "optimise", "reliability",
           "simulate", "sweep"]
