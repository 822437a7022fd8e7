"""Event-driven simulation of a launch, from the safety pin to rest.

Each segment of constant `Mode` is integrated by CVODES (SUNDIALS, Adams, through
CasADi) on a time-scaled copy of the mode's right-hand side, so that the
duration is a parameter.  Events are bracketed on a fine output grid and
then located by Newton's method on that duration.  The work of every force
is integrated alongside the motion as a quadrature, so the energy audit is
exact up to the integrator's tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from . import interrupts
from .dynamics import FORCES, INDEX, LOADS, PARAMETERS, Dynamics, Params, start_position
from .limits import MAX_SWINGS
from .phases import (
    BRAKING,
    INERTIAL_RUN,
    LAUNCH,
    POWER_STROKE,
    Segment,
    after_position_event,
    after_turning_point,
)
from .settings import SimulationSettings


@dataclass
class Trajectory:
    """A simulated launch, sampled on the output grid and at every event.

    Attributes
    ----------
    t, x, v, a : numpy.ndarray
        Time (s), position (m), velocity (m/s), acceleration (m/s^2).
    phase : list of str
        Phase name of each sample.  At an event the sample appears twice,
        once at the end of a phase and once at the start of the next.
    work : numpy.ndarray
        Work in J done on the trolley since t = 0 by each force of
        `dynamics.FORCES` (one column each).
    aboard : numpy.ndarray of bool
        The UAV is still on the trolley.
    events : list of dict
        ``{"t", "x", "v", "kind", "phase"}`` for each event, in order.
    failure : str or None
        Why the launch ended early, if it did (before the farthest point (3)).
    unrested : str or None
        Why the trolley did not come to rest after the farthest point, if it
        did not: no friction to damp the oscillation, ``max_time`` or
        `limits.MAX_SWINGS` reached.  Every requirement is fixed by then (see
        `verify`), so this is not a failure of the launch.
    start_position : float
        x0 in m.
    gravity : float
        g in m/s^2.
    peak_aboard : float
        Largest |x''| in m/s^2 while the UAV is aboard, local maxima refined
        between samples.
    parameters : numpy.ndarray
        The parameter vector simulated.
    modes : list of Mode
        The `dynamics.Mode` each sample was integrated in.
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    phase: list[str]
    work: np.ndarray
    aboard: np.ndarray
    events: list[dict] = field(default_factory=list)
    failure: str | None = None
    start_position: float = 0.0
    gravity: float = 9.81
    peak_aboard: float = float("nan")
    parameters: np.ndarray | None = field(default=None, repr=False)
    modes: list = field(default_factory=list)
    _dynamics: Dynamics | None = field(default=None, repr=False)
    _loads: dict | None = field(default=None, repr=False)
    unrested: str | None = None

    def event(self, kind: str) -> dict | None:
        """The first event of a kind (``"release"``, ``"farthest"``, ``"rest"``, ...)."""
        return next((e for e in self.events if e["kind"] == kind), None)

    def loads(self) -> dict[str, np.ndarray]:
        """Each load of `dynamics.LOADS` at every sample, from the sample's own mode."""
        if self._loads is None:
            values = np.full((len(LOADS), len(self.t)), np.nan)
            y = np.vstack([self.x, self.v])
            for mode in set(self.modes):
                rows = np.array([m == mode for m in self.modes])
                values[:, rows] = self._dynamics.rhs_at(mode, y[:, rows], self.parameters,
                                                        what="loads")
            self._loads = dict(zip(LOADS, values))
        return self._loads


#: s; a Newton correction of an event time shorter than this is a Taylor step
TAYLOR_STEP = 1e-7
#: output steps per integrator call, at most; after an event the scan covers a little
#: more than the same segment took last time, so that it does not integrate far into
#: the next segment's stretch, where the mode's expression may diverge (the cords of a
#: stiff oscillation pushing the wrong way)
CHUNK = 50
_FRICTION = INDEX["friction"]


