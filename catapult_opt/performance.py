"""Figures of merit of a simulated launch and the margin of each requirement."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import NamedTuple

import numpy as np

from .dynamics import PARAMETERS, Params, kinetic_energy, moving_mass, parameter_values
from .energy import EnergyAudit, audit
from .loads import StructuralLoads, structural_loads
from .phases import LAUNCH
from .problem import Problem
from .simulation import Simulator, Trajectory
from .validity import input_warnings, result_warnings
from .vocabulary import REQUIREMENTS


@dataclass(frozen=True)
class Performance:
    """What a launch achieved, from its simulation.

    Attributes
    ----------
    release_time, release_speed, release_position : float
        t_F in s, |v_F| in m/s, x_F in m at release (NaN if never released).
    peak_acceleration_g : float
        Largest |x''| in g while the UAV is aboard.
    farthest_position : float
        Most negative x in m the trolley reaches (point (3)).
    rail_length : float
        Rail the launch needs, start position minus farthest point, in m.
    rest_time, rest_position : float
        When and where the trolley comes to rest (NaN if it does not).
    energy : EnergyAudit or None
        Energy audit up to release.
    stall_speed : float
        v_stall in m/s of the launched UAV.
    margins : dict
        Each requirement's margin (`vocabulary.REQUIREMENTS`), positive when it
        holds: ``acceleration`` (g below the limit), ``release_speed`` (m/s
        above stall_margin * v_stall) and ``rail_length`` (m below the limit,
        if one is set).
    failure : str or None
        Why the launch failed, if it did.
    limits : dict
        Each requirement's limit in its unit (g, m/s, m): what a margin is
        relative to.
    headwind : float
        m/s along the launch (negative: tailwind); the release airspeed is
        ``release_speed + headwind``.
    loads : StructuralLoads or None
        The loads on the structure, when they were asked for (or limited).
    unrested : str or None
        Why the trolley did not come to rest after the farthest point, if it
        did not (`simulation.Trajectory.unrested`); not a failure.
    warnings : tuple of validity.ModelWarning
        Where the launch lies outside the model's range (`validity`).
    """

    release_time: float
    release_speed: float
    release_position: float
    peak_acceleration_g: float
    farthest_position: float
    rail_length: float
    rest_time: float
    rest_position: float
    energy: EnergyAudit | None
    stall_speed: float
    margins: dict
    failure: str | None
    limits: dict
    headwind: float = 0.0
    loads: StructuralLoads | None = None
    unrested: str | None = None
    warnings: tuple = ()

    @property
    def feasible(self) -> bool:
        """The launch released the UAV and every requirement holds."""
        return self.failure is None and all(m >= 0 for m in self.margins.values())

    @property
    def required_release_speed(self) -> float:
        """The release speed the launch needed, m/s."""
        return self.limits["release_speed"]

    def failing(self, tolerance: float = 0.0) -> list[str]:
        """The requirements whose margin falls short by more than ``tolerance`` of the limit."""
        return [k for k, m in self.margins.items() if not m >= -tolerance * self.limits[k]]

    def figures(self) -> dict:
        """The launch's figures by the names of `vocabulary` (parameters not included)."""
        out = {"rail_length": self.rail_length, "release_speed": self.release_speed,
               "peak_acceleration_g": self.peak_acceleration_g,
               "efficiency": self.energy.efficiency if self.energy else float("nan"),
               "stall_speed": self.stall_speed, "headwind": self.headwind}
        if self.loads is not None:
            out.update(self.loads.to_dict())
        return out

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        d = {
            "release": {"time": self.release_time, "speed": self.release_speed,
                        "position": self.release_position},
            "peak_acceleration_g": self.peak_acceleration_g,
            "farthest_position": self.farthest_position,
            "rail_length": self.rail_length,
            "rest": {"time": self.rest_time, "position": self.rest_position,
                     "not_reached": self.unrested},
            "stall_speed": self.stall_speed,
            "headwind": self.headwind,
            "required_release_speed": self.required_release_speed,
            "margins": dict(self.margins),
            "requirements_met": self.feasible,
            "failure": self.failure,
            "warnings": [w.to_dict() for w in self.warnings],
        }
        if self.energy is not None:
            d["energy"] = self.energy.to_dict()
            d["efficiency"] = self.energy.efficiency
        if self.loads is not None:
            d["loads"] = self.loads.to_dict()
        return d


