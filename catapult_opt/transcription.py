"""Direct multiple shooting of the launch phases as one NLP, solved by IPOPT.

The power stroke, the inertial run and braking (to the farthest point) each
get a free duration, scaled onto [0, 1], and a grid of shooting nodes joined
by hand-written RK4 intervals evaluated with ``map``.  The state is
``[x, v]``, position (m) and velocity (m/s), and for the efficiency objective
also ``W``, the work supplied by the cords and the thrust (J).  Each phase
ends at the event `phases.launch_end` gives it (x = 0, x = release position,
v = 0), a boundary constraint, and keeps the signs `phases.one_way` gives it,
bounds on its nodes.

Requirements and objectives come from `vocabulary`: each requirement is a
constraint on the launch's figures with a non-negative slack under an exact
penalty.  The NLP is built once per `Structure` (fidelity, free parameters,
objective, grid); every number, the hardware, the bounds and the
requirements included, is passed at solve time in its `NlpParameters`.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from . import interrupts
from .atmosphere import stall_speed
from .dynamics import FORCES, PARAMETERS, Dynamics, Params, moving_mass, start_position
from .energy import efficiency_of, supplied_by
from .phases import LAUNCH_SEQUENCE, STATE, launch_end, one_way
from .settings import IpoptSettings, ShootingGrid
from .vocabulary import OBJECTIVES, REQUIREMENTS, scaled_violation

#: the numbers of an NLP beside the model parameters and the design scales
SETTINGS = ("max_acceleration", "stall_margin", "stall_speed", "max_lift_coefficient",
            "max_rail_length", "objective_scale", "objective_weight", "slack_weight",
            "count_weight", *(f"tighten.{name}" for name in REQUIREMENTS))
#: the rail limit the NLP sees when the problem sets none, m
NO_LIMIT = 1e6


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
        A key of `vocabulary.OBJECTIVES`, ``"minimise rail_length"``.
    stall_from_mass : bool
        v_stall follows from the (possibly free) UAV mass and C_L,max.
    grid : ShootingGrid
        Discretisation.
    ipopt : IpoptSettings
        The solver's options.
    """

    fidelity: str
    free: tuple[str, ...]
    objective: str
    stall_from_mass: bool
    grid: ShootingGrid
    ipopt: IpoptSettings = field(default_factory=IpoptSettings)


class NlpParameters:
    """The NLP's parameter vector by name: model parameters, design scales, settings.

    Names are those of `dynamics.PARAMETERS`, ``scale.<free parameter>`` and
    `SETTINGS`.  Immutable: `replace` gives a copy with some values changed.
    """

    def __init__(self, names: tuple[str, ...], values: np.ndarray):
        self.names = names
        self._index = {n: i for i, n in enumerate(names)}
        self._values = np.array(values, dtype=float)
        self._values.setflags(write=False)
        self._dm: ca.DM | None = None

    @classmethod
    def layout(cls, free: tuple[str, ...]) -> tuple[str, ...]:
        """The names of the vector of an NLP with these free parameters, in order."""
        return (*PARAMETERS, *(f"scale.{n}" for n in free), *SETTINGS)

    def __getitem__(self, name: str) -> float:
        return float(self._values[self._index[name]])

    def replace(self, changes: Mapping[str, float]) -> NlpParameters:
        """A copy with the named values changed."""
        values = self._values.copy()
        for name, value in changes.items():
            values[self._index[name]] = value
        return NlpParameters(self.names, values)

    @property
    def model(self) -> np.ndarray:
        """The model's parameter vector (`dynamics.PARAMETERS`)."""
        return self._values[:len(PARAMETERS)]

    def pack(self) -> np.ndarray:
        """The whole vector, in the NLP's order (read-only)."""
        return self._values

    def dm(self) -> ca.DM:
        """The vector as CasADi DM, converted once (a numpy argument is converted per call)."""
        if self._dm is None:
            self._dm = ca.DM(self._values)
        return self._dm


