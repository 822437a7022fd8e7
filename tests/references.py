"""Independent references shared by the tests and the benchmarks that measure the same thing.

- `scattered`: random launches of a problem (mass, cords, wind, elevation, release,
  brake), for the batch simulator against the event-driven one;
- `scipy_launch_samples`: a launch integrated by scipy's DOP853 through its phases,
  events located by scipy (no CVODES, no NLP), for the calibration.

The benchmarks import this module from the tests' folder.
"""

import numpy as np
from scipy.integrate import solve_ivp

from catapult_opt.dynamics import Dynamics, Params, start_position
from catapult_opt.phases import LAUNCH_SEQUENCE, STATE, launch_end


def scattered(problem, n, seed):
    """``n`` random launches of ``problem``: mass, cords, wind, elevation, release, brake."""
    rng = np.random.default_rng(seed)
    m = problem.launcher.uav.mass
    return [problem.with_values({
        "uav.mass": float(rng.uniform(0.85, 1.1) * m),
        "cords.force_scale": float(rng.uniform(0.9, 1.1)),
        "environment.headwind": float(rng.uniform(-4, 4)),
        "catapult.elevation": float(rng.uniform(8, 20)),
        "catapult.release_position": float(rng.uniform(-0.9, -0.4)),
        "catapult.brake_force": float(rng.uniform(2000, 6000))}) for _ in range(n)]


def scipy_launch_samples(p, fidelity, times):
    """x, v, x'' at ``times`` by scipy's DOP853 through the launch phases (events located
    by scipy), the right-hand side of each phase from `dynamics`; the last phase goes on
    past its end (as the NLP's mode does, when a guess's farthest point comes early)."""
    dynamics = Dynamics(fidelity)
    y, t0 = np.array([float(start_position(Params(p), fidelity)), 0.0]), 0.0
    x, v, a = (np.full(times.size, np.nan) for _ in range(3))
    for k, segment in enumerate(LAUNCH_SEQUENCE):
        rhs = dynamics.rhs(segment.mode)
        kind, target = launch_end(segment, Params(p).release_position)
        last = k == len(LAUNCH_SEQUENCE) - 1

        def event(t, z, i=STATE[kind], target=target):
            return z[i] - target
        event.terminal = not last
        sol = solve_ivp(lambda t, z, rhs=rhs: np.asarray(rhs(z, p)).ravel(),
                        (t0, times[-1] + 0.01),
                        y, method="DOP853", rtol=1e-11, atol=1e-11, events=event,
                        dense_output=True)
        t1 = np.inf if last else sol.t_events[0][0]
        rows = (times >= t0) & (times < t1)
        z = sol.sol(times[rows])
        x[rows], v[rows] = z
        a[rows] = np.asarray(dynamics.rhs(segment.mode).map(int(rows.sum()))(z, p))[1]
        if last:
            break
        t0, y = t1, sol.y_events[0][0]
    return x, v, a
