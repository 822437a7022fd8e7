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
objective, grid, scenarios); every number, the hardware, the bounds and the
requirements included, is passed at solve time in its `NlpParameters`.

A robust design stacks one copy of the phase sequence per scenario (the
nominal problem first), each with its own parameters, durations, nodes,
slacks and peak, all sharing the design variables; every requirement holds
in every scenario.  The objective reads the nominal scenario, or the worst
one through an epigraph variable.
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
from .vocabulary import CHANGE, CORE_REQUIREMENTS, OBJECTIVES, REQUIREMENTS, scaled_violation

#: the numbers of an NLP beside the model parameters and the design scales: per scenario ...
CASE_SETTINGS = ("max_acceleration", "stall_margin", "stall_speed", "max_lift_coefficient",
                 "max_rail_length", *(f"tighten.{name}" for name in REQUIREMENTS),
                 "max_rope_tension", "max_trolley_deceleration")
#: ... and shared by all scenarios
SHARED_SETTINGS = ("objective_scale", "objective_weight", "slack_weight", "count_weight",
                   "anchor")
SETTINGS = (*CASE_SETTINGS[:5], *SHARED_SETTINGS, *CASE_SETTINGS[5:])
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
    scenarios : int
        Copies of the launch, the nominal one first (1: no robust design).
    worst : bool
        The objective is the worst over the scenarios (epigraph form), not the
        nominal scenario's.
    requirements : tuple of str
        The requirements the NLP holds (`vocabulary.REQUIREMENTS`): the core
        ones, and the optional ones the problem sets.
    anchor : str or None
        With the objective ``minimise change``: the free parameter whose
        distance from the setting ``anchor`` (SI) is minimised.
    """

    fidelity: str
    free: tuple[str, ...]
    objective: str
    stall_from_mass: bool
    grid: ShootingGrid
    ipopt: IpoptSettings = field(default_factory=IpoptSettings)
    scenarios: int = 1
    worst: bool = False
    requirements: tuple[str, ...] = CORE_REQUIREMENTS
    anchor: str | None = None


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
    def layout(cls, free: tuple[str, ...], scenarios: int = 1) -> tuple[str, ...]:
        """The names of the vector of an NLP with these free parameters, in order.

        Scenario k >= 1 has its own model parameters and requirement settings,
        named ``<name>@k``; the nominal scenario's are the plain names.
        """
        extra = [f"{n}@{k}" for k in range(1, scenarios) for n in (*PARAMETERS, *CASE_SETTINGS)]
        return (*PARAMETERS, *(f"scale.{n}" for n in free), *SETTINGS, *extra)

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
        """The nominal scenario's model parameter vector (`dynamics.PARAMETERS`)."""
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
        """The scaled requirement violation at this solution, summed over scenarios (0: met)."""
        names = self.nlp.structure.requirements
        return float(sum(scaled_violation(row, names) for row in self.nlp.slacks(self.w)))


@dataclass(frozen=True)
class Bounds:
    """Bounds on the decision vector, as numpy arrays and as CasADi DM (for IPOPT)."""

    lower: np.ndarray
    upper: np.ndarray
    lower_dm: ca.DM
    upper_dm: ca.DM


def suffix(k: int) -> str:
    """The name suffix of scenario ``k``'s blocks and parameters ("" for the nominal one)."""
    return "" if k == 0 else f"@{k}"


#: nlpsol's options for derivative functions, and the functions a solver made for them
_DERIVATIVES = {"grad_f": "nlp_grad_f", "jac_g": "nlp_jac_g", "hess_lag": "nlp_hess_l"}