class Simulator:
    """Simulates launches of one fidelity; integrators are built once per mode.

    Parameters
    ----------
    fidelity : str
        Model fidelity, see `dynamics.fidelity_name`.
    settings : SimulationSettings
        Output step (also the bracket width for events), CVODES tolerance and
        the simulated time after which a launch that has not come to rest fails.
    """

    def __init__(self, fidelity: str = "paper", settings: SimulationSettings | None = None):
        settings = settings or SimulationSettings()
        self.dynamics = Dynamics(fidelity)
        self.settings = settings
        self.step, self.tolerance, self.max_time = (settings.step, settings.tolerance,
                                                    settings.max_time)
        self.samples_per_chunk = CHUNK
        self._integrators: dict = {}
        self._dae: dict = {}

    def _problem(self, mode) -> tuple[dict, dict]:
        """The time-scaled DAE of a mode and the CVODES options."""
        if mode not in self._dae:
            y = ca.SX.sym("y", 2)
            p = ca.SX.sym("p", len(PARAMETERS))
            duration = ca.SX.sym("duration")
            dae = {"x": y, "p": ca.vertcat(p, duration),
                   "ode": duration * self.dynamics.rhs(mode)(y, p),
                   "quad": duration * self.dynamics.power(mode)(y, p)}
            # Adams with functional iteration: the launch is not stiff, and it needs
            # fewer steps than BDF and no Jacobian here
            opts = {"abstol": self.tolerance, "reltol": self.tolerance,
                    "linear_multistep_method": "adams",
                    "nonlinear_solver_iteration": "functional",
                    "max_num_steps": 20000, "disable_internal_warnings": True,
                    "show_eval_warnings": False}
            self._dae[mode] = (dae, opts)
        return self._dae[mode]

    def _integrator(self, segment: Segment, samples: int | None = None
                    ) -> tuple[ca.Function, ca.Function]:
        """The mode's integrators: a scan over ``samples`` output steps, and one step."""
        samples = samples or self.samples_per_chunk
        key = (segment.mode, samples)
        if key not in self._integrators:
            dae, opts = self._problem(segment.mode)
            grid = np.linspace(0, 1, samples + 1)[1:]
            scan = ca.integrator("scan", "cvodes", dae, 0.0, grid, opts)
            if samples == self.samples_per_chunk:
                one = ca.integrator("one", "cvodes", dae, 0.0, 1.0, opts)
            else:  # one one-step integrator per mode, kept with the longest scan
                one = self._integrator(segment)[1]
            self._integrators[key] = (scan, one)
        return self._integrators[key]

    @staticmethod
    def _indicator(event: tuple[str, float], y: np.ndarray, direction: int) -> np.ndarray:
        """Positive before the event, non-positive once it has happened."""
        kind, target = event
        if kind == "x":
            return -direction * (y[0] - target)
        return direction * y[1]

    def _locate(self, segment, event, y0, y1, p: _Parameters, span
                ) -> tuple[float, np.ndarray, np.ndarray]:
        """Time after ``y0`` (``y1`` is ``span`` s later) at which ``event`` happens.

        The cubic Hermite interpolant of the event indicator between the two
        grid points gives the first guess; Newton's method on the integrated
        state (safeguarded by bisection) then converges in one or two steps.
        A last Newton step shorter than `TAYLOR_STEP` is taken by a Taylor
        step of the state and the work instead of integrating again: its
        error, a dt^2 / 2 < 1e-12 m at 100 m/s^2, lies below the integrator's.
        Returns the time offset, the state and the work done up to it.
        """
        one = self._integrator(segment)[1]
        rhs = self.dynamics.rhs(segment.mode)
        direction = segment.mode.direction

        def slope(y):
            if event[0] == "x":  # x' = v is the state itself: no evaluation needed
                return -direction * y[1]
            return direction * float(rhs(y, p.dm)[1])

        lo, hi = 0.0, span
        h = _hermite_root(self._indicator(event, y0, direction), slope(y0),
                          self._indicator(event, y1, direction), slope(y1), span)
        for _ in range(60):
            out = one(x0=y0, p=p.over(h))
            y = np.asarray(out["xf"]).ravel()
            g = self._indicator(event, y, direction)
            if abs(g) < 1e-12 * (1 + abs(y[0])):
                break
            if g > 0:
                lo = h
            else:
                hi = h
            s = slope(y)
            newton = h - g / s if s != 0 else np.nan
            if lo < newton < hi and abs(newton - h) < TAYLOR_STEP:
                dt = newton - h
                ydot = np.asarray(rhs(y, p.dm)).ravel()
                power = np.asarray(self.dynamics.power(segment.mode)(y, p.dm)).ravel()
                return newton, y + dt * ydot, np.asarray(out["qf"]).ravel() + dt * power
            h = newton if lo < newton < hi else (lo + hi) / 2
            if hi - lo < 1e-15:
                break
        return h, y, np.asarray(out["qf"]).ravel()

    def _scan(self, segment, y, w, p: _Parameters, samples: int | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """States and work on the output grid ahead of ``y``, starting with ``y`` itself.

        ``samples`` output steps (default `CHUNK`).  Past
        an event a mode's expression no longer describes the machine and may
        diverge (a cubic cord force pushing the wrong way); if CVODES gives up
        on a whole chunk, the chunk is covered one step at a time.
        """
        samples = samples or self.samples_per_chunk
        scan, one = self._integrator(segment, samples)
        try:
            out = scan(x0=y, p=p.over(self.step * samples))
            ys, qs = np.asarray(out["xf"]), np.asarray(out["qf"])
        except RuntimeError:
            ys, qs = [y], [np.zeros(len(FORCES))]
            for _ in range(samples):
                try:
                    out = one(x0=ys[-1], p=p.over(self.step))
                except RuntimeError:
                    break
                ys.append(np.asarray(out["xf"]).ravel())
                qs.append(qs[-1] + np.asarray(out["qf"]).ravel())
            # without a single step, only the start comes back: the caller stops there
            ys, qs = np.column_stack(ys), np.column_stack(qs)
            return ys, w[:, None] + qs
        return (np.column_stack([y, ys]),
                w[:, None] + np.column_stack([np.zeros(len(FORCES)), qs]))

    def run(self, p: np.ndarray, until: str | None = None) -> Trajectory:
        """Simulate one launch from the parameter vector ``p``.

        Parameters
        ----------
        p : numpy.ndarray
            Parameter vector (see `dynamics.PARAMETERS`).
        until : str, optional
            Stop at the first event of this kind (e.g. ``"farthest"``, point (3))
            instead of at rest.
        """
        p = np.asarray(p, dtype=float)
        x0 = float(start_position(Params(p), self.dynamics.fidelity))
        release_position = float(Params(p).release_position)
        args = _Parameters(p)
        samples = _Samples()
        events: list[dict] = []
        t, y, w = 0.0, np.array([x0, 0.0]), np.zeros(len(FORCES))
        segment: Segment | None = LAUNCH
        failure = None
        drive, hold = self.dynamics.static_balance(x0, p, aboard=True)
        if drive > -hold:  # the trolley never moves: one sample at the start
            samples.add(t, y, w, LAUNCH)
            segment = None
            failure = "the cords cannot overcome friction and gravity at the start"
        # output steps each mode's last stretch took: the next stretch in that mode takes
        # about as many (an oscillation's swings shrink slowly)
        lengths: dict = {}
        run_length = swings = 0
        unrested = None
        while segment is not None:
            interrupts.check()  # between segments, whatever CVODES made of a signal
            if run_length == 0:
                chunk = _chunk_after(lengths[segment]) if segment in lengths else CHUNK
            samples.add(t, y, w, segment)
            ev = segment.events(release_position)
            grid_y, grid_w = self._scan(segment, y, w, args, chunk)
            if grid_y.shape[1] == 1:
                failure = (f"the integration fails at t = {t:.4f} s, x = {y[0]:.4f} m "
                           f"(CVODES cannot take a step in the {segment.phase})")
                break
            direction = segment.mode.direction
            crossed = [np.nonzero(self._indicator(e, grid_y, direction)[1:] <= 0)[0] for e in ev]
            fired = [(c[0], i) for i, c in enumerate(crossed) if c.size]
            k = min(c for c, _ in fired) if fired else grid_y.shape[1] - 1
            samples.extend(t + self.step * np.arange(1, k + 1), grid_y[:, 1:k + 1],
                           grid_w[:, 1:k + 1], segment)
            run_length += k
            if not fired:
                t, y, w = samples.pop()
                chunk = _chunk_after(run_length)
            if t > self.max_time:
                failure = (f"the trolley has not come to rest after {self.max_time:g} s"
                           if not segment.mode.aboard else
                           f"the UAV is not released within {self.max_time:g} s (the "
                           f"trolley is still in the {segment.phase} at x = {y[0]:.3f} m)")
                break
            if not fired:
                continue
            # locate each event that fired in this step; the earliest wins
            located = [(self._locate(segment, ev[i], grid_y[:, k], grid_y[:, k + 1], args,
                                     self.step), i)
                       for c, i in fired if c == k]
            (h, y, dw), i = min(located, key=lambda item: item[0][0])
            t, w = t + k * self.step + h, grid_w[:, k] + dw
            kind = ev[i][0]
            if kind == "v":
                y = np.array([y[0], 0.0])
            samples.add(t, y, w, segment)
            lengths[segment], run_length = run_length + 1, 0
            phase = segment.phase
            segment, labels, failure = self._next(segment, kind, y, p)
            events += [{"t": t, "x": float(y[0]), "v": float(y[1]), "kind": label,
                        "phase": phase} for label in labels]
            if until in labels:
                break
            swings += "turning point" in labels
            if segment is not None and "farthest" in labels and args.values[_FRICTION] == 0:
                unrested = ("with friction 0 nothing damps the oscillation after release "
                            "(the brake, too, acts through the friction coefficient): the "
                            "trolley never comes to rest, and the simulation ends at the "
                            "farthest point (3)")
                break
            if swings >= MAX_SWINGS:
                unrested = (f"not at rest after {swings} turning points ({t:.2f} s); the "
                            f"simulation stops there (at most {MAX_SWINGS})")
                break
        if failure is not None and any(e["kind"] == "farthest" for e in events):
            # past point (3) every requirement is fixed: the oscillation to rest is extra
            failure, unrested = None, failure.replace("the trolley has not come to rest",
                                                      "not at rest")
        trajectory, runs = samples.trajectory(self.dynamics, args, events, failure, x0)
        trajectory.unrested = unrested
        trajectory.peak_aboard = self._peak_aboard(trajectory, runs, samples.run_segments, args)
        interrupts.check()
        return trajectory

    def _peak_aboard(self, tr: Trajectory, runs: np.ndarray, segments: list[Segment],
                     p: _Parameters) -> float:
        """Largest |x''| in m/s^2 while the UAV is aboard, between samples too.

        Each sample that is a local maximum of |a| inside a segment is refined
        by a golden-section search over the two steps around it, integrating
        from the sample before; events and segment ends are samples already.
        ``runs`` numbers each sample's segment (a new number at every change).
        """
        aboard = np.nonzero(tr.aboard)[0]
        if not aboard.size:
            return float("nan")
        mag = np.abs(tr.a)
        peak = float(np.max(mag[aboard]))
        j = aboard[(aboard > 0) & (aboard + 1 < len(tr.t))]
        inside = (runs[j - 1] == runs[j]) & (runs[j] == runs[j + 1])
        local = (mag[j] >= mag[j - 1]) & (mag[j] >= mag[j + 1]) & (mag[j] >= 0.5 * peak)
        for i in j[inside & local]:
            peak = max(peak, self._refine_peak(segments[runs[i]], tr, i, p))
        return peak

    def _refine_peak(self, segment: Segment, tr: Trajectory, j: int, p: _Parameters) -> float:
        one = self._integrator(segment)[1]
        rhs = self.dynamics.rhs(segment.mode)
        y0, t0 = np.array([tr.x[j - 1], tr.v[j - 1]]), tr.t[j - 1]

        def magnitude(t: float) -> float:
            y = np.asarray(one(x0=y0, p=p.over(t - t0))["xf"]).ravel()
            return abs(float(rhs(y, p.dm)[1]))

        lo, hi = t0, tr.t[j + 1]
        ratio = (np.sqrt(5) - 1) / 2
        a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        fa, fb = magnitude(a), magnitude(b)
        for _ in range(30):  # (0.618)^30 of a 4 ms bracket: below 1e-8 s
            if fa > fb:
                hi, b, fb = b, a, fa
                a = hi - ratio * (hi - lo)
                fa = magnitude(a)
            else:
                lo, a, fa = a, b, fb
                b = lo + ratio * (hi - lo)
                fb = magnitude(b)
        return max(fa, fb, abs(tr.a[j]))

    def dense(self, tr: Trajectory, p: np.ndarray, substeps: int) -> Trajectory:
        """``tr`` with every output interval cut into ``substeps`` equal steps.

        Each new sample is integrated from the sample that starts its interval,
        in that sample's mode, so every sample of ``tr`` (events included) is
        kept as it is; the accelerations come from the same right-hand side.
        """
        if substeps < 2 or len(tr.t) < 2:
            return tr
        args = _Parameters(np.asarray(p, dtype=float))
        inner = np.linspace(0.0, 1.0, substeps + 1)[1:-1]
        ts, ys, ws, modes, phases = [], [], [], [], []
        for j in range(len(tr.t)):
            ts.append([tr.t[j]])
            ys.append(np.array([[tr.x[j]], [tr.v[j]]]))
            ws.append(tr.work[j][:, None])
            modes.append(tr.modes[j])
            phases.append(tr.phase[j])
            h = tr.t[j + 1] - tr.t[j] if j + 1 < len(tr.t) else 0.0
            if h <= 0.0 or tr.modes[j + 1] != tr.modes[j]:
                continue  # the end, or an event: the next sample starts another mode
            out = self._fractions(tr.modes[j], inner)(x0=[tr.x[j], tr.v[j]], p=args.over(h))
            ts.append(tr.t[j] + h * inner)
            ys.append(np.asarray(out["xf"]))
            ws.append(tr.work[j][:, None] + np.asarray(out["qf"]))
            modes += [tr.modes[j]] * len(inner)
            phases += [tr.phase[j]] * len(inner)
        y = np.hstack(ys)
        accel = np.empty(y.shape[1])
        for mode in set(modes):
            rows = np.array([m == mode for m in modes])
            accel[rows] = self.dynamics.rhs_at(mode, y[:, rows], args.dm)[1]
        return Trajectory(np.concatenate(ts), y[0], y[1], accel, phases,
                          np.hstack(ws).T.copy(), np.array([m.aboard for m in modes]),
                          events=tr.events, failure=tr.failure,
                          start_position=tr.start_position, gravity=tr.gravity,
                          peak_aboard=tr.peak_aboard, parameters=tr.parameters, modes=modes,
                          _dynamics=self.dynamics)

    def _fractions(self, mode, fractions: np.ndarray) -> ca.Function:
        """An integrator of ``mode`` with output at ``fractions`` of its duration."""
        key = ("fractions", mode, len(fractions))
        if key not in self._integrators:
            dae, opts = self._problem(mode)
            self._integrators[key] = ca.integrator("fractions", "cvodes", dae, 0.0, fractions,
                                                   opts)
        return self._integrators[key]

    def _next(self, segment: Segment, kind: str, y: np.ndarray, p: np.ndarray):
        """After an event: the next segment (None at the end), event names, failure."""
        if kind == "x":
            label = {POWER_STROKE: "position (1)", INERTIAL_RUN: "release"}.get(
                segment.phase, "pulley crossing")
            return after_position_event(segment), [label], None
        if segment.mode.aboard:
            where = "position (1)" if segment.phase == POWER_STROKE else "the release position"
            return None, ["stall"], f"the trolley stops at x = {y[0]:.3f} m before {where}"
        label = "farthest" if segment.phase == BRAKING else "turning point"
        drive, hold = self.dynamics.static_balance(float(y[0]), p, aboard=False)
        if abs(drive) <= hold:  # static friction holds the trolley
            return None, [label, "rest"], None
        return after_turning_point(float(y[0]), 1 if drive > 0 else -1), [label], None


def _chunk_after(steps: int) -> int:
    """Output steps of the next scan after a stretch of ``steps``: a fifth more, and one."""
    return min(CHUNK, math.ceil(1.2 * steps) + 1)


def _hermite_root(g0: float, d0: float, g1: float, d1: float, span: float) -> float:
    """Root in (0, span) of the cubic Hermite interpolant of g (g0 > 0 >= g1)."""
    # the cubic in s = t / span, as c0 + c1 s + c2 s^2 + c3 s^3
    m0, m1 = span * d0, span * d1
    c = (g0, m0, -3 * g0 - 2 * m0 + 3 * g1 - m1, 2 * g0 + m0 - 2 * g1 + m1)
    lo, hi, s = 0.0, 1.0, g0 / (g0 - g1) if g0 != g1 else 0.5
    for _ in range(60):  # Newton, safeguarded by bisection: cheap and certain
        g = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        if g > 0:
            lo = s
        else:
            hi = s
        slope = c[1] + s * (2 * c[2] + 3 * s * c[3])
        step = s - g / slope if slope != 0 else np.nan
        s = step if lo < step < hi else (lo + hi) / 2
        if hi - lo < 1e-13 or abs(g) < 1e-15 * (abs(g0) + abs(g1)):
            break
    return s * span


class _Parameters:
    """The parameter vector of one run, converted for CasADi once.

    Each call with a numpy array converts it anew, which costs more than
    the evaluation of the right-hand side; the integrators' vector (the
    parameters and a duration) is kept and only its last entry changed.
    """

    def __init__(self, p: np.ndarray):
        self.values = p
        self.dm = ca.DM(p)
        self._timed = ca.DM(np.append(p, 0.0))
        self._last = len(p)

    def over(self, duration: float) -> ca.DM:
        """The integrators' parameter vector for a segment of ``duration`` s."""
        self._timed.nz[self._last] = float(duration)
        return self._timed


class _Samples:
    """Accumulates the samples of a simulation, in blocks of one segment each."""

    def __init__(self):
        self.t, self.y, self.w, self.segments = [], [], [], []

    def add(self, t: float, y: np.ndarray, w: np.ndarray, segment: Segment) -> None:
        self.extend(np.array([t]), np.reshape(y, (2, 1)), np.reshape(w, (-1, 1)), segment)

    def extend(self, t: np.ndarray, y: np.ndarray, w: np.ndarray, segment: Segment) -> None:
        """Samples at times ``t`` with states ``y`` (2 x m) and work ``w`` (forces x m)."""
        if len(t):
            self.t.append(t), self.y.append(y), self.w.append(w), self.segments.append(segment)

    def pop(self) -> tuple[float, np.ndarray, np.ndarray]:
        """Remove the last sample and return its time, state and work."""
        t, y, w = self.t[-1][-1], self.y[-1][:, -1], self.w[-1][:, -1]
        if len(self.t[-1]) == 1:
            for blocks in (self.t, self.y, self.w, self.segments):
                blocks.pop()
        else:
            self.t[-1], self.y[-1], self.w[-1] = self.t[-1][:-1], self.y[-1][:, :-1], \
                self.w[-1][:, :-1]
        return float(t), y.copy(), w.copy()

    def trajectory(self, dynamics: Dynamics, p, events, failure, x0
                   ) -> tuple[Trajectory, np.ndarray]:
        """The trajectory, and for each sample the number of its run of one segment."""
        run_of_block, self.run_segments = [], []
        for segment in self.segments:
            if not self.run_segments or segment != self.run_segments[-1]:
                self.run_segments.append(segment)
            run_of_block.append(len(self.run_segments) - 1)
        runs = np.repeat(np.array(run_of_block, dtype=int), [len(t) for t in self.t])
        y = np.hstack(self.y)
        accel = np.empty(y.shape[1])
        mode_of_run = [s.mode for s in self.run_segments]
        for mode in set(mode_of_run):
            rows = np.array([m == mode for m in mode_of_run])[runs]
            accel[rows] = dynamics.rhs_at(mode, y[:, rows], p.dm)[1]
        phases = np.array([s.phase for s in self.run_segments], dtype=object)[runs]
        aboard = np.array([m.aboard for m in mode_of_run], bool)[runs]
        trajectory = Trajectory(np.concatenate(self.t), y[0], y[1], accel, list(phases),
                                np.hstack(self.w).T.copy(), aboard, events, failure, x0,
                                float(Params(p.values).gravity), parameters=p.values,
                                modes=[mode_of_run[r] for r in runs], _dynamics=dynamics)
        return trajectory, runs
