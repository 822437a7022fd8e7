"""Numerical settings of the simulation, the transcription and the solver.

Every default is written here once: the schema documents these fields with
these defaults, the problem loader fills them in from a file's ``simulation``
and ``optimise`` sections, and the code that simulates and optimises reads
them from the objects built here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

#: the launch phases that the NLP transcribes, in order, as problem-file keys
TRANSCRIBED_PHASES = ("power_stroke", "inertial_run", "braking")


@dataclass(frozen=True)
class ShootingGrid:
    """The multiple-shooting grid: intervals per launch phase, RK4 steps per interval.

    Not to be confused with a sweep's grid of problem values (`sweep_grid`).

    Attributes
    ----------
    power_stroke, inertial_run, braking : int
        Shooting intervals of each phase.
    substeps : int
        RK4 steps per interval.
    """

    power_stroke: int = 12
    inertial_run: int = 4
    braking: int = 4
    substeps: int = 2

    @property
    def intervals(self) -> tuple[int, int, int]:
        """Intervals of the power stroke, inertial run and braking."""
        return (self.power_stroke, self.inertial_run, self.braking)

    def refined(self) -> ShootingGrid:
        """Twice the intervals in every phase."""
        return ShootingGrid(*(2 * n for n in self.intervals), self.substeps)


@dataclass(frozen=True)
class SimulationSettings:
    """Numerics of the event-driven simulation (the ``simulation`` section).

    Attributes
    ----------
    step : float
        Output grid spacing in s, also the bracket in which events are located.
    tolerance : float
        CVODES relative and absolute tolerance.
    max_time : float
        Simulated time in s after which the simulation stops: a UAV not released
        by then is a failed launch; a trolley not at rest after the farthest point
        is reported as not at rest (`Trajectory.unrested`).
    """

    step: float = 2e-3
    tolerance: float = 1e-10
    max_time: float = 60.0


@dataclass(frozen=True)
class IpoptSettings:
    """IPOPT's options for the launch NLP.

    Attributes
    ----------
    tolerance : float
        IPOPT's ``tol`` (scaled KKT error at convergence).
    acceptable_tolerance : float
        IPOPT's ``acceptable_tol``.
    max_iterations : int
        Iterations per solve before IPOPT gives up.
    warm_barrier : float
        Initial barrier parameter of a warm-started solve, lowered monotonically:
        a neighbour's solution is nearly optimal already (the adaptive rule,
        choosing it afresh, took 605 iterations against 450 over the 36-point
        benchmark sweep).
    warm_bound_push : float
        How far a warm start is pushed inside the bounds (primal and dual).
    """

    tolerance: float = 1e-8
    acceptable_tolerance: float = 1e-6
    max_iterations: int = 500
    warm_barrier: float = 1e-9
    warm_bound_push: float = 1e-9

    def options(self, warm: bool) -> dict:
        """The CasADi ``nlpsol`` options of a cold or a warm-started solve."""
        opts = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                "ipopt.tol": self.tolerance, "ipopt.acceptable_tol": self.acceptable_tolerance,
                "ipopt.max_iter": self.max_iterations, "ipopt.mu_strategy": "adaptive",
                # IPOPT relaxes the bounds by 1e-8; the solve puts the answer back inside
                # them (cheaper than IPOPT's own final evaluation for it)
                "ipopt.honor_original_bounds": "no"}
        if warm:
            opts.update({"ipopt.warm_start_init_point": "yes",
                         "ipopt.warm_start_bound_push": self.warm_bound_push,
                         "ipopt.warm_start_mult_bound_push": self.warm_bound_push,
                         "ipopt.mu_strategy": "monotone", "ipopt.mu_init": self.warm_barrier})
        return opts


@dataclass(frozen=True)
class SearchSettings:
    """How the optimiser judges and repairs solves.

    Attributes
    ----------
    verify_tolerance : float
        Largest relative difference allowed between the NLP's figures and the
        re-simulation's, and the shortfall of a requirement within which it
        counts as met.
    refinements : int
        Times the shooting grid may be doubled when the re-simulation does not
        confirm the NLP.
    slack_weight : float
        Exact-penalty weight on the scaled requirement violations.
    feasible_slack : float
        Scaled slack below which a solve meets its requirements.
    back_off_factor : float
        A limit the simulation misses is tightened by this times the shortfall.
    back_off_rounds : int
        At most this many tightenings.
    ipopt : IpoptSettings
        The solver's options.
    """

    verify_tolerance: float = 1e-3
    refinements: int = 3
    slack_weight: float = 1e3
    feasible_slack: float = 1e-7
    back_off_factor: float = 1.5
    back_off_rounds: int = 2
    ipopt: IpoptSettings = field(default_factory=IpoptSettings)


def default(cls, name: str):
    """The default of a settings field, for the schema's documentation."""
    for f in fields(cls):
        if f.name == name:
            return f.default
    raise KeyError(name)
