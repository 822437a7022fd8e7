"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    trajectory, performance = simulate(problem)   # one launch, to rest
    table = sweep(problem, vary={"uav.mass": "120:190:8"})  # a warm-started grid
    history = time_history(result)                # t, x, v, a, phase, forces, to rest
    write_report(result, "review.html")           # one self-contained HTML page
    check = reliability("paper_reliability", samples=1000, seed=0)  # Monte Carlo
    fit = calibrate("paper_calibration")          # fit to launch records
"""

from .calibration import calibrate
from .calibration_result import CalibrationResult
from .errors import DataError, ProblemError
from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, simulate
from .problem import Problem, load_problem
from .reliability import ReliabilityResult, reliability
from .sweep_table import SweepResult
from .sweeps import sweep
from .time_history import TimeHistory, time_history

__all__ = ["CalibrationResult", "DataError", "OptimisationResult", "Optimiser", "Performance",
           "Problem", "ProblemError", "ReliabilityResult", "SweepResult", "TimeHistory",
           "calibrate", "load_problem", "optimise", "reliability", "simulate", "sweep",
           "time_history", "write_report"]


def write_report(result, path, **context):
    """Write the HTML report of a result (`html_report.write_report`); return the path.

    ``result``: an `OptimisationResult`, a `SweepResult`, a `comparison.Comparison`, or
    a `report_sections.Launch` (problem, trajectory, performance) for one simulation.
    """
    from .html_report import write_report as write

    return write(result, path, **context)
