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
                # a trial point outside the model's domain is IPOPT's to handle (it backs
                # off); CasADi's warning about it would only alarm the user
                "show_eval_warnings": False,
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


@dataclass(frozen=True)
class BatchSettings:
    """Numerics of the batch simulator (`batch`): fixed-step RK4, many launches at once.

    Attributes
    ----------
    step : float
        RK4 step in s to start from.  Each phase starts its own grid at the
        event that begins it; events and the peak acceleration are refined
        within a step.
    tolerance : float
        Relative accuracy asked of release speed, peak acceleration and rail
        length, against the event-driven simulator: what "close to a limit"
        is measured in.  A few launches of each batch are run again at half
        the step; while their difference (RK4's error estimate) exceeds a
        quarter of this, the step is halved.
    checked : int
        Launches of each batch run again at half the step for that estimate.
    max_halvings : int
        Times the step may be halved.
    compile : bool
        Generate C for the launch functions and compile it (cached on disk,
        see `cache`); without a C compiler CasADi's virtual machine is used.
    """

    step: float = 2e-3
    tolerance: float = 1e-4
    checked: int = 8
    max_halvings: int = 4
    compile: bool = True


#: Monte Carlo grade: release speed, peak acceleration and rail length within 1e-4
#: (2 ms: 1e-8 on the paper's example, 6e-6 on paper_vs_full's dead-centre spike)
MONTE_CARLO = BatchSettings(step=2e-3, tolerance=1e-4)
#: verification grade: within 1e-6 (0.5 ms: 1e-8 on both)
VERIFICATION = BatchSettings(step=5e-4, tolerance=1e-6)


@dataclass(frozen=True)
class ReliabilitySettings:
    """The Monte Carlo reliability check (`reliability`).

    Attributes
    ----------
    samples : int
        Launches simulated, each with the inputs drawn from the ``uncertainty``
        section.
    seed : int
        Seed of the random draws: the same seed gives the same samples.
    confidence : float
        Confidence level of the Clopper-Pearson intervals.
    worst : int
        Samples listed as the worst (smallest scaled margin).
    settle_factor : float
        A margin within this many times the batch simulator's error bound of
        its limit is not trusted: the launch is simulated again at the
        verification grade, and if still that close, by the event-driven
        simulator, so that every count equals the event-driven simulator's.
    block : int
        Samples prepared and simulated per batch (the progress bar moves per block).
    """

    samples: int = 1000
    seed: int = 0
    confidence: float = 0.95
    worst: int = 5
    settle_factor: float = 2.0
    block: int = 5000


def default(cls, name: str):
    """The default of a settings field, for the schema's documentation."""
    for f in fields(cls):
        if f.name == name:
            return f.default
    raise KeyError(name)


@dataclass(frozen=True)
class FitSettings:
    """Numerics of a calibration (the ``calibrate`` section and the fit's own).

    Attributes
    ----------
    max_step : float
        Longest RK4 step in s between two nodes of the fit's shooting grid
        (the records' samples and the phase ends).
    gap_nodes : int
        Shooting intervals of a phase that no sample falls in.
    correlation_limit : float
        |correlation| beyond which two fitted parameters are reported as not
        told apart by the records.
    reassignments : int
        Times the samples may be assigned anew to the phases when the fitted
        phase ends move past a sample.
    guard : float
        In the first solve, the samples within this fraction of each guessed
        phase end's time are left out: their phase is in doubt.
    reweightings : int
        Times the noise of each run's channels is estimated anew from its
        residuals (when the problem gives none).
    confidence : float
        Level of the reported intervals.
    quantile : float
        The standard normal quantile of that level (two-sided).
    singular : float
        Smallest eigenvalue of the normalised information matrix, relative to
        its largest, below which a combination of parameters is not identifiable.
    tolerance, acceptable_tolerance : float
        IPOPT's ``tol`` and ``acceptable_tol``.
    max_iterations : int
        IPOPT iterations per solve.
    """

    max_step: float = 2e-3
    gap_nodes: int = 8
    correlation_limit: float = 0.99
    reassignments: int = 6
    guard: float = 0.03
    reweightings: int = 1
    confidence: float = 0.95
    quantile: float = 1.959963984540054
    singular: float = 1e-12
    tolerance: float = 1e-8
    acceptable_tolerance: float = 1e-4
    max_iterations: int = 200

    def ipopt_options(self, hessian) -> dict:
        """CasADi ``nlpsol`` options: IPOPT with the Gauss-Newton Hessian ``hessian``.

        The first acceptable iterate ends a solve: the first solves, with the
        samples not yet in their phases, converge only linearly (large residuals),
        and serve just to place the phase ends.
        """
        return {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                "ipopt.tol": self.tolerance, "ipopt.acceptable_tol": self.acceptable_tolerance,
                "ipopt.acceptable_iter": 1, "ipopt.max_iter": self.max_iterations,
                "ipopt.mu_strategy": "adaptive", "hess_lag": hessian}
