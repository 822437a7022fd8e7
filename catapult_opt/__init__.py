"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    trajectory, performance = simulate(problem)   # one launch, to rest
    table = sweep(problem, vary={"uav.mass": "120:190:8"})  # a warm-started grid
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("catapult-opt")
except PackageNotFoundError:  # run from a source tree that was not installed
    __version__ = "0+unknown"

from .errors import ProblemError  # noqa: E402
from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, simulate
from .problem import Problem, load_problem
from .sweep_table import SweepResult
from .sweeps import sweep

__all__ = ["OptimisationResult", "Optimiser", "Performance", "Problem", "ProblemError",
           "SweepResult", "load_problem", "optimise", "simulate", "sweep"]