class LaunchNLP:
    """The multiple-shooting NLP of one `Structure`, with IPOPT solvers."""

    SYM = ca.SX

    def __init__(self, structure: Structure):
        t0 = time.perf_counter()
        self._describe(structure)
        self._blocks: dict[str, slice] = {}
        self._size = 0
        self._build()
        self._lagrangian: ca.Function | None = None
        self._solver(warm=False)
        self.build_time = time.perf_counter() - t0

    def _describe(self, structure: Structure, library: str | None = None) -> None:
        """What a built and a compiled NLP share: the structure and what follows from it."""
        self.structure = structure
        self.objective = (CHANGE if structure.objective == CHANGE.text
                          else OBJECTIVES[structure.objective])
        self.dynamics = Dynamics(structure.fidelity)
        # the supplied work W is a state only when the efficiency is wanted
        self.n_states = 3 if self.objective.figure == "efficiency" else 2
        self.parameter_names = NlpParameters.layout(structure.free, structure.scenarios)
        self._library = library  # compiled code, when loaded from `nlp_cache`
        self._solvers: dict[bool, ca.Function] = {}
        self._bounds: dict[tuple, Bounds] = {}

    # -- layout ----------------------------------------------------------------
    def _block(self, name: str, n: int) -> ca.SX:
        self._blocks[name] = slice(self._size, self._size + n)
        self._size += n
        return self.SYM.sym(name, n)

    def block(self, w: np.ndarray, name: str) -> np.ndarray:
        """The part of a decision vector ``w`` named ``name`` (``slack@1``: scenario 1's)."""
        return np.asarray(w).ravel()[self._blocks[name]]

    def nodes(self, w: np.ndarray, phase: int, scenario: int = 0) -> np.ndarray:
        """States ``[x, v(, W)]`` (n_states x N+1) of phase 0, 1 or 2 of a scenario."""
        return self.block(w, f"X{phase}{suffix(scenario)}").reshape(-1, self.n_states).T

    def slacks(self, w: np.ndarray) -> np.ndarray:
        """Every scenario's requirement slacks, in `REQUIREMENTS` order, one row each."""
        return np.array([self.block(w, f"slack{suffix(k)}")
                         for k in range(self.structure.scenarios)])

    def parameters(self, models, scale: np.ndarray, settings) -> NlpParameters:
        """The parameter vector of a solve.

        Parameters
        ----------
        models : numpy.ndarray or list of numpy.ndarray
            The model parameters of each scenario (one vector: one scenario).
        scale : numpy.ndarray
            The design variables' scales.
        settings : dict or list of dict
            Settings by name (`SETTINGS`): the shared ones from the first, each
            scenario's requirement settings from its own.
        """
        models = [models] if isinstance(models, np.ndarray) and models.ndim == 1 else models
        settings = [settings] if isinstance(settings, Mapping) else list(settings)
        values = [*models[0], *scale, *(float(settings[0].get(n, 0.0)) for n in SETTINGS)]
        for model, case in zip(models[1:], settings[1:]):
            values += [*model, *(float(case.get(n, 0.0)) for n in CASE_SETTINGS)]
        return NlpParameters(self.parameter_names, np.array(values))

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
        design = self._block("design", len(s.free))
        p_all = self.SYM.sym("p", len(self.parameter_names))
        named = {n: p_all[i] for i, n in enumerate(self.parameter_names)}
        g, lbg, ubg = [], [], []

        def equal(expr, value=0.0):
            g.append(expr)
            n = expr.numel()
            lbg.extend([value] * n), ubg.extend([value] * n)

        def at_most(expr, value=0.0):
            g.append(expr)
            n = expr.numel()
            lbg.extend([-np.inf] * n), ubg.extend([value] * n)

        steps = [self._step(segment.mode).map(n)
                 for segment, n in zip(LAUNCH_SEQUENCE, s.grid.intervals)]
        cases, decisions, penalty = [], [design], 0
        for k in range(s.scenarios):
            interrupts.check()  # a robust NLP of many scenarios takes seconds to build
            entries = [named[n + suffix(k)] for n in PARAMETERS]
            for j, name in enumerate(s.free):
                entries[PARAMETERS.index(name)] = named[f"scale.{name}"] * design[j]
            st = {n: named[n + suffix(k)] for n in CASE_SETTINGS}
            figures, blocks, slack = self._scenario(k, ca.vertcat(*entries), st, steps,
                                                    equal, at_most)
            decisions += blocks
            cases.append(figures)
            penalty += scaled_violation([slack[j] for j in range(slack.numel())],
                                        s.requirements)

        objective = self.objective
        if s.anchor is not None:
            j = s.free.index(s.anchor)
            for figures in cases:
                figures["change"] = (design[j] - named["anchor"] / named[f"scale.{s.anchor}"])**2
        if s.worst:  # epigraph: minimise t with sense * value <= t in every scenario
            t = self._block("epigraph", 1)
            decisions.append(t)
            for figures in cases:
                at_most(objective.sense * objective.value(figures) - t)
            measure = t
        else:
            measure = objective.sense * objective.value(cases[0])
        f = (named["objective_weight"] * measure / named["objective_scale"]
             + named["slack_weight"] * penalty)
        if "cord_count" in s.free:  # +-1 asks for the fewest / most cords that can launch
            f += named["count_weight"] * design[s.free.index("cord_count")]

        # common subexpressions: RK4 stages share the forces; halves the build time
        self.nlp = {"x": ca.vertcat(*decisions), "p": p_all, "f": f,
                    "g": ca.cse(ca.vertcat(*g))}
        # kept as DM: a numpy argument is converted anew at every solve
        self.lbg, self.ubg = ca.DM(lbg), ca.DM(ubg)
        out = ca.vertcat(*(ca.vertcat(c["rail_length"], c["release_speed"], c["highest"],
                                      c["efficiency"], c["stall_speed"], c["start_position"],
                                      c["parameters"]) for c in cases))
        self._figures = ca.Function("figures", [self.nlp["x"], p_all], [out])

    def _scenario(self, k: int, p_vec, st: dict, steps, equal, at_most):
        """One scenario's launch: its blocks, constraints and figures (symbolic)."""
        s, ns, sfx = self.structure, self.n_states, suffix(k)
        durations = self._block(f"durations{sfx}", 3)
        states = [self._block(f"X{j}{sfx}", ns * (n + 1))
                  for j, n in enumerate(s.grid.intervals)]
        slack = self._block(f"slack{sfx}", len(s.requirements))
        peak = self._block(f"peak{sfx}", 1)
        p = Params(p_vec)
        x0 = start_position(p, s.fidelity)
        nodes = [ca.reshape(x, ns, -1) for x in states]
        equal(nodes[0][:, 0] - ca.vertcat(x0, ca.DM.zeros(ns - 1)))
        accelerations = []
        for j, (segment, n) in enumerate(zip(LAUNCH_SEQUENCE, s.grid.intervals)):
            xs = nodes[j]
            h = durations[j] / n
            equal(ca.vec(steps[j](xs[:, :-1], ca.repmat(p_vec, 1, n), h) - xs[:, 1:]))
            if j > 0:
                equal(xs[:, 0] - nodes[j - 1][:, -1])
            if segment.mode.aboard:
                a = self.dynamics.rhs(segment.mode).map(n + 1)(xs[:2, :], ca.repmat(p_vec, 1,
                                                                                  n + 1))[1, :]
                accelerations.append(ca.vec(a) / p.gravity)
        # each phase ends at its event, a boundary constraint
        for j, segment in enumerate(LAUNCH_SEQUENCE):
            kind, target = launch_end(segment, p.release_position)
            equal(nodes[j][STATE[kind], -1] - target)
        a_nodes = ca.vertcat(*accelerations)
        at_most(a_nodes - peak)
        at_most(-a_nodes - peak)

        v_release = -nodes[1][1, -1]
        if s.stall_from_mass:
            v_stall = stall_speed(p.uav_mass, p.gravity, p.air_density, p.reference_area,
                                  st["max_lift_coefficient"])
        else:
            v_stall = st["stall_speed"]
        mass = moving_mass(p, LAUNCH_SEQUENCE[0].mode)
        efficiency = (efficiency_of(mass * v_release**2 / 2, nodes[1][2, -1]) if ns == 3
                      else ca.DM.nan())
        figures = {"rail_length": x0 - nodes[2][0, -1], "release_speed": v_release,
                   "peak_acceleration_g": peak, "efficiency": efficiency,
                   "stall_speed": v_stall, "start_position": x0,
                   **{n: p_vec[i] for i, n in enumerate(PARAMETERS)}}
        if "rope_tension" in s.requirements:  # at every node: the start, (3) are nodes
            figures["peak_rope_tension"] = ca.vertcat(*(
                self.dynamics.loads(segment.mode).map(n + 1)(
                    xs[:2, :], ca.repmat(p_vec, 1, n + 1))[1, :].T
                for segment, n, xs in zip(LAUNCH_SEQUENCE, s.grid.intervals, nodes)))
        if "trolley_deceleration" in s.requirements:  # braking's nodes, to (3)
            n = s.grid.intervals[2]
            a = self.dynamics.rhs(LAUNCH_SEQUENCE[2].mode).map(n + 1)(
                nodes[2][:2, :], ca.repmat(p_vec, 1, n + 1))[1, :]
            figures["peak_trolley_deceleration_g"] = ca.fabs(a.T) / p.gravity
        # requirements, each with a non-negative slack under an exact penalty; a
        # positive `tighten` moves the limit inward (the optimiser's back-off)
        for j, name in enumerate(s.requirements):
            r = REQUIREMENTS[name]
            at_most(st[f"tighten.{r.name}"] - r.margin(st, figures) - slack[j])
        figures.update(highest=ca.mmax(ca.fabs(a_nodes)), parameters=p_vec)
        return figures, [durations, *states, slack, peak], slack

    def lagrangian_function(self) -> ca.Function:
        """``(w, lam_g, p) -> dL/dp`` with L = f + lam_g' g, built on first use."""
        if self._lagrangian is None:
            lam = self.SYM.sym("lam_g", self.nlp["g"].numel())
            lagrangian = self.nlp["f"] + ca.dot(lam, self.nlp["g"])
            self._lagrangian = ca.Function("dLdp", [self.nlp["x"], lam, self.nlp["p"]],
                                           [ca.gradient(lagrangian, self.nlp["p"])])
        return self._lagrangian

    def lagrangian_gradient(self, sol: Solution) -> NlpParameters:
        """dL/dp at a solution, L = f + lam_g' g: each parameter's effect on the optimum.

        By the envelope theorem this is the derivative of the optimal objective
        (in the NLP's scaling) with respect to each parameter, the active set
        held.
        """
        out = self.lagrangian_function()(sol.w, sol.lam_g, sol.parameters.dm())
        return NlpParameters(self.parameter_names, np.asarray(out).ravel())

    def _solver(self, warm: bool) -> ca.Function:
        """IPOPT with the cold- or the warm-start options, set up on first use."""
        if warm not in self._solvers:
            opts = dict(self.structure.ipopt.options(warm))
            other = self._solvers.get(not warm)
            if other is not None and self._library is None:
                # the same derivatives: generating them is most of a solver's set-up
                # (0.32 s of 0.39 s on robust_min_rail), so the second one reuses them
                opts.update({option: other.get_function(name)
                             for option, name in _DERIVATIVES.items()})
            self._solvers[warm] = ca.nlpsol("launch", "ipopt", self._library or self.nlp, opts)
        return self._solvers[warm]

    # -- a compiled NLP (`nlp_cache`) ---------------------------------------------
    @property
    def is_compiled(self) -> bool:
        """Whether this NLP runs compiled code loaded from `nlp_cache`."""
        return self._library is not None

    def layout(self) -> dict:
        """What an NLP loaded from compiled code needs besides the code: its layout."""
        return {"blocks": {k: [v.start, v.stop] for k, v in self._blocks.items()},
                "size": self._size, "lbg": np.asarray(self.lbg).ravel().tolist(),
                "ubg": np.asarray(self.ubg).ravel().tolist()}

    @classmethod
    def compiled(cls, structure: Structure, library: str, layout: dict) -> LaunchNLP:
        """The NLP of ``structure`` from a compiled library and its layout, built nothing."""
        t0 = time.perf_counter()
        nlp = cls.__new__(cls)
        nlp._describe(structure, library)
        nlp._blocks = {k: slice(a, b) for k, (a, b) in layout["blocks"].items()}
        nlp._size = int(layout["size"])
        nlp.lbg, nlp.ubg = ca.DM(layout["lbg"]), ca.DM(layout["ubg"])
        nlp.nlp = None
        nlp._figures = ca.external("figures", library)
        nlp._lagrangian = ca.external("dLdp", library)
        constraints = ca.external("nlp_g", library)
        fits = (constraints.size_in(0) == (nlp._size, 1)
                and constraints.size_in(1) == (len(nlp.parameter_names), 1)
                and constraints.size_out(0) == (nlp.lbg.numel(), 1) == (nlp.ubg.numel(), 1)
                and all(0 <= b.start <= b.stop <= nlp._size for b in nlp._blocks.values()))
        if not fits:
            raise ValueError(f"the layout does not fit the library {library}")
        nlp._solver(warm=False)
        nlp.build_time = time.perf_counter() - t0
        return nlp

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
        ns = self.n_states
        for k in range(self.structure.scenarios):
            sfx = suffix(k)
            lbx[self._blocks[f"durations{sfx}"]] = 1e-4
            for j, segment in enumerate(LAUNCH_SEQUENCE):
                blk = self._blocks[f"X{j}{sfx}"]
                for kind, sign in one_way(segment).items():
                    rows = np.arange(blk.start + STATE[kind], blk.stop, ns)
                    (lbx if sign > 0 else ubx)[rows] = 0.0
            lbx[self._blocks[f"slack{sfx}"]] = 0.0
            lbx[self._blocks[f"peak{sfx}"]] = 0.0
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
        with interrupts.solving():  # a signal ends the solve, whatever IPOPT makes of it
            out = solver(**args)
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        w = np.clip(np.asarray(out["x"]).ravel(), bounds.lower, bounds.upper)
        return Solution(w, np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel(),
                        float(out["f"]), bool(stats["success"]), stats["return_status"],
                        int(stats["iter_count"]), elapsed, parameters, self,
                        start=(out["x"], out["lam_x"], out["lam_g"]))

    def figures(self, w: np.ndarray, parameters: NlpParameters) -> dict:
        """The launch's figures at ``w`` (see `vocabulary`): the nominal scenario's.

        ``peak_acceleration_g`` is the largest |a| on the nodes while the UAV
        is aboard.  ``scenarios`` lists every scenario's figures (the nominal
        one first) and ``rail_length_needed`` is the longest of their rails,
        the rail the design needs.
        """
        out = np.asarray(self._figures(w, parameters.dm())).ravel()
        names = ("rail_length", "release_speed", "peak_acceleration_g", "efficiency",
                 "stall_speed", "start_position")
        width = len(names) + len(PARAMETERS)
        cases = []
        for k in range(self.structure.scenarios):
            row = out[k * width:(k + 1) * width]
            figures = dict(zip(names, map(float, row[:len(names)])))
            figures["parameters"] = row[len(names):]
            figures.update(zip(PARAMETERS, map(float, row[len(names):])))
            cases.append(figures)
        if self.structure.anchor is not None:
            name = self.structure.anchor
            change = ((cases[0][name] - parameters["anchor"]) / parameters[f"scale.{name}"])**2
            for figures in cases:
                figures["change"] = change
        nominal = dict(cases[0])
        nominal["scenarios"] = cases
        nominal["rail_length_needed"] = max(c["rail_length"] for c in cases)
        return nominal

    def initial_guess(self, trajectories, models, scale: np.ndarray) -> np.ndarray:
        """A decision vector sampled from simulated launches (or crude ones), per scenario.

        ``trajectories`` and ``models`` hold one entry per scenario (a single
        trajectory and vector: one scenario); a trajectory may be None.
        """
        if not isinstance(trajectories, (list, tuple)):
            trajectories, models = [trajectories], [models]
        w = np.zeros(self._size)
        w[self._blocks["design"]] = [models[0][PARAMETERS.index(n)] / c
                                     for n, c in zip(self.structure.free, scale)]
        for k, (trajectory, p) in enumerate(zip(trajectories, models)):
            self._guess_scenario(w, suffix(k), trajectory, p)
        if self.structure.worst:
            w[self._blocks["epigraph"]] = 0.0
        return w

    def _guess_scenario(self, w: np.ndarray, sfx: str, trajectory, p: np.ndarray) -> None:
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
            w[self._blocks[f"X{k}{sfx}"]] = xs[:self.n_states].T.ravel()
        w[self._blocks[f"durations{sfx}"]] = durations
        peak = max(float(np.max(np.abs(trajectory.a[trajectory.aboard]))) / trajectory.gravity
                   if trajectory is not None and trajectory.aboard.any() else 5.0, 1e-3)
        w[self._blocks[f"peak{sfx}"]] = peak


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
