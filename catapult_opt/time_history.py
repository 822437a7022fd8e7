"""A launch's time history as a table: time, position, speed, acceleration, phase, forces.

The table runs from the safety pin to rest.  Its first header row names the
columns, its second gives their units.  Every force acts on the trolley
along the model's +x (from position (1) toward the start), as `dynamics`
computes it; ``travel``, ``speed`` and ``acceleration_g`` read along the
launch instead.

Sampling: the simulation's output grid (`simulation.step`, 2 ms by default)
is too coarse for a table whose x can be re-derived from its v: the
trapezoid rule on v misses x by 2.3e-4 m on the paper's example there.  So
each output interval is cut into equal steps, each new sample integrated
from the sample that starts its interval (`Simulator.dense`: the samples of
the simulation, events included, stay in the table unchanged), and the cut
is doubled until the trapezoid rule on the table's own v reproduces its x
to `TRAPEZOID_TOLERANCE` at every sample.  The error reached is measured on
the numbers as written, and kept in `TimeHistory.trapezoid_error`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .arguments import problem_arg
from .dynamics import FORCES, parameter_values
from .files import write_atomic
from .performance import simulator_for
from .simulation import Simulator, Trajectory

#: m; largest error allowed of x re-integrated from v by the trapezoid rule
TRAPEZOID_TOLERANCE = 1e-6
#: most parts an output interval is cut into
MAX_SUBSTEPS = 256

#: column -> (unit, meaning)
COLUMNS = {
    "t": ("s", "time since the safety pin was pulled"),
    "phase": ("-", "power stroke, inertial run, braking or oscillation"),
    "uav_aboard": ("-", "1 while the UAV is on the trolley, else 0"),
    "x": ("m", "position from position (1), + toward the start (the model's axis)"),
    "travel": ("m", "trolley travel from the start position (0), along the launch"),
    "v": ("m/s", "velocity along +x"),
    "speed": ("m/s", "velocity along the launch, -v"),
    "a": ("m/s^2", "acceleration along +x"),
    "acceleration_g": ("g", "acceleration along the launch, -a/g"),
    **{f"force.{name}": ("N", f"{name.replace('_', ' ')} force on the trolley along +x")
       for name in FORCES},
    "force.machine_inertia": ("N", "-M'(x) v^2/2: the slider, pulleys, rope and cords "
                                   "handing back their kinetic energy (fidelity full)"),
    "effective_mass": ("kg", "M(x): the mass the forces move, a = (sum of forces) / M"),
}
_EXACT = ("t", "x", "v", "a")  # written with repr: they read back exactly; the rest to 12 digits


@dataclass
class TimeHistory:
    """The table of one launch.

    Attributes
    ----------
    data : dict
        Column name -> numpy array (``phase``: list of str), in `COLUMNS` order.
    substeps : int
        Parts each simulation output interval was cut into.
    trapezoid_error : float
        m; the largest difference between x and x re-integrated from v by the
        trapezoid rule, over every sample.
    """

    data: dict
    substeps: int
    trapezoid_error: float

    @property
    def columns(self) -> list[str]:
        return list(COLUMNS)

    @staticmethod
    def unit(column: str) -> str:
        return COLUMNS[column][0]

    def __len__(self) -> int:
        return len(self.data["t"])

    def to_csv(self) -> str:
        """The table as CSV text: names, then units, then one row per sample."""
        cells = []
        for name in self.columns:
            values = self.data[name]
            if name == "phase":
                cells.append(values)
            elif name == "uav_aboard":
                cells.append([str(int(v)) for v in values])
            elif name in _EXACT:
                cells.append([repr(float(v)) for v in values])
            else:
                cells.append([format(float(v) + 0.0, ".12g") for v in values])  # no -0
        lines = [",".join(self.columns), ",".join(self.unit(c) for c in self.columns)]
        lines += [",".join(row) for row in zip(*cells)]
        return "\n".join(lines) + "\n"

    def write_csv(self, path) -> None:
        write_atomic(path, self.to_csv())


def trapezoid_error(t: np.ndarray, x: np.ndarray, v: np.ndarray) -> float:
    """m; the largest |x - (x0 + cumulative trapezoid of v)| over the samples."""
    again = x[0] + np.concatenate([[0.0], np.cumsum(np.diff(t) * (v[1:] + v[:-1]) / 2)])
    return float(np.max(np.abs(again - x)))


def table_of(tr: Trajectory, simulator: Simulator, p: np.ndarray) -> dict:
    """The columns of `COLUMNS` for every sample of a simulated launch."""
    n = len(tr.t)
    terms = np.empty((len(FORCES) + 2, n))
    y = np.vstack([tr.x, tr.v])
    for mode in set(tr.modes):
        rows = np.array([m == mode for m in tr.modes])
        terms[:, rows] = np.asarray(simulator.dynamics.force_terms(mode).map(int(rows.sum()))(
            y[:, rows], p))
    data = {"t": tr.t, "phase": list(tr.phase), "uav_aboard": tr.aboard.astype(int),
            "x": tr.x, "travel": tr.start_position - tr.x, "v": tr.v, "speed": -tr.v,
            "a": tr.a, "acceleration_g": -tr.a / tr.gravity}
    data.update({f"force.{name}": terms[i] for i, name in enumerate(FORCES)})
    data["effective_mass"], data["force.machine_inertia"] = terms[-2], terms[-1]
    return {name: data[name] for name in COLUMNS}


def time_history(source, tolerance: float = TRAPEZOID_TOLERANCE) -> TimeHistory:
    """The time history of a launch, from the safety pin to rest.

    Parameters
    ----------
    source : Problem, a path or a shipped name, or OptimisationResult
        A problem (its launcher as it stands) or an optimisation's result
        (its design; the problem's launcher if no design was found).
    tolerance : float
        m; the trapezoid rule on v must reproduce x to this at every sample.
    """
    from .optimiser import OptimisationResult  # the optimiser is heavy; most callers simulate

    if isinstance(source, OptimisationResult):
        problem, solution = source.problem, source.solution
    else:
        problem, solution = problem_arg(source, "source"), None
    p = (np.asarray(solution.figures["parameters"], float) if solution is not None
         else parameter_values(problem.launcher))
    simulator = simulator_for(problem)
    tr = simulator.run(p)
    coarse, substeps = tr, 1
    # measured on the values as written (t, x, v are written exactly)
    error = trapezoid_error(tr.t, tr.x, tr.v)
    while error > tolerance and substeps < MAX_SUBSTEPS:
        # the trapezoid rule's error falls as the step squared: jump to the cut that
        # should do, as a power of two, and go on doubling if it does not
        wanted = max(2 * substeps, 2 ** math.ceil(math.log2(substeps * math.sqrt(
            error / tolerance))))
        substeps = min(wanted, MAX_SUBSTEPS)
        tr = simulator.dense(coarse, p, substeps)
        error = trapezoid_error(tr.t, tr.x, tr.v)
    return TimeHistory(table_of(tr, simulator, p), substeps, error)
