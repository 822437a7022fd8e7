"""catapult_opt: design optimisation of reeved UAV bungee catapults.

The public API::

    problem = load_problem("paper_min_rail")      # a path or a shipped name
    result = optimise(problem)                    # verified optimum
    launch = simulate("paper_example")            # one launch, to rest (a SimulationResult)
    trajectory, performance = launch              # ... which unpacks as a pair
    table = sweep(problem, vary={"uav.mass": np.linspace(120, 190, 8)})  # a warm-started grid
    frame = table.to_pandas()                     # in grid order, units in frame.attrs
    comparison = compare("paper_vs_full")         # the paper's model beside the full one

Each accepts a Problem, a path or a shipped name.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("catapult-opt")
except PackageNotFoundError:  # run from a source tree that was not installed
    __version__ = "0+unknown"

from .comparison import Comparison, compare  # noqa: E402
from .errors import ClusterError, GridError, ProblemError, SweepError
from .optimiser import OptimisationResult, Optimiser, optimise
from .performance import Performance, SimulationResult, simulate
from .problem import Problem, load_problem
from .sweep_table import SweepResult
from .sweeps import SweepInterrupted, sweep

__all__ = ["ClusterError", "Comparison", "GridError", "OptimisationResult", "Optimiser",
           "Performance", "Problem", "ProblemError", "SimulationResult", "SweepError",
           "SweepInterrupted", "SweepResult", "__version__", "compare", "load_problem",
           "optimise", "simulate", "sweep"]
