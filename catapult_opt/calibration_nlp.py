"""The calibration NLP: multiple-shooting least squares over launch records.

Each run's launch phases (`phases.LAUNCH_SEQUENCE`, as far as its record
reaches) are shot through the record's own sample times: the nodes of a
phase are its start, every sample assigned to it and its end, the event
`phases.launch_end` gives it (x = 0, x = release position, v = 0) at a free
time.  Gaps longer than the RK4 step allows are cut into several intervals.
The states at the samples give the predicted channels (`records`): travel
``x0 - x``, speed ``-v`` and acceleration ``-x''`` from the same
`dynamics.Dynamics` right-hand side as the simulation.

The fitted keys ``theta`` enter each run's model parameters affinely,
``p_r = p_r0 + J_r (theta - theta_0)`` (`calibration` checks that the
model is linear in them); theta is scaled onto order one.  The objective is
half the sum of squares of the weighted residuals ``(predicted - measured)
/ sigma``; IPOPT gets the Gauss-Newton Hessian ``J_e' J_e`` (the residuals'
Jacobian, constraint curvature left out).  The NLP is built once per
`Structure` (fidelity, fitted count, per run the samples per phase, the
intervals per gap, the channels, the RK4 steps); the records, the weights
and the model parameters are its parameters.

A phase end may pass a sample of its phase (a gap of negative length, the
mode's expression continued over it); `calibration` then assigns the
samples anew and solves again, so that the answer uses every sample in the
mode it was taken in.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from . import interrupts
from .dynamics import PARAMETERS, Dynamics, Params, start_position
from .phases import LAUNCH_SEQUENCE, STATE, launch_end
from .settings import FitSettings

#: shortest phase the NLP allows, s
MIN_PHASE = 1e-4


@dataclass(frozen=True)
class RunPlan:
    """The shape of one run in the NLP.

    Attributes
    ----------
    samples : tuple of int
        Samples in each phase it reaches (1 to 3 phases).
    pieces : tuple of tuple of int
        Per phase, the shooting intervals of each gap between its nodes
        (start, samples, end): ``samples + 1`` gaps.
    channels : tuple of str
        The channels the record carries, in `records.CHANNELS` order.
    substeps : int
        RK4 steps per interval.
    """

    samples: tuple
    pieces: tuple
    channels: tuple
    substeps: int

    @property
    def phases(self) -> int:
        return len(self.samples)


@dataclass(frozen=True)
class Structure:
    """What fixes the NLP's shape."""

    fidelity: str
    fitted: int
    runs: tuple
    settings: FitSettings = field(default_factory=FitSettings)


def channel_values(x, v, a, x0) -> dict:
    """The channels, as measured along the launch, from the model's x, v, x''."""
    return {"position": x0 - x, "speed": -v, "acceleration": -a}