def evaluate(trajectory: Trajectory, problem: Problem, p: np.ndarray,
             loads: bool = False) -> Performance:
    """The figures of a simulated launch of ``problem`` (parameter vector ``p``).

    The structural loads are evaluated when ``loads`` is true or a requirement
    limits one of them.
    """
    g = trajectory.gravity
    aboard = trajectory.aboard
    peak = trajectory.peak_aboard / g if aboard.any() else np.nan
    release, rest = trajectory.event("release"), trajectory.event("rest")
    nan = float("nan")
    speed = abs(release["v"]) if release else 0.0
    farthest = float(np.min(trajectory.x))
    rail = trajectory.start_position - farthest
    stall = problem.launcher.with_values(**{"uav.mass": float(Params(p).uav_mass)}).stall_speed()
    figures = {"rail_length": rail, "release_speed": speed, "peak_acceleration_g": peak,
               "stall_speed": stall, **dict(zip(PARAMETERS, p))}
    settings = asdict(problem.requirements)
    structure = None
    if loads or any(settings[r.setting] is not None for r in REQUIREMENTS.values()
                    if r.optional):
        structure = structural_loads(trajectory)
        figures.update(structure.to_dict())
    margins, limits = {}, {}
    for name, r in REQUIREMENTS.items():
        limit = r.limit(settings, figures)
        if limit is not None:
            margins[name], limits[name] = r.margin(settings, figures), limit
    energy = None
    if release:
        # the release happens at the end of the inertial run, still in the launch mode's
        # mass group; E_KM is the machine's share of M(x_F) v_F^2 / 2
        _, machine = kinetic_energy(release["x"], release["v"], Params(p), LAUNCH.mode,
                                    problem.fidelity)
        energy = audit(trajectory, float(moving_mass(Params(p), LAUNCH.mode)), float(machine))
    warnings = (*input_warnings(problem.fidelity, p),
                *result_warnings(problem.fidelity, p, energy, speed, float(Params(p).headwind),
                                 problem.simulation.tolerance))
    return Performance(
        release_time=release["t"] if release else nan, release_speed=speed,
        release_position=release["x"] if release else nan, peak_acceleration_g=peak,
        farthest_position=farthest, rail_length=rail,
        rest_time=rest["t"] if rest else nan, rest_position=rest["x"] if rest else nan,
        energy=energy, stall_speed=stall, margins=margins, failure=trajectory.failure,
        limits=limits, headwind=float(Params(p).headwind), loads=structure,
        unrested=trajectory.unrested, warnings=warnings)


def simulator_for(problem: Problem) -> Simulator:
    """A simulator with the problem's fidelity and numerical settings."""
    return Simulator(problem.fidelity, problem.simulation)


class SimulationResult(NamedTuple):
    """A simulated launch: its time history and its figures.

    A named pair, so ``trajectory, performance = simulate(problem)`` unpacks it.

    Attributes
    ----------
    trajectory : Trajectory
        The time history (t in s, x in m, v in m/s, a in m/s^2, the work of
        each force in J, the events); `to_pandas` gives it as a DataFrame.
    performance : Performance
        The figures, the energy audit and each requirement's margin.
    """

    trajectory: Trajectory
    performance: Performance

    @property
    def figures(self) -> dict:
        """Rail length (m), release speed (m/s), peak acceleration (g), efficiency, ..."""
        return self.performance.figures()

    @property
    def energy(self) -> EnergyAudit | None:
        """The energy audit up to release, J (None if the UAV is never released)."""
        return self.performance.energy

    @property
    def margins(self) -> dict:
        """Each requirement's margin in its unit (g, m/s, m), positive when it holds."""
        return dict(self.performance.margins)

    @property
    def feasible(self) -> bool:
        """The UAV was released and every requirement holds."""
        return self.performance.feasible

    def to_dict(self) -> dict:
        """The figures as plain data, for JSON (as ``simulate --json`` writes them)."""
        return self.performance.to_dict()

    def to_pandas(self):
        """The time history as a pandas DataFrame (`frames.trajectory_frame`; needs pandas)."""
        from .frames import trajectory_frame

        return trajectory_frame(self.trajectory)


def simulate(problem: Problem | str, simulator: Simulator | None = None) -> SimulationResult:
    """Simulate the problem's launcher as it stands, from the release of the pin to rest.

    Parameters
    ----------
    problem : Problem, or a path or shipped name
        The launcher and its requirements.
    simulator : Simulator, optional
        One of the problem's fidelity to reuse (its integrators are built once).

    Returns
    -------
    SimulationResult
        ``(trajectory, performance)``, with ``figures``, ``energy``, ``margins``
        and ``to_pandas()`` for the time history.
    """
    from .arguments import instance_arg, problem_arg

    problem = problem_arg(problem)
    instance_arg(simulator, "simulator", Simulator, "a catapult_opt Simulator")
    simulator = simulator or simulator_for(problem)
    p = parameter_values(problem.launcher)
    trajectory = simulator.run(p)
    return SimulationResult(trajectory, evaluate(trajectory, problem, p, loads=True))
