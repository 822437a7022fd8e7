"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    launch = simulate("paper_example")            # one launch, to rest (a SimulationResult)
    trajectory, performance = launch              # ... which unpacks as a pair
    table = sweep(problem, vary={"uav.mass": np.linspace(120, 190, 8)})  # a warm-started grid
    frame = table.to_pandas()                     # in grid order, units in frame.attrs
    comparison = compare("paper_vs_full")         # the paper's model beside the full one
    history = time_history(result)                # t, x, v, a, phase, forces, to rest
    write_report(result, "review.html")           # one self-contained HTML page
    check = reliability("paper_reliability", samples=1000, seed=0)  # Monte Carlo
    fit = calibrate("paper_calibration")          # fit to launch records

Each accepts a Problem, a path or a shipped name.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("catapult-opt")
except PackageNotFoundError:  # run from a source tree that was not installed
    __version__ = "0+unknown"

from .calibration import calibrate  # noqa: E402
from .calibration_result import CalibrationResult  # noqa: E402
from .comparison import Comparison, compare  # noqa: E402
from .errors import ClusterError, DataError, GridError, ProblemError, SweepError  # noqa: E402
from .optimiser import OptimisationResult, Optimiser, optimise  # noqa: E402
from .performance import Performance, SimulationResult, simulate  # noqa: E402
from .problem import Problem, load_problem  # noqa: E402
from .reliability import ReliabilityResult, reliability  # noqa: E402
from .sweep_table import SweepResult  # noqa: E402
from .sweeps import SweepInterrupted, sweep  # noqa: E402
from .time_history import TimeHistory, time_history  # noqa: E402

__all__ = ["CalibrationResult", "ClusterError", "Comparison", "DataError", "GridError",
           "OptimisationResult", "Optimiser", "Performance", "Problem", "ProblemError",
           "ReliabilityResult", "SimulationResult", "SweepError", "SweepInterrupted",
           "SweepResult", "TimeHistory", "__version__", "calibrate", "compare", "load_problem",
           "optimise", "reliability", "simulate", "sweep", "time_history", "write_report"]


def write_report(result, path, **context):
    """Write the HTML report of a result (`html_report.write_report`); return the path.

    ``result``: an `OptimisationResult`, a `SweepResult`, a `comparison.Comparison`, or
    a `report_sections.Launch` (problem, trajectory, performance) for one simulation.
    """
    from .html_report import write_report as write

    return write(result, path, **context)