@dataclass
class Solution:
    """One IPOPT solve: the raw vectors and what they mean.

    ``figures`` (see `LaunchNLP.figures`) are evaluated when first asked for:
    most solves of a search only classify a count or start the next one.
    """

    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    objective: float
    success: bool
    status: str
    iterations: int
    time: float
    parameters: NlpParameters = field(repr=False)
    nlp: LaunchNLP = field(repr=False, compare=False)
    _figures: dict | None = field(default=None, repr=False, compare=False)
    #: IPOPT's own x, lam_x, lam_g (DM), handed back as they are to warm-start a solve
    start: tuple | None = field(default=None, repr=False, compare=False)

    @property
    def figures(self) -> dict:
        if self._figures is None:
            self._figures = self.nlp.figures(self.w, self.parameters)
        return self._figures

    @property
    def violation(self) -> float:
        """The scaled requirement violation at this solution (0: all met)."""
        return float(scaled_violation(self.nlp.block(self.w, "slack")))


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
        self.objective = OBJECTIVES[structure.objective]
        self.dynamics = Dynamics(structure.fidelity)
        # the supplied work W is a state only when the efficiency is wanted
        self.n_states = 3 if self.objective.figure == "efficiency" else 2
        self.parameter_names = NlpParameters.layout(structure.free)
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

    def parameters(self, model: np.ndarray, scale: np.ndarray, settings: Mapping[str, float]
                   ) -> NlpParameters:
        """The parameter vector of a solve: model parameters, design scales, settings."""
        values = np.concatenate([model, scale, [float(settings.get(n, 0.0)) for n in SETTINGS]])
        return NlpParameters(self.parameter_names, values)

    # -- the NLP ---------------------------------------------------------------
    def _step(self, mode) -> ca.Function:
        """RK4 over one shooting interval of length h, ``substeps`` steps."""
        y = ca.SX.sym("y", self.n_states)
        p, h = ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h")
        rhs, power = self.dynamics.rhs(mode), self.dynamics.power(mode)

        def f(z):
            if self.n_states == 2:
                return rhs(z, p)
            pw = power(z[:2], p)
            return ca.vertcat(rhs(z[:2], p), supplied_by({n: pw[FORCES.index(n)]
                                                          for n in FORCES}))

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
        slack = self._block("slack", len(REQUIREMENTS))
        peak = self._block("peak", 1)
        w = ca.vertcat(design, durations, *states, slack, peak)

        p_all = self.SYM.sym("p", len(self.parameter_names))
        named = {n: p_all[i] for i, n in enumerate(self.parameter_names)}
        entries = [named[n] for n in PARAMETERS]
        for j, name in enumerate(free):
            entries[PARAMETERS.index(name)] = named[f"scale.{name}"] * design[j]
        p_vec = ca.vertcat(*entries)
        p = Params(p_vec)
        st = {n: named[n] for n in SETTINGS}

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
        # each phase ends at its event, a boundary constraint
        for k, segment in enumerate(LAUNCH_SEQUENCE):
            kind, target = launch_end(segment, p.release_position)
            equal(nodes[k][STATE[kind], -1] - target)
        a_nodes = ca.vertcat(*accelerations)
        at_most(a_nodes - peak)
        at_most(-a_nodes - peak)

        v_release = -nodes[1][1, -1]
        if s.stall_from_mass:
            v_stall = stall_speed(p.uav_mass, p.gravity, p.air_density, p.reference_area,
                                  st["max_lift_coefficient"])
        else:
            v_stall = st["stall_speed"]
        rail = x0 - nodes[2][0, -1]
        mass = moving_mass(p, LAUNCH_SEQUENCE[0].mode)
        efficiency = (efficiency_of(mass * v_release**2 / 2, nodes[1][2, -1]) if ns == 3
                      else ca.DM.nan())
        figures = {"rail_length": rail, "release_speed": v_release,
                   "peak_acceleration_g": peak, "efficiency": efficiency, "stall_speed": v_stall,
                   "start_position": x0, **{n: p_vec[i] for i, n in enumerate(PARAMETERS)}}
        # requirements, each with a non-negative slack under an exact penalty; a
        # positive `tighten` moves the limit inward (the optimiser's back-off)
        for j, r in enumerate(REQUIREMENTS.values()):
            at_most(st[f"tighten.{r.name}"] - r.margin(st, figures) - slack[j])

        f = (st["objective_weight"] * self.objective.sense * self.objective.value(figures)
             / st["objective_scale"] + st["slack_weight"] * scaled_violation(
                 [slack[j] for j in range(len(REQUIREMENTS))]))
        if "cord_count" in free:  # +-1 asks for the fewest / most cords that can launch
            f += st["count_weight"] * design[free.index("cord_count")]

        # common subexpressions: RK4 stages share the forces; halves the build time
        self.nlp = {"x": w, "p": p_all, "f": f, "g": ca.cse(ca.vertcat(*g))}
        # kept as DM: a numpy argument is converted anew at every solve
        self.lbg, self.ubg = ca.DM(lbg), ca.DM(ubg)
        highest = ca.mmax(ca.fabs(a_nodes))
        out = ca.vertcat(rail, v_release, highest, efficiency, v_stall, x0, p_vec)
        self._figures = ca.Function("figures", [w, p_all], [out])

    def _solver(self, warm: bool) -> ca.Function:
        if warm not in self._solvers:
            opts = self.structure.ipopt.options(warm)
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
        ns = self.n_states
        for k, segment in enumerate(LAUNCH_SEQUENCE):
            blk = self._blocks[f"X{k}"]
            for kind, sign in one_way(segment).items():
                rows = np.arange(blk.start + STATE[kind], blk.stop, ns)
                (lbx if sign > 0 else ubx)[rows] = 0.0
        lbx[self._blocks["slack"]] = 0.0
        lbx[self._blocks["peak"]] = 0.0
        lbx.setflags(write=False), ubx.setflags(write=False)  # shared between solves
        return Bounds(lbx, ubx, ca.DM(lbx), ca.DM(ubx))

    def solve(self, parameters: NlpParameters, bounds: Bounds, w0,
              lam: tuple | None = None) -> Solution:
        """Solve from ``w0``; with multipliers ``lam`` it is a warm start."""
        solver = self._solver(warm=lam is not None)
        args = {"x0": w0, "p": parameters.dm(), "lbx": bounds.lower_dm,
                "ubx": bounds.upper_dm, "lbg": self.lbg, "ubg": self.ubg}
        if lam is not None:
            args.update(lam_x0=lam[0], lam_g0=lam[1])
        t0 = time.perf_counter()
        out = solver(**args)
        elapsed = time.perf_counter() - t0
        interrupts.check()  # a signal during the solve: whatever IPOPT made of it
        stats = solver.stats()
        w = np.clip(np.asarray(out["x"]).ravel(), bounds.lower, bounds.upper)
        return Solution(w, np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel(),
                        float(out["f"]), bool(stats["success"]), stats["return_status"],
                        int(stats["iter_count"]), elapsed, parameters, self,
                        start=(out["x"], out["lam_x"], out["lam_g"]))

    def figures(self, w: np.ndarray, parameters: NlpParameters) -> dict:
        """The launch's figures at ``w`` (see `vocabulary`), with ``parameters`` (a vector).

        ``peak_acceleration_g`` is the largest |a| on the nodes while the UAV
        is aboard.
        """
        out = np.asarray(self._figures(w, parameters.dm())).ravel()
        names = ("rail_length", "release_speed", "peak_acceleration_g", "efficiency",
                 "stall_speed", "start_position")
        figures = dict(zip(names, map(float, out[:6])))
        figures["parameters"] = out[6:]
        figures.update(zip(PARAMETERS, map(float, out[6:])))
        return figures

    def initial_guess(self, trajectory, p: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """A decision vector sampled from a simulated launch (or a crude one)."""
        w = np.zeros(self._size)
        w[self._blocks["design"]] = [p[PARAMETERS.index(n)] / c
                                     for n, c in zip(self.structure.free, scale)]
        supplied = (supplied_by({n: trajectory.work[:, FORCES.index(n)] for n in FORCES})
                    if trajectory is not None else None)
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
