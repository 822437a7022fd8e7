"""The functions of the batch simulator (`batch`), built from `dynamics` and compiled.

For one fidelity they are, each for one launch (CasADi maps them over many):

- ``batch_start(p) -> x0, a0``: the start position and the acceleration there;
- ``batch_chunk<C>(phase, y, p, h) -> states, a``: C RK4 steps of length h in
  the launch's phase (``Function.conditional``, so a launch evaluates only its
  own mode's right-hand side; phase `DONE` stands still), the states after
  each step and the acceleration at each point, the start and the end included;
- ``batch_locate<phase><x|v>(y0, y1, p, h, target) -> tau, y, a, g``: the event
  in the step from y0 to y1, the root of the cubic Hermite interpolant of its
  indicator, refined by Newton's method on a partial RK4 step from y0 (RK4's
  own trajectory), with the state, the acceleration and the indicator left there;
- ``batch_peak<phase>(y0, p, h, tau, span) -> |a|, tau``: the stationary point of
  the acceleration within ``span`` (at most two steps) of y0, by Newton's method
  on the jerk along partial RK4 steps, started from ``tau``.

`functions` generates C for them and compiles it once (`cache`); without a C
compiler CasADi's virtual machine evaluates them, with the same numbers.
"""

from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from . import cache as code_cache
from .dynamics import PARAMETERS, Dynamics, Params, start_position
from .phases import LAUNCH_SEQUENCE

#: phase number of a launch that has finished (reached point (3) or failed)
DONE = len(LAUNCH_SEQUENCE)
#: steps per call of the chunk function: few for many launches, many for a few
CHUNKS = (16, 128, 512)
#: Newton iterations: on the Hermite cubic, on the partial step, on the jerk
NEWTON_HERMITE, NEWTON_EVENT, NEWTON_PEAK = 8, 4, 6


# -- the symbolic functions ---------------------------------------------------------
def _rk4(f, y, p, h):
    """One RK4 step of ``y' = f(y, p)`` of length ``h``; also f at ``y``."""
    k1 = f(y, p)
    k2 = f(y + h / 2 * k1, p)
    k3 = f(y + h / 2 * k2, p)
    k4 = f(y + h * k3, p)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), k1


def indicator(kind: str, direction: int, y, target):
    """Positive before the event, non-positive once it has happened (as the simulator's).

    ``y`` is ``(x, v)``: CasADi or numpy values alike.
    """
    return -direction * (y[0] - target) if kind == "x" else direction * y[1]


def _indicator_rate(kind: str, direction: int, f):
    """Time derivative of `indicator` given ``f = [v, a]`` at the state."""
    return -direction * f[0] if kind == "x" else direction * f[1]


def _clip(value, lo, hi):
    return ca.fmin(ca.fmax(value, lo), hi)


def _safe_step(value, numerator, denominator):
    """``value - numerator / denominator``, or ``value`` where the denominator is zero."""
    return ca.if_else(denominator != 0, value - numerator / ca.if_else(
        denominator != 0, denominator, 1.0), value)


def _build(fidelity: str) -> list[ca.Function]:
    """Every function the batch simulator calls, for one fidelity."""
    dyn = Dynamics(fidelity)
    y, p, h = ca.SX.sym("y", 2), ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h")
    rhs = [dyn.rhs(segment.mode) for segment in LAUNCH_SEQUENCE]

    x0 = start_position(Params(p), fidelity)
    functions = [ca.Function("batch_start", [p], [x0, rhs[0](ca.vertcat(x0, 0), p)[1]])]
    steps, accels = [], []
    for k, f in enumerate(rhs):
        z, k1 = _rk4(f, y, p, h)
        steps.append(ca.Function(f"batch_step{k}", [y, p, h], [z, k1[1]]))
        accels.append(ca.Function(f"batch_accel{k}", [y, p, h], [f(y, p)[1]]))
    step = ca.Function.conditional("batch_step", steps,
                                   ca.Function("batch_idle", [y, p, h], [y, ca.SX(0)]))
    accel = ca.Function.conditional("batch_accel", accels,
                                    ca.Function("batch_still", [y, p, h], [ca.SX(0)]))
    functions += _chunks(step, accel)
    for k, segment in enumerate(LAUNCH_SEQUENCE):
        functions += [_locate(f"batch_locate{k}{kind}", rhs[k], segment.mode.direction, kind)
                      for kind in ("x", "v")]
        if segment.mode.aboard:
            functions.append(_peak(f"batch_peak{k}", rhs[k]))
    return functions


def _locate(name: str, f: ca.Function, direction: int, kind: str) -> ca.Function:
    """``(y0, y1, p, h, target) -> tau, y, a, g``: the event in the step from y0 to y1."""
    y, y1 = ca.SX.sym("y", 2), ca.SX.sym("y1", 2)
    p, h, target = ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h"), ca.SX.sym("target")
    g0, g1 = indicator(kind, direction, y, target), indicator(kind, direction, y1, target)
    d0 = h * _indicator_rate(kind, direction, f(y, p))
    d1 = h * _indicator_rate(kind, direction, f(y1, p))
    # the cubic Hermite interpolant of the indicator in s = t / h
    c = (g0, d0, -3 * g0 - 2 * d0 + 3 * g1 - d1, 2 * g0 + d0 - 2 * g1 + d1)
    s = _clip(g0 / (g0 - g1), 0, 1)  # g0 > 0 >= g1: the secant root first
    for _ in range(NEWTON_HERMITE):
        value = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
        s = _clip(_safe_step(s, value, c[1] + s * (2 * c[2] + 3 * s * c[3])), 0, 1)
    t = s * h
    for _ in range(NEWTON_EVENT):  # on the partial step: RK4's own trajectory
        ye = _rk4(f, y, p, t)[0]
        t = _clip(_safe_step(t, indicator(kind, direction, ye, target),
                             _indicator_rate(kind, direction, f(ye, p))), 0, h)
    ye = _rk4(f, y, p, t)[0]
    return ca.Function(name, [y, y1, p, h, target],
                       [t, ye, f(ye, p)[1], indicator(kind, direction, ye, target)])


