"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    trajectory, performance = simulate(problem)   # one launch, to rest
    table = sweep(problem, vary={"uav.mass": "120:190:8"})  # a warm-started grid
    fit = calibrate("paper_calibration")          # fit to launch records
"""

from .calibration import calibrate
from .calibration_result import CalibrationResult
from .errors import DataError, ProblemError
from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, simulate
from .problem import Problem, load_problem
from .sweep_table import SweepResult
from .sweeps import sweep

__all__ = ["CalibrationResult", "DataError", "OptimisationResult", "Optimiser", "Performance",
           "Problem", "ProblemError", "SweepResult", "calibrate", "load_problem", "optimise",
           "simulate", "sweep"]
