"""Direct multiple shooting of the launch phases as one NLP, solved by IPOPT.

The power stroke, the inertial run and braking (to the farthest point) each
get a free duration, scaled onto [0, 1], and a grid of shooting nodes joined
by hand-written RK4 intervals evaluated with ``map``.  The state is
``[x, v]``, position (m) and velocity (m/s), and for the efficiency objective
also ``W``, the work supplied by the cords and the thrust (J).  Phase ends are boundary constraints:
x = 0 ends the stroke, x = release position ends the run, v = 0 ends braking.

The NLP is built once per `Structure` (fidelity, free parameters, objective,
grid); every number, the hardware, the bounds and the requirements included,
is passed at solve time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .atmosphere import stall_speed
from .dynamics import FORCES, PARAMETERS, Dynamics, Params, moving_mass, start_position
from .phases import LAUNCH_SEQUENCE

#: objective name -> what it measures
OBJECTIVES = ("rail_length", "uav_mass", "cord_count", "efficiency", "peak_acceleration")
#: requirement slacks, in the order of the ``slack`` block, and the typical size
#: of each (g, m/s, m) that scales it in the penalty and the feasibility test
SLACKS = ("acceleration", "release_speed", "rail_length")
SLACK_SCALES = (10.0, 30.0, 10.0)


def scaled_slack(slack) -> float:
    """The requirement violation of a slack vector, each in its typical size."""
    return sum(slack[i] / c for i, c in enumerate(SLACK_SCALES))
#: the numbers of an NLP beside the model parameters, in order
SETTINGS = ("max_acceleration", "stall_margin", "stall_speed", "max_lift_coefficient",
            "max_rail_length", "objective_scale", "objective_weight", "slack_weight",
            "count_weight")
NO_LIMIT = 1e6


@dataclass(frozen=True)
class Grid:
    """Shooting intervals per phase and RK4 steps per interval."""

    power_stroke: int = 12
    inertial_run: int = 4
    braking: int = 4
    substeps: int = 2

    @property
    def intervals(self) -> tuple[int, int, int]:
        return (self.power_stroke, self.inertial_run, self.braking)

    def refined(self) -> Grid:
        """Twice the intervals in every phase."""
        return Grid(*(2 * n for n in self.intervals), self.substeps)


@dataclass(frozen=True)
class Structure:
    """What fixes the shape of the NLP.

    Attributes
    ----------
    fidelity : str
        Model fidelity.
    free : tuple of str
        Names (of `dynamics.PARAMETERS`) that are decision variables.
    objective : str
        One of `OBJECTIVES`.
    maximise : bool
        Maximise rather than minimise.
    stall_from_mass : bool
        v_stall follows from the (possibly free) UAV mass and C_L,max.
    grid : Grid
        Discretisation.
    """

    fidelity: str
    free: tuple[str, ...]
    objective: str
    maximise: bool
    stall_from_mass: bool
    grid: Grid


@dataclass
class Solution:
    """One IPOPT solve: the raw vectors and what they mean.

    ``figures`` (rail length, release speed, ... see `LaunchNLP.figures`) are
    evaluated when first asked for: most solves of a search only classify a
    count or start the next one.
    """

    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    objective: float
    success: bool
    status: str
    iterations: int
    time: float
    parameters: np.ndarray = field(repr=False)
    nlp: LaunchNLP = field(repr=False, compare=False)
    _figures: dict | None = field(default=None, repr=False, compare=False)
    #: IPOPT's own x, lam_x, lam_g (DM), handed back as they are to warm-start a solve
    start: tuple | None = field(default=None, repr=False, compare=False)

    @property
    def figures(self) -> dict:
        if self._figures is None:
            self._figures = self.nlp.figures(self.w, self.parameters)
        return self._figures


@dataclass(frozen=True)
class Bounds:
    """Bounds on the decision vector, as numpy arrays and as CasADi DM (for IPOPT)."""

    lower: np.ndarray
    upper: np.ndarray
    lower_dm: ca.DM
    upper_dm: ca.DM


class LaunchNLP:
    """The multiple-shooting NLP of one `Structure`, with IPOPT solvers."""

    SYM = ca.SX

    def __init__(self, structure: Structure):
        t0 = time.perf_counter()
        self.structure = structure
        self.dynamics = Dynamics(structure.fidelity)
        # the supplied work W is a state only when the efficiency is wanted
        self.n_states = 3 if structure.objective == "efficiency" else 2
        self._blocks: dict[str, slice] = {}
        self._size = 0
        self._build()
        self._solvers: dict[bool, ca.Function] = {}
        self._bounds: dict[tuple, Bounds] = {}
        self._solver(warm=False)
        self.build_time = time.perf_counter() - t0

    # -- layout ----------------------------------------------------------------
    def _block(self, name: str, n: int) -> ca.SX:
        self._blocks[name] = slice(self._size, self._size + n)
        self._size += n
        return self.SYM.sym(name, n)

    def block(self, w: np.ndarray, name: str) -> np.ndarray:
        """The part of a decision vector ``w`` named ``name``."""
        return np.asarray(w).ravel()[self._blocks[name]]

    def nodes(self, w: np.ndarray, phase: int) -> np.ndarray:
        """States ``[x, v(, W)]`` (n_states x N+1) of phase 0, 1 or 2."""
        return self.block(w, f"X{phase}").reshape(-1, self.n_states).T

    # -- the NLP ---------------------------------------------------------------
    def _step(self, mode) -> ca.Function:
        """RK4 over one shooting interval of length h, ``substeps`` steps."""
        y = ca.SX.sym("y", self.n_states)
        p, h = ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h")
        rhs, power = self.dynamics.rhs(mode), self.dynamics.power(mode)
        supplied = [FORCES.index("cords"), FORCES.index("thrust")]

        def f(z):
            if self.n_states == 2:
                return rhs(z, p)
            pw = power(z[:2], p)
            return ca.vertcat(rhs(z[:2], p), pw[supplied[0]] + pw[supplied[1]])

        m = self.structure.grid.substeps
        dt = h / m
        z = y
        for _ in range(m):
            k1 = f(z)
            k2 = f(z + dt / 2 * k1)
            k3 = f(z + dt / 2 * k2)
            k4 = f(z + dt * k3)
            z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return ca.Function("rk4", [y, p, h], [z])

    def _build(self) -> None:
        s = self.structure
        free = s.free
        design = self._block("design", len(free))
        durations = self._block("durations", 3)
        ns = self.n_states
        states = [self._block(f"X{k}", ns * (n + 1)) for k, n in enumerate(s.grid.intervals)]
        slack = self._block("slack", len(SLACKS))
        peak = self._block("peak", 1)
        w = ca.vertcat(design, durations, *states, slack, peak)

        p_model = self.SYM.sym("p_model", len(PARAMETERS))
        scale = self.SYM.sym("design_scale", len(free))
        settings = self.SYM.sym("settings", len(SETTINGS))
        st = {name: settings[i] for i, name in enumerate(SETTINGS)}
        entries = [p_model[i] for i in range(len(PARAMETERS))]
        for j, name in enumerate(free):
            entries[PARAMETERS.index(name)] = scale[j] * design[j]
        p_vec = ca.vertcat(*entries)
        p = Params(p_vec)

        x0 = start_position(p, s.fidelity)
        g, lbg, ubg = [], [], []

        def equal(expr, value=0.0):
            g.append(expr)
            n = expr.numel()
            lbg.extend([value] * n), ubg.extend([value] * n)

        def at_most(expr, value=0.0):
            g.append(expr)
            n = expr.numel()
            lbg.extend([-np.inf] * n), ubg.extend([value] * n)

        nodes = [ca.reshape(x, ns, -1) for x in states]
        equal(nodes[0][:, 0] - ca.vertcat(x0, ca.DM.zeros(ns - 1)))
        accelerations = []
        for k, (segment, n) in enumerate(zip(LAUNCH_SEQUENCE, s.grid.intervals)):
            xs = nodes[k]
            step = self._step(segment.mode).map(n)
            h = durations[k] / n
            equal(ca.vec(step(xs[:, :-1], ca.repmat(p_vec, 1, n), h) - xs[:, 1:]))
            if k > 0:
                equal(xs[:, 0] - nodes[k - 1][:, -1])
            if segment.mode.aboard:
                a = self.dynamics.rhs(segment.mode).map(n + 1)(xs[:2, :], ca.repmat(p_vec, 1,
                                                                                  n + 1))[1, :]
                accelerations.append(ca.vec(a) / p.gravity)
        # events as boundary constraints
        equal(nodes[0][0, -1])
        equal(nodes[1][0, -1] - p.release_position)
        equal(nodes[2][1, -1])
        # requirements, each with a non-negative slack under an exact penalty
        a_nodes = ca.vertcat(*accelerations)
        at_most(a_nodes - peak)
        at_most(-a_nodes - peak)
        at_most(peak - slack[0] - st["max_acceleration"])
        v_release = -nodes[1][1, -1]
        if s.stall_from_mass:
            v_stall = stall_speed(p.uav_mass, p.gravity, p.air_density, p.reference_area,
                                  st["max_lift_coefficient"])
        else:
            v_stall = st["stall_speed"]
        at_most(st["stall_margin"] * v_stall - v_release - slack[1])
        rail = x0 - nodes[2][0, -1]
        at_most(rail - slack[2] - st["max_rail_length"])

        mass = moving_mass(p, LAUNCH_SEQUENCE[0].mode)
        efficiency = mass * v_release**2 / 2 / nodes[1][2, -1] if ns == 3 else ca.DM.nan()
        measures = {"rail_length": rail, "uav_mass": p.uav_mass, "cord_count": p.cord_count,
                    "efficiency": efficiency, "peak_acceleration": peak}
        sense = -1.0 if s.maximise else 1.0
        slack_sum = scaled_slack(slack)
        f = (st["objective_weight"] * sense * measures[s.objective] / st["objective_scale"]
             + st["slack_weight"] * slack_sum)
        if "cord_count" in free:  # +-1 asks for the fewest / most cords that can launch
            f += st["count_weight"] * design[free.index("cord_count")]

        # common subexpressions: RK4 stages share the forces; halves the build time
        self.nlp = {"x": w, "p": ca.vertcat(p_model, scale, settings), "f": f,
                    "g": ca.cse(ca.vertcat(*g))}
        # kept as DM: a numpy argument is converted anew at every solve
        self.lbg, self.ubg = ca.DM(lbg), ca.DM(ubg)
        highest = ca.mmax(ca.fabs(a_nodes))
        figures = ca.vertcat(rail, v_release, highest, efficiency, v_stall, x0, p_vec)
        self._figures = ca.Function("figures", [w, self.nlp["p"]], [figures])

    def _solver(self, warm: bool) -> ca.Function:
        if warm not in self._solvers:
            opts = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                    "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6,
                    "ipopt.max_iter": 500, "ipopt.mu_strategy": "adaptive",
                    # IPOPT relaxes the bounds by 1e-8; `solve` puts the answer back
                    # inside them (cheaper than IPOPT's own final evaluation for it)
                    "ipopt.honor_original_bounds": "no"}
            if warm:
                # a neighbour's solution is nearly optimal already: start the
                # barrier parameter near its final value and decrease it
                # monotonically (the adaptive rule, choosing it afresh, took 605
                # iterations against 450 over the 36-point benchmark sweep)
                opts.update({"ipopt.warm_start_init_point": "yes",
                             "ipopt.warm_start_bound_push": 1e-9,
                             "ipopt.warm_start_mult_bound_push": 1e-9,
                             "ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-9})
            self._solvers[warm] = ca.nlpsol("launch", "ipopt", self.nlp, opts)
        return self._solvers[warm]

    # -- solving ---------------------------------------------------------------
    def bounds(self, lower: dict, upper: dict, scale: np.ndarray) -> Bounds:
        """Variable bounds: design bounds by name (model units), one-way motion.

        Kept per set of design bounds: a sweep asks for the same ones at every point.
        """
        key = (tuple(lower.items()), tuple(upper.items()), tuple(scale))
        if key not in self._bounds:
            if len(self._bounds) > 1024:  # a sweep of the bounds themselves
                self._bounds.clear()
            self._bounds[key] = self._make_bounds(lower, upper, scale)
        return self._bounds[key]

    def _make_bounds(self, lower: dict, upper: dict, scale: np.ndarray) -> Bounds:
        lbx, ubx = np.full(self._size, -np.inf), np.full(self._size, np.inf)
        d = self._blocks["design"]
        lbx[d] = [lower[n] / c for n, c in zip(self.structure.free, scale)]
        ubx[d] = [upper[n] / c for n, c in zip(self.structure.free, scale)]
        lbx[self._blocks["durations"]] = 1e-4
        for k in range(3):
            blk = self._blocks[f"X{k}"]
            ns = self.n_states
            v = np.arange(blk.start + 1, blk.stop, ns)
            ubx[v] = 0.0  # the trolley moves one way (toward launch) in every phase
            if k == 0:
                lbx[np.arange(blk.start, blk.stop, ns)] = 0.0   # x >= 0 in the stroke
            if k == 1:
                ubx[np.arange(blk.start, blk.stop, ns)] = 0.0   # x <= 0 in the run
        lbx[self._blocks["slack"]] = 0.0
        lbx[self._blocks["peak"]] = 0.0
        lbx.setflags(write=False), ubx.setflags(write=False)  # shared between solves
        return Bounds(lbx, ubx, ca.DM(lbx), ca.DM(ubx))

    def solve(self, parameters: np.ndarray, bounds, w0: np.ndarray,
              lam: tuple[np.ndarray, np.ndarray] | None = None) -> Solution:
        """Solve from ``w0``; with multipliers ``lam`` it is a warm start."""
        solver = self._solver(warm=lam is not None)
        args = {"x0": w0, "p": parameters, "lbx": bounds.lower_dm, "ubx": bounds.upper_dm,
                "lbg": self.lbg, "ubg": self.ubg}
        if lam is not None:
            args.update(lam_x0=lam[0], lam_g0=lam[1])
        t0 = time.perf_counter()
        out = solver(**args)
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        w = np.clip(np.asarray(out["x"]).ravel(), bounds.lower, bounds.upper)
        return Solution(w, np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel(),
                        float(out["f"]), bool(stats["success"]), stats["return_status"],
                        int(stats["iter_count"]), elapsed, parameters, self,
                        start=(out["x"], out["lam_x"], out["lam_g"]))

    def figures(self, w: np.ndarray, parameters: np.ndarray) -> dict:
        """Rail length, release speed, peak (g), efficiency, v_stall, x0 and parameters."""
        out = np.asarray(self._figures(w, parameters)).ravel()
        names = ("rail_length", "release_speed", "peak_acceleration_g", "efficiency",
                 "stall_speed", "start_position")
        figures = dict(zip(names, map(float, out[:6])))
        figures["parameters"] = out[6:]
        return figures

    def initial_guess(self, trajectory, p: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """A decision vector sampled from a simulated launch (or a crude one)."""
        w = np.zeros(self._size)
        w[self._blocks["design"]] = [p[PARAMETERS.index(n)] / c
                                     for n, c in zip(self.structure.free, scale)]
        supplied = trajectory.work[:, [FORCES.index("cords"), FORCES.index("thrust")]].sum(1) \
            if trajectory is not None else None
        durations = []
        for k, (segment, n) in enumerate(zip(LAUNCH_SEQUENCE, self.structure.grid.intervals)):
            rows = ([j for j, ph in enumerate(trajectory.phase) if ph == segment.phase]
                    if trajectory is not None else [])
            if len(rows) >= 2:
                t = trajectory.t[rows]
                times = np.linspace(t[0], t[-1], n + 1)
                xs = np.vstack([np.interp(times, t, trajectory.x[rows]),
                               np.interp(times, t, trajectory.v[rows]),
                               np.interp(times, t, supplied[rows])])
                durations.append(t[-1] - t[0])
            else:
                xs, dur = _crude_phase(k, n, p, self.structure.fidelity)
                durations.append(dur)
            w[self._blocks[f"X{k}"]] = xs[:self.n_states].T.ravel()
        w[self._blocks["durations"]] = durations
        peak = max(float(np.max(np.abs(trajectory.a[trajectory.aboard]))) / trajectory.gravity
                   if trajectory is not None and trajectory.aboard.any() else 5.0, 1e-3)
        w[self._blocks["peak"]] = peak
        return w


def _crude_phase(k: int, n: int, p: np.ndarray, fidelity: str) -> tuple[np.ndarray, float]:
    """A straight-line guess of a phase when the simulation did not reach it."""
    x0 = float(start_position(Params(p), fidelity))
    xr = p[PARAMETERS.index("release_position")]
    v = 20.0
    ends = [(x0, 0.0, 0.0, -v), (0.0, xr, -v, -v), (xr, xr - 1.0, -v, 0.0)][k]
    s = np.linspace(0, 1, n + 1)
    xs = np.vstack([ends[0] + (ends[1] - ends[0]) * s, ends[2] + (ends[3] - ends[2]) * s,
                   np.zeros(n + 1)])
    return xs, 2 * abs(ends[1] - ends[0]) / v