def _peak(name: str, f: ca.Function) -> ca.Function:
    """``(y0, p, h, tau, span) -> |a|, tau``: a stationary point of a within span of y0.

    The trajectory from y0 is RK4's: one partial step up to h, a full step
    and a partial one beyond (span is at most 2 h).
    """
    y, p, h = ca.SX.sym("y", 2), ca.SX.sym("p", len(PARAMETERS)), ca.SX.sym("h")
    tau, span = ca.SX.sym("tau"), ca.SX.sym("span")
    q = ca.SX.sym("q", 2)
    fq = f(q, p)
    jerk = ca.jacobian(fq[1], q) @ fq   # da/dt along the motion
    snap = ca.jacobian(jerk, q) @ fq
    rates = ca.Function("rates", [q, p], [fq[1], jerk, snap])
    mid = _rk4(f, y, p, h)[0]

    def along(t):
        return ca.if_else(t <= h, _rk4(f, y, p, t)[0], _rk4(f, mid, p, t - h)[0])

    t = tau
    for _ in range(NEWTON_PEAK):
        _, j, dj = rates(along(t), p)
        t = _clip(_safe_step(t, j, dj), 0, span)
    a, _, _ = rates(along(t), p)
    return ca.Function(name, [y, p, h, tau, span], [ca.fabs(a), t])


def _chunks(step: ca.Function, accel: ca.Function) -> list[ca.Function]:
    """``chunk<C>(phase, y, p, h) -> (states after each step (2 x C), a at each (1 x C+1))``.

    Each longer chunk calls a shorter one, so the generated code stays small.
    """
    phase, y = ca.MX.sym("phase"), ca.MX.sym("y", 2)
    p, h = ca.MX.sym("p", len(PARAMETERS)), ca.MX.sym("h")
    out, inner, width = [], None, 1
    for size in CHUNKS:
        z, states, accelerations = y, [], []
        for _ in range(size // width):
            if inner is None:  # the shortest chunk: single steps
                z, a = step(phase, z, p, h)
                states.append(z)
                accelerations.append(a)
            else:
                zs, a_s = inner(phase, z, p, h)
                z = zs[:, -1]
                states.append(zs)
                accelerations.append(a_s[:, :-1])
        accelerations.append(accel(phase, z, p, h))
        inner = ca.Function(f"batch_chunk{size}", [phase, y, p, h],
                            [ca.horzcat(*states), ca.horzcat(*accelerations)])
        out.append(inner)
        width = size
    return out


@cache
def functions(fidelity: str, compiled: bool = True) -> tuple[dict[str, ca.Function], bool]:
    """The batch functions of a fidelity by name, and whether they are compiled C.

    Compiled if asked and a C compiler is found (`cache.compiled`), else
    CasADi's virtual machine evaluates them.
    """
    built = _build(fidelity)
    if compiled:
        name = "batch_" + "".join(ch if ch.isalnum() else "_" for ch in fidelity)
        library = code_cache.compiled(built, name)
        if library is not None:
            return library, True
    return {f.name(): f for f in built}, False


class _Mapped:
    """One function mapped over a fixed number of launches, on numpy buffers.

    A ``FunctionBuffer`` evaluates it on arrays the caller owns, without the
    conversion to and from CasADi matrices that costs more than the RK4 steps.
    Inputs and outputs are (launches x entries), each launch's entries in
    CasADi's column-major order.
    """

    def __init__(self, f: ca.Function, n: int):
        self.function = f.map(n)
        self.n = n
        self.buffer, self._evaluate = self.function.buffer()
        self.inputs = [np.zeros(self.function.nnz_in(i)) for i in range(f.n_in())]
        self.outputs = [np.zeros(self.function.nnz_out(i)) for i in range(f.n_out())]
        for i, a in enumerate(self.inputs):
            self.buffer.set_arg(i, memoryview(a))
        for i, a in enumerate(self.outputs):
            self.buffer.set_res(i, memoryview(a))

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        for buf, a in zip(self.inputs, args):
            buf[:] = np.broadcast_to(np.asarray(a, float).reshape(self.n, -1),
                                     (self.n, buf.size // self.n)).ravel()
        self._evaluate()
        if self.buffer.ret() != 0:
            raise RuntimeError(f"{self.function.name()} failed to evaluate")
        return [out.reshape(self.n, -1) for out in self.outputs]


class Caller:
    """Mapped functions by name and width; widths rounded up to powers of two."""

    def __init__(self, table: dict[str, ca.Function]):
        self.table = table
        self._maps: dict = {}

    def __call__(self, name: str, *args: np.ndarray, exact: bool = False) -> list[np.ndarray]:
        n = len(args[0])
        width = n if exact else 1 << max(0, (n - 1).bit_length())
        key = (name, width)
        if key not in self._maps:
            self._maps[key] = _Mapped(self.table[name], width)
        if width > n:  # pad with copies of the first launch
            args = tuple(np.concatenate([a, np.repeat(a[:1], width - n, axis=0)]) for a in args)
        return [out[:n] for out in self._maps[key](*args)]


