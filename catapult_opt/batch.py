"""Many launches at once, from the pin's release to the farthest point (3).

Each launch is a column of a parameter matrix (`dynamics.PARAMETERS`, SI
units).  Every launch runs the phases of `phases.LAUNCH_SEQUENCE` (power
stroke to position (1), inertial run to release, braking to v = 0) by
fixed-step RK4 on the right-hand sides of `dynamics.Dynamics`, all launches
in one call of a CasADi function mapped over them:

- a *chunk* function takes every launch several steps on in its own phase
  (a ``Function.conditional`` on the phase, so each launch evaluates only
  its own mode's right-hand side);
- a launch whose event indicator changes sign within a step (x = 0, x =
  release position, v = 0, as in `simulation.Simulator`) has its event
  located by the root of the cubic Hermite interpolant of the indicator over
  that step, refined by Newton's method on a partial RK4 step from the step's
  start; it then starts its next phase from the event's state, on a new grid;
- the peak |acceleration| while the UAV is aboard is the largest of the grid
  points, the events, and, where a grid point is a local maximum, the
  stationary point of the acceleration between its neighbours (Newton's
  method on the jerk along a partial RK4 step), which catches the full
  model's dead-centre spike at x = 0.

The functions (`batch_functions`) are compiled to C once and cached on disk
(`cache`); without a C compiler they run in CasADi's virtual machine, with
the same numbers.
The event-driven `simulation.Simulator` stays the reference: the tests check
this module against it on random launches.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import cache

import numpy as np

from .batch_functions import CHUNKS, DONE, Caller, functions, indicator
from .dynamics import INDEX, PARAMETERS, Params
from .performance import Performance
from .phases import LAUNCH_SEQUENCE, POWER_STROKE, launch_end
from .settings import MONTE_CARLO, VERIFICATION, BatchSettings
from .vocabulary import REQUIREMENTS

#: phase numbers of a launch (`phases.LAUNCH_SEQUENCE`); DONE once at point (3) or failed
PHASE_NAMES = tuple(segment.phase for segment in LAUNCH_SEQUENCE)
#: sample-steps per call above which a shorter chunk is taken (events waste the
#: rest of a chunk; a short one wastes less, a long one costs fewer calls)
_CALL_BUDGET = 1 << 17
START_FAILURE = "the cords cannot overcome friction and gravity at the start"
#: per phase (and DONE): direction of motion, UAV aboard, ends at a position event
_DIRECTION = np.array([s.mode.direction for s in LAUNCH_SEQUENCE] + [0])
_ABOARD = np.array([s.mode.aboard for s in LAUNCH_SEQUENCE] + [False])
_AT_X = np.array([launch_end(s, 0.0)[0] == "x" for s in LAUNCH_SEQUENCE] + [False])


# -- results -------------------------------------------------------------------------
@dataclass
class BatchResult:
    """The figures of N launches, each an array of N (SI units unless said).

    Attributes
    ----------
    parameters : numpy.ndarray
        The launches' parameter vectors, (len(PARAMETERS), N).
    start_position : numpy.ndarray
        x0 in m.
    release_time, release_speed, release_position : numpy.ndarray
        t_F in s, |v_F| in m/s (ground speed), x_F in m; NaN (speed 0) where
        the UAV was never released, as `performance.evaluate` reports it.
    peak_acceleration_g : numpy.ndarray
        Largest |x''| in g while the UAV is aboard.
    farthest_position : numpy.ndarray
        Point (3), x in m (where the launch stopped, if it failed).
    rail_length : numpy.ndarray
        start_position - farthest_position, m.
    farthest_time : numpy.ndarray
        When point (3) is reached, s.
    position_1_speed : numpy.ndarray
        |v| in m/s at position (1), the fastest point of the power stroke.
    failure : numpy.ndarray of object
        None, or why the launch failed, in the event-driven simulator's words.
    event_residual : numpy.ndarray
        Largest |indicator| left at a located event (m or m/s): a check.
    step : float
        The RK4 step taken, s (halved from the settings' step if needed).
    tolerance : float
        Relative accuracy asked of the figures (`settings.BatchSettings`).
    estimated_error : float
        RK4's error estimate from the launches run again at half the step
        (relative; at most a quarter of ``tolerance`` unless the step could
        not be halved further).
    compiled : bool
        The functions ran as compiled C (else in CasADi's virtual machine).
    """

    parameters: np.ndarray
    start_position: np.ndarray
    release_time: np.ndarray
    release_speed: np.ndarray
    release_position: np.ndarray
    peak_acceleration_g: np.ndarray
    farthest_position: np.ndarray
    rail_length: np.ndarray
    farthest_time: np.ndarray
    position_1_speed: np.ndarray
    failure: np.ndarray
    event_residual: np.ndarray
    step: float
    tolerance: float
    estimated_error: float = float("nan")
    compiled: bool = False

    def __len__(self) -> int:
        return len(self.rail_length)

    @property
    def failed(self) -> np.ndarray:
        """Launches that failed (bool, N)."""
        return np.array([f is not None for f in self.failure], dtype=bool)

    def figures(self, stall_speed) -> dict:
        """Each launch's figures by the names of `vocabulary` (arrays), parameters included.

        ``stall_speed`` (m/s, a number or one per launch) is not a model
        parameter: it comes from the problem (`hardware.Launcher.stall_speed`).
        """
        n = len(self)
        return {"rail_length": self.rail_length, "release_speed": self.release_speed,
                "peak_acceleration_g": self.peak_acceleration_g,
                "start_position": self.start_position,
                "stall_speed": np.broadcast_to(np.asarray(stall_speed, float), (n,)),
                **{name: self.parameters[i] for i, name in enumerate(PARAMETERS)}}

    def margins(self, requirements, stall_speed) -> tuple[dict, dict]:
        """Each requirement's margin and limit per launch, from `vocabulary.REQUIREMENTS`.

        Parameters
        ----------
        requirements : hardware.Requirements
            The limits.
        stall_speed : float or numpy.ndarray
            v_stall in m/s, per launch or one for all.

        Returns
        -------
        margins, limits : dict
            Requirement name -> array of N (in the requirement's unit);
            requirements that are not set (no rail limit) are left out.
        """
        settings, figures = asdict(requirements), self.figures(stall_speed)
        margins, limits = {}, {}
        for name, r in REQUIREMENTS.items():
            limit = r.limit(settings, figures)
            if limit is not None and r.figure not in figures:
                raise ValueError(f"requirement {name}: the batch simulator does not compute "
                                 f"{r.figure}; simulate such launches event by event")
            if limit is not None:
                margins[name] = np.asarray(r.margin(settings, figures), float)
                limits[name] = np.broadcast_to(np.asarray(limit, float), (len(self),))
        return margins, limits

    def error_bound(self, name: str) -> np.ndarray:
        """How far a requirement's figure may be from the event-driven simulator's, per launch.

        ``tolerance`` (or the error estimate, if the step could not be halved
        enough to bring it below) times the figure; the release speed's times
        the speed at position (1), the launch's own speed scale, so that a
        slow release is not trusted to better than that.
        """
        r = REQUIREMENTS[name]
        if r.figure == "release_speed":
            return self.relative_error * np.maximum(self.release_speed, self.position_1_speed)
        return self.relative_error * np.abs(getattr(self, r.figure))

    @property
    def relative_error(self) -> float:
        """The relative accuracy to trust: the tolerance, or the estimate if that is larger."""
        estimate = self.estimated_error
        return self.tolerance if not estimate > self.tolerance else float(estimate)

    def close_calls(self, margins: dict, factor: float = 2.0) -> np.ndarray:
        """Launches whose outcome this batch cannot be trusted to call (bool, N).

        A launch is a close call when it fails (the event-driven simulator
        words and places a failure), when a requirement's margin is within
        ``factor`` times `error_bound` of zero, or when it releases so slowly
        (below ``factor`` x `relative_error` x its speed at position (1)) that
        it might as well have stopped short.  ``margins`` is `margins`'s first
        value.
        """
        close = self.failed.copy()
        for name, margin in margins.items():
            close |= ~(np.abs(margin) > factor * self.error_bound(name))
        close |= self.release_speed <= factor * self.relative_error * self.position_1_speed
        return close

    def performances(self, requirements, stall_speed) -> list[Performance]:
        """Each launch as a `performance.Performance` (no energy audit, no rest)."""
        margins, limits = self.margins(requirements, stall_speed)
        stall = np.broadcast_to(np.asarray(stall_speed, float), (len(self),))
        headwind = self.parameters[INDEX["headwind"]]
        nan = float("nan")
        return [Performance(
            release_time=float(self.release_time[i]), release_speed=float(self.release_speed[i]),
            release_position=float(self.release_position[i]),
            peak_acceleration_g=float(self.peak_acceleration_g[i]),
            farthest_position=float(self.farthest_position[i]),
            rail_length=float(self.rail_length[i]), rest_time=nan, rest_position=nan,
            energy=None, stall_speed=float(stall[i]),
            margins={k: float(v[i]) for k, v in margins.items()}, failure=self.failure[i],
            limits={k: float(v[i]) for k, v in limits.items()}, headwind=float(headwind[i]))
            for i in range(len(self))]

# -- the simulator ---------------------------------------------------------------------
class BatchSimulator:
    """Simulates many launches of one fidelity at once, to the farthest point (3).

    Parameters
    ----------
    fidelity : str
        Model fidelity, see `dynamics.fidelity_name`.
    settings : BatchSettings
        RK4 step, the accuracy it stands for, and whether to compile.
    max_time : float
        Simulated time in s after which a launch that has not reached point (3)
        fails (the problem's ``simulation.max_time``).
    """

    def __init__(self, fidelity: str = "paper", settings: BatchSettings = MONTE_CARLO,
                 max_time: float = 60.0):
        self.fidelity, self.settings, self.max_time = fidelity, settings, max_time
        table, self.compiled = functions(fidelity, settings.compile)
        self._call = Caller(table)

    def run(self, parameters: np.ndarray) -> BatchResult:
        """Simulate the launches whose parameter vectors are the columns of ``parameters``.

        The step starts at ``settings.step``; a few launches (``settings.checked``,
        spread over the batch) are run again at half the step, and while the
        largest relative difference in release speed, peak acceleration and
        rail length, times 16/15 (RK4's fourth order), exceeds a quarter of
        ``settings.tolerance``, the step is halved and the batch run again.
        The estimate is kept in `BatchResult.estimated_error`.
        """
        matrix = np.atleast_2d(np.asarray(parameters, float))
        if matrix.shape[0] != len(PARAMETERS):
            raise ValueError(f"parameters: expected {len(PARAMETERS)} rows (dynamics."
                             f"PARAMETERS), one column per launch; got shape {matrix.shape}")
        pt = np.ascontiguousarray(matrix.T)
        s = self.settings
        n = len(pt)
        probe = np.unique(np.linspace(0, n - 1, min(n, s.checked)).round().astype(int))
        step = s.step
        for halvings in range(s.max_halvings + 1):
            run = _Run(self, pt, step)
            if not probe.size:  # no estimate asked for: the step as it is
                return run.result(matrix, float("nan"))
            fine = _Run(self, pt[probe], step / 2)
            error = _difference(run, fine, probe) * 16 / 15
            if error <= s.tolerance / 4 or halvings == s.max_halvings:
                break
            step /= 2
        return run.result(matrix, error)


class _Run:
    """The state of one batch of launches, advanced chunk by chunk."""

    def __init__(self, sim: BatchSimulator, pt: np.ndarray, step: float):
        self.sim, self.pt, self.call = sim, pt, sim._call
        n = self.n = len(pt)
        h = self.h = step
        self.hs = np.full(n, h)
        nan = np.full(n, np.nan)
        self.release_time, self.release_position = nan.copy(), nan.copy()
        self.release_speed = np.zeros(n)
        self.position_1_speed, self.farthest_time = np.zeros(n), nan.copy()
        self.failure = np.full(n, None, dtype=object)
        self.residual = np.zeros(n)

        x0, a0 = (out[:, 0] for out in self.call("batch_start", pt))
        self.x0 = x0
        self.y = np.column_stack([x0, np.zeros(n)])
        self.t = np.zeros(n)
        self.phase = np.zeros(n, dtype=int)
        self.peak = np.abs(a0)
        stuck = a0 > 0  # the net force at rest points back: the trolley never moves
        self.failure[stuck] = START_FAILURE
        self.phase[stuck] = DONE
        self._new_phase(np.arange(n))
        width = next((c for c in reversed(CHUNKS) if c * n <= _CALL_BUDGET), CHUNKS[0])
        chunk = f"batch_chunk{width}"
        self.chunk = width
        while np.any(self.phase < DONE):
            self._advance(chunk)

    @staticmethod
    def _target(phase: np.ndarray, pt: np.ndarray) -> np.ndarray:
        """The position (m) at which each launch's phase ends, where it ends at one."""
        release = pt[:, INDEX["release_position"]]
        out = np.zeros(len(phase))
        for k, segment in enumerate(LAUNCH_SEQUENCE):
            if _AT_X[k]:
                rows = phase == k
                out[rows] = np.broadcast_to(launch_end(segment, release[rows])[1], rows.sum())
        return out

    # -- per phase bookkeeping ----------------------------------------------------
    def _new_phase(self, idx: np.ndarray) -> None:
        """Launches ``idx`` start a phase: no local maximum yet, no point before the first."""
        if not hasattr(self, "cand_value"):
            n = self.n
            self.cand_value, self.cand_tau = np.full(n, -1.0), np.zeros(n)
            self.cand_y, self.cand_span = np.zeros((n, 2)), np.zeros(n)
            self.prev_a, self.prev_y = np.full(n, np.nan), np.zeros((n, 2))
        self.cand_value[idx] = -1.0
        self.prev_a[idx] = np.nan

    def _advance(self, chunk: str) -> None:
        width, h = self.chunk, self.h
        ys, accel = self.call(chunk, self.phase[:, None], self.y, self.pt, self.hs[:, None],
                              exact=True)
        ys = ys.reshape(self.n, width, 2)
        # points of this chunk: S[0] = the start, S[c] = after c steps; a at each of them
        states = np.concatenate([self.y[:, None, :], ys], axis=1)       # (n, width+1, 2)
        a = accel                                                         # (n, width+1)
        active = np.nonzero(self.phase < DONE)[0]
        # event indicators at S[1..width], as `simulation.Simulator` defines them
        direction = _DIRECTION[self.phase][:, None]
        ahead = (states[:, 1:, 0], states[:, 1:, 1])
        gx = indicator("x", direction, ahead, self._target(self.phase, self.pt)[:, None])
        gx[~_AT_X[self.phase]] = np.inf         # braking ends at v = 0 only
        gv = indicator("v", direction, ahead, 0.0)
        bad = ~np.isfinite(states[:, 1:, :]).all(axis=2)
        fired = (gx <= 0) | (gv <= 0) | bad
        has = fired.any(axis=1)
        k = np.where(has, fired.argmax(axis=1), width)       # crossing between S[k] and S[k+1]
        self._peaks(active, states, a, k)
        done_now = active[has[active]]
        going = active[~has[active]]
        # launches without an event go on from their last state
        self.t[going] += width * h
        self.prev_a[going] = a[going, width - 1]
        self.prev_y[going] = states[going, width - 1]
        self.y[going] = states[going, width]
        self._events(done_now, states, a, k, gx, gv, bad)
        self._timeouts(going)

    def _peaks(self, active, states, a, k) -> None:
        """Grid maxima of |a| and the best local maximum, for launches aboard."""
        aboard = active[_ABOARD[self.phase[active]]]
        if not aboard.size:
            return
        width = self.chunk
        mag = np.abs(a[aboard])                                     # (m, width + 1)
        kk = k[aboard]
        cols = np.arange(width + 1)
        pre = cols[None, :] <= np.minimum(kk, width - 1)[:, None]       # points before the event
        self.peak[aboard] = np.maximum(self.peak[aboard],
                                       np.where(pre, mag, -np.inf).max(axis=1))
        left = np.column_stack([np.abs(self.prev_a[aboard]), mag[:, :-2]])   # a_{c-1}
        right = mag[:, 1:]                                                 # a_{c+1}
        centre = mag[:, :-1]
        # interior points c = 0..C-1 whose right neighbour is a grid point before the event
        inner = pre[:, :-1] & (cols[None, :-1] < kk[:, None])
        local = inner & (centre >= left) & (centre >= right) & np.isfinite(left)
        score = np.where(local, centre, -np.inf)
        best = score.argmax(axis=1)
        value = score[np.arange(len(aboard)), best]
        better = value > self.cand_value[aboard]
        if not better.any():
            return
        rows, idx, c = np.nonzero(better)[0], aboard[better], best[better]
        before = np.where((c == 0)[:, None], self.prev_y[idx],
                          states[idx, np.maximum(c - 1, 0)])
        self._candidate(idx, value[rows], before, c, left[rows, c], centre[rows, c],
                        right[rows, c], 2 * self.h)

    def _candidate(self, idx, value, before, c, a_left, a_mid, a_right, span) -> None:
        """Record a local maximum of |a| at point ``c``: refined when its phase ends."""
        h = self.h
        self.cand_value[idx] = value
        self.cand_y[idx] = before
        self.cand_span[idx] = span
        # vertex of the parabola through the three points (at 0, h, span)
        t1, t2 = h, np.asarray(span, float) * np.ones(len(idx))
        # |a| ~ a_left + b1 t + b2 t^2 through (0, a_left), (t1, a_mid), (t2, a_right)
        b2 = ((a_right - a_left) / t2 - (a_mid - a_left) / t1) / (t2 - t1)
        b1 = (a_mid - a_left) / t1 - b2 * t1
        vertex = np.where(b2 < 0, -b1 / (2 * np.where(b2 < 0, b2, -1.0)), t1)
        self.cand_tau[idx] = np.clip(vertex, 0.0, t2)

    def _events(self, idx, states, a, k, gx, gv, bad) -> None:
        """Locate the event of each launch in ``idx`` and start its next phase."""
        if not idx.size:
            return
        h = self.h
        kk = k[idx]
        ph = self.phase[idx]
        y0, y1 = states[idx, kk], states[idx, kk + 1]
        broke = bad[idx, kk]
        t_step = self.t[idx] + kk * h
        tau = np.full(len(idx), np.inf)
        y_e, a_e, kind = np.zeros((len(idx), 2)), np.zeros(len(idx)), np.full(len(idx), "")
        targets = self._target(ph, self.pt[idx])
        for ev, g in (("x", gx), ("v", gv)):
            hit = (g[idx, kk] <= 0) & ~broke
            for phase in range(DONE):
                rows = np.nonzero(hit & (ph == phase))[0]
                if not rows.size:
                    continue
                target = targets[rows]
                t_r, ye_r, ae_r, res_r = self.call(
                    f"batch_locate{phase}{ev}", y0[rows], y1[rows], self.pt[idx[rows]],
                    np.full(len(rows), h), target)
                first = t_r[:, 0] < tau[rows]
                r = rows[first]
                tau[r], y_e[r], a_e[r], kind[r] = t_r[first, 0], ye_r[first], ae_r[first, 0], ev
                self.residual[idx[r]] = np.maximum(self.residual[idx[r]], np.abs(res_r[first, 0]))
        # the last point before the event is a local maximum if it tops both neighbours
        aboard = ~broke & _ABOARD[ph]
        last = np.abs(a[idx, kk])
        left = np.where(kk > 0, np.abs(a[idx, np.maximum(kk - 1, 0)]), np.abs(self.prev_a[idx]))
        local = aboard & (last >= left) & (last >= np.abs(a_e)) & np.isfinite(left) & (
            last > self.cand_value[idx])
        if local.any():
            r = np.nonzero(local)[0]
            before = np.where((kk[r] == 0)[:, None], self.prev_y[idx[r]],
                              states[idx[r], np.maximum(kk[r] - 1, 0)])
            self._candidate(idx[r], last[r], before, kk[r], left[r], last[r], np.abs(a_e[r]),
                            h + tau[r])
        self.peak[idx[aboard]] = np.maximum(self.peak[idx[aboard]], np.abs(a_e[aboard]))
        self._refine(idx[aboard], ph[aboard])

        t_e = t_step + np.where(np.isfinite(tau), tau, 0.0)
        for j in np.nonzero(broke)[0]:
            i, x = idx[j], states[idx[j], kk[j], 0]
            self.failure[i] = (f"the integration fails at t = {t_step[j]:.4f} s, x = {x:.4f} m "
                               f"(the RK4 step diverges in the {PHASE_NAMES[ph[j]]})")
            self.y[i] = states[i, kk[j]]
        ok = ~broke
        i, ye, te, phase = idx[ok], y_e[ok], t_e[ok], ph[ok]
        self.t[i], self.y[i] = te, ye
        stop = kind[ok] == "v"
        self.y[i[stop], 1] = 0.0
        point3 = stop & ~_ABOARD[phase]  # braking: the farthest point
        self.farthest_time[i[point3]] = te[point3]
        for j in np.nonzero(stop & _ABOARD[phase])[0]:
            where = "position (1)" if PHASE_NAMES[phase[j]] == POWER_STROKE else \
                "the release position"
            self.failure[i[j]] = f"the trolley stops at x = {ye[j, 0]:.3f} m before {where}"
        at_1 = ~stop & (phase == 0)
        self.position_1_speed[i[at_1]] = np.abs(ye[at_1, 1])
        release = ~stop & (phase == 1)  # the inertial run ends at release
        r = i[release]
        self.release_time[r], self.release_position[r] = te[release], ye[release, 0]
        self.release_speed[r] = np.abs(ye[release, 1])
        self.phase[idx] = DONE
        self.phase[i[~stop]] = phase[~stop] + 1
        self._new_phase(i[~stop])

    def _refine(self, idx, ph) -> None:
        """Refine each launch's best local maximum of |a| in the phase that ends now."""
        have = self.cand_value[idx] >= 0
        for phase in np.nonzero(_ABOARD)[0]:
            rows = np.nonzero(have & (ph == phase))[0]
            if not rows.size:
                continue
            i = idx[rows]
            peak, _ = self.call(f"batch_peak{phase}", self.cand_y[i], self.pt[i],
                                np.full(len(i), self.h), self.cand_tau[i], self.cand_span[i])
            self.peak[i] = np.maximum(self.peak[i], np.maximum(peak[:, 0], self.cand_value[i]))

    def _timeouts(self, idx) -> None:
        late = idx[self.t[idx] > self.sim.max_time]
        limit = self.sim.max_time
        for i in late:
            phase = self.phase[i]
            self.failure[i] = (f"the trolley has not come to rest after {limit:g} s"
                               if not _ABOARD[phase] else
                               f"the UAV is not released within {limit:g} s (the trolley is "
                               f"still in the {PHASE_NAMES[phase]} at x = {self.y[i, 0]:.3f} m)")
            self.phase[i] = DONE

    def figures(self) -> dict:
        """Release speed, peak |a| and rail length per launch (for the error estimate)."""
        return {"release_speed": self.release_speed, "peak_acceleration": self.peak,
                "rail_length": self.x0 - self.y[:, 0]}

    def result(self, matrix: np.ndarray, error: float) -> BatchResult:
        farthest = self.y[:, 0].copy()  # each launch ends where it stopped
        g = self.pt[:, INDEX["gravity"]]
        s = self.sim.settings
        return BatchResult(
            parameters=matrix, start_position=self.x0, release_time=self.release_time,
            release_speed=self.release_speed, release_position=self.release_position,
            peak_acceleration_g=self.peak / g, farthest_position=farthest,
            rail_length=self.x0 - farthest, farthest_time=self.farthest_time,
            position_1_speed=self.position_1_speed, failure=self.failure,
            event_residual=self.residual, step=self.h, tolerance=s.tolerance,
            estimated_error=error, compiled=self.sim.compiled)


def _difference(run: _Run, fine: _Run, probe: np.ndarray) -> float:
    """Largest relative difference of the probed launches' figures between two steps."""
    worst = 0.0
    same = np.array([(a is None) == (b is None)
                     for a, b in zip(run.failure[probe], fine.failure)], dtype=bool)
    if not same.all():  # a launch fails at one step and not at the other
        return float("inf")
    coarse, finer = run.figures(), fine.figures()
    for name, values in finer.items():
        a, b = coarse[name][probe], values
        scale = np.maximum(np.abs(b), 1e-12)
        if name == "release_speed":
            scale = np.maximum(scale, fine.position_1_speed)
        worst = max(worst, float(np.max(np.abs(a - b) / scale)))
    return worst


def performances(problem, parameters: np.ndarray, settings: BatchSettings = VERIFICATION,
                 factor: float = 2.0, simulator: BatchSimulator | None = None
                 ) -> tuple[list[Performance], np.ndarray]:
    """Each launch of ``problem`` with the parameter vectors ``parameters`` (columns), to point (3).

    The fast check of a design (the event-driven `verify.verify` does the same
    by CVODES): the figures and margins of each launch as `performance.evaluate`
    gives them (v_stall from each launch's UAV mass, as there), and which of
    them are close calls (`BatchResult.close_calls`), to be simulated again by
    the event-driven simulator.

    Parameters
    ----------
    problem : Problem
        Fidelity, requirements, ``simulation.max_time`` and the stall speed rule.
    parameters : numpy.ndarray
        (len(PARAMETERS), N), e.g. ``parameter_values(problem.launcher)[:, None]``.
    settings : BatchSettings
        The grade; `settings.VERIFICATION` by default (1e-6).
    factor : float
        The close-call band, in error bounds.
    simulator : BatchSimulator, optional
        The simulator to run (default: one kept per fidelity, grade and
        ``max_time`` for the process).
    """
    simulator = simulator or _simulator(problem.fidelity, settings, problem.simulation.max_time)
    result = simulator.run(parameters)
    launcher = problem.launcher
    stall = np.array([launcher.with_values(**{"uav.mass": float(Params(p).uav_mass)})
                      .stall_speed() for p in result.parameters.T])
    margins, _ = result.margins(problem.requirements, stall)
    return result.performances(problem.requirements, stall), result.close_calls(margins, factor)


@cache
def _simulator(fidelity: str, settings: BatchSettings, max_time: float) -> BatchSimulator:
    """One simulator per fidelity, grade and time limit, so repeated checks map nothing anew."""
    return BatchSimulator(fidelity, settings, max_time)