class CalibrationNLP:
    """The least-squares NLP of one `Structure`, with its IPOPT solver."""

    SYM = ca.MX

    def __init__(self, structure: Structure):
        t0 = time.perf_counter()
        self.structure = structure
        self.dynamics = Dynamics(structure.fidelity)
        self._size = 0
        self._blocks: dict = {}
        self._params: list = []
        self._variables: list = []
        self._pindex: dict = {}
        self._build()
        self.build_time = time.perf_counter() - t0

    # -- layout ----------------------------------------------------------------------
    def _var(self, name: str, n: int) -> ca.SX:
        self._blocks[name] = slice(self._size, self._size + n)
        self._size += n
        sym = self.SYM.sym(name, n)
        self._variables.append(sym)
        return sym

    def _par(self, name: str, n: int) -> ca.SX:
        start = sum(int(s.numel()) for s in self._params)
        self._pindex[name] = slice(start, start + n)
        sym = self.SYM.sym(name, n)
        self._params.append(sym)
        return sym

    @property
    def size(self) -> int:
        """Length of the decision vector."""
        return self._size

    @property
    def blocks(self) -> dict:
        """Name -> slice of the decision vector: ``u``, ``tau.<run>``, ``X.<run>.<phase>``."""
        return dict(self._blocks)

    def block(self, w, name: str) -> np.ndarray:
        return np.asarray(w).ravel()[self._blocks[name]]

    def pack(self, values: dict) -> ca.DM:
        """The parameter vector from arrays by name (see `_build` for the names)."""
        out = np.zeros(sum(int(s.numel()) for s in self._params))
        for name, where in self._pindex.items():
            out[where] = np.ravel(values[name])
        return ca.DM(out)

    def _step(self, mode, substeps: int) -> ca.Function:
        y, p, h = ca.SX.sym("y", 2), ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h")
        rhs = self.dynamics.rhs(mode)
        z, dt = y, h / substeps
        for _ in range(substeps):
            k1 = rhs(z, p)
            k2 = rhs(z + dt / 2 * k1, p)
            k3 = rhs(z + dt / 2 * k2, p)
            k4 = rhs(z + dt * k3, p)
            z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return ca.Function("rk4", [y, p, h], [z])

    # -- the NLP -------------------------------------------------------------------------
    def _build(self) -> None:
        s = self.structure
        u = self._var("u", s.fitted)
        scale, theta0 = self._par("scale", s.fitted), self._par("theta0", s.fitted)
        theta = scale * u
        g_eq, g_in, residuals, predictions = [], [], [], []
        self.residual_layout = []  # (run, channel, count), in the order of the residuals
        for r, plan in enumerate(s.runs):
            p0 = self._par(f"p0.{r}", len(PARAMETERS))
            jac = ca.reshape(self._par(f"J.{r}", len(PARAMETERS) * s.fitted),
                             len(PARAMETERS), s.fitted)
            p = p0 + ca.mtimes(jac, theta - theta0)
            x0 = start_position(Params(p), s.fidelity)
            taus = self._var(f"tau.{r}", plan.phases)
            weights = self._par(f"weight.{r}", len(plan.channels))
            start, t_start = ca.vertcat(x0, 0), 0.0
            run_pred = {c: [] for c in plan.channels}
            for k in range(plan.phases):
                interrupts.check()  # building a record of thousands of samples takes a second
                segment = LAUNCH_SEQUENCE[k]
                m = plan.samples[k]
                times = self._par(f"t.{r}.{k}", m)
                points = [t_start] + [times[j] for j in range(m)] + [taus[k]]
                nodes_t, sample_at = [], []
                for gap, n in enumerate(plan.pieces[k]):
                    a, b = points[gap], points[gap + 1]
                    nodes_t += [a + (b - a) * (j + 1) / n for j in range(n)]
                    if gap < m:
                        sample_at.append(len(nodes_t) - 1)
                nodes = ca.reshape(self._var(f"X.{r}.{k}", 2 * len(nodes_t)), 2, -1)
                before = ca.horzcat(start, nodes[:, :-1])
                steps = ca.vertcat(*[nodes_t[0] - t_start] + [nodes_t[i] - nodes_t[i - 1]
                                                              for i in range(1, len(nodes_t))])
                # the model parameters are one input shared by every interval
                step = self._step(segment.mode, plan.substeps).map(
                    "shoot", "serial", len(nodes_t), [1], [])
                shot = step(before, p, steps.T)
                g_eq.append(ca.vec(shot - nodes))
                kind, target = launch_end(segment, Params(p).release_position)
                g_eq.append(nodes[STATE[kind], -1] - target)
                g_in.append(taus[k] - (t_start if k else 0.0))
                if m:
                    ys = nodes[:, sample_at]
                    acc = self.dynamics.rhs(segment.mode).map("rhs", "serial", m, [1], [])(
                        ys, p)[1, :]
                    values = channel_values(ys[0, :], ys[1, :], acc, x0)
                    for c in plan.channels:
                        run_pred[c].append(ca.vec(values[c]))
                start, t_start = nodes[:, -1], taus[k]
            for i, c in enumerate(plan.channels):
                count = sum(plan.samples)
                measured = self._par(f"y.{r}.{c}", count)
                predicted = ca.vertcat(*run_pred[c]) if count else self.SYM(0, 1)
                predictions.append(predicted)
                residuals.append((predicted - measured) * weights[i])
                self.residual_layout.append((r, c, count))
        w = ca.vertcat(*self._variables)
        pars = ca.vertcat(*self._params)
        e = ca.vertcat(*residuals)
        self.n_eq = int(ca.vertcat(*g_eq).numel())
        g = ca.vertcat(*g_eq, *g_in)
        self.lbg = ca.DM([0.0] * self.n_eq + [MIN_PHASE] * int(ca.vertcat(*g_in).numel()))
        self.ubg = ca.DM([0.0] * self.n_eq + [np.inf] * int(ca.vertcat(*g_in).numel()))
        interrupts.check()
        jac_e = ca.jacobian(e, w)
        sigma, lam = self.SYM.sym("sigma"), self.SYM.sym("lam", g.numel())
        hessian = ca.Function("nlp_hess_l", [w, pars, sigma, lam],
                              [sigma * ca.triu(ca.mtimes(jac_e.T, jac_e))],
                              ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
        nlp = {"x": w, "p": pars, "f": ca.sumsqr(e) / 2, "g": g}
        self.solver = ca.nlpsol("calibration", "ipopt", nlp,
                                s.settings.ipopt_options(hessian))
        self._outputs = ca.Function("outputs", [w, pars], [e, ca.vertcat(*predictions)])
        # for the covariance, built when first asked for: one per fit, not per solve
        self._sensitivity = None
        self._sensitivity_of = (w, pars, ca.vertcat(*g_eq), jac_e)

    # -- solving ------------------------------------------------------------------------
    def solve(self, w0: np.ndarray, parameters: ca.DM, lower: np.ndarray, upper: np.ndarray
              ) -> dict:
        """Solve from ``w0``; the bounds are on the scaled fitted keys ``u``."""
        lbx, ubx = np.full(self._size, -np.inf), np.full(self._size, np.inf)
        lbx[self._blocks["u"]], ubx[self._blocks["u"]] = lower, upper
        t0 = time.perf_counter()
        with interrupts.solving():  # a signal ends the solve, whatever IPOPT makes of it
            out = self.solver(x0=w0, p=parameters, lbx=lbx, ubx=ubx, lbg=self.lbg,
                              ubg=self.ubg)
        stats = self.solver.stats()
        w = np.asarray(out["x"]).ravel()
        u = self._blocks["u"]
        w[u] = np.clip(w[u], lower, upper)  # IPOPT relaxes the bounds by a hair
        e, predicted = (np.asarray(v).ravel() for v in self._outputs(w, parameters))
        return {"w": w, "success": bool(stats["success"]), "status": stats["return_status"],
                "iterations": int(stats["iter_count"]), "time": time.perf_counter() - t0,
                "residuals": e, "predicted": predicted}

    def reduced_jacobian(self, w: np.ndarray, parameters: ca.DM, free: np.ndarray
                         ) -> np.ndarray:
        """d(weighted residuals)/du along the constraints, for the free entries of u.

        The equality constraints fix every other variable (node states, phase
        ends) given u: with G = [G_u, G_z], dz/du = -G_z^-1 G_u, and the
        residuals' total derivative is J_u + J_z dz/du.
        """
        if self._sensitivity is None:
            w_sym, pars, g_eq, jac_e = self._sensitivity_of
            self._sensitivity = ca.Function("sensitivity", [w_sym, pars],
                                            [ca.jacobian(g_eq, w_sym), jac_e])
        jac_g, jac_e = self._sensitivity(w, parameters)
        u = np.arange(self._blocks["u"].start, self._blocks["u"].stop)[free]
        z = np.setdiff1d(np.arange(self._size), np.arange(self._blocks["u"].start,
                                                           self._blocks["u"].stop))
        g_z, g_u = jac_g[:, z.tolist()], jac_g[:, u.tolist()]
        dz = -ca.solve(g_z, ca.densify(g_u), "csparse")
        total = jac_e[:, u.tolist()] + ca.mtimes(jac_e[:, z.tolist()], dz)
        return np.asarray(ca.densify(total))
