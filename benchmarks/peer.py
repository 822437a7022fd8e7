"""A scipy peer: the paper's catapult sized the way a careful user would with scipy.

solve_ivp (RK45, events for position (1), release and the farthest point)
inside scipy.optimize SLSQP with finite-difference gradients; the cord count
is relaxed, rounded up, and the continuous variables re-solved at that count.
It shares nothing with catapult_opt but the problem's numbers.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize

RTOL, ATOL = 1e-10, 1e-10   # the strict peer's integration tolerances
FTOL = 1e-10                 # and its SLSQP tolerance


class PaperCatapult:
    """Eq. (32) of the paper in numpy, for one launcher (from a catapult_opt Problem)."""

    def __init__(self, problem, rtol: float = RTOL, atol: float = ATOL):
        self.rtol, self.atol = rtol, atol
        launcher = problem.launcher
        u, c, k, e = launcher.uav, launcher.catapult, launcher.cords, launcher.environment
        s = k.model.reference_length / k.free_length  # equal strain: the curve scaled
        self.lower, self.upper = ((f.a1 * s, f.a2 * s**2, f.a3 * s**3)
                                  for f in (k.model.unloading, k.model.loading))
        self.m_uav, self.m_lt = u.mass, c.trolley_mass
        self.mu, self.d, self.g = c.friction, c.pulley_offset, e.gravity
        self.alpha = math.radians(c.elevation)
        self.thrust, self.cx, self.cz = u.thrust, u.drag_coefficient, u.lift_coefficient
        self.rho_area = e.air_density * u.reference_area
        self.x0 = 2 * k.stretch * k.free_length
        self.need = problem.requirements.stall_margin * launcher.stall_speed()
        self.limit = problem.requirements.max_acceleration

    def accel(self, x, v, n, brake, aboard):
        a1, a2, a3 = self.lower if x > 0 else self.upper
        x1 = x / 2
        fe = n * (a1 * x1 + a2 * x1**2 + a3 * x1**3)
        s = -1.0 if v <= 0 else 1.0
        m = self.m_uav + self.m_lt if aboard else self.m_lt
        a = (-(abs(x) + self.mu * self.d) / (2 * m * math.hypot(x, self.d)) * fe
             - self.mu * self.g * math.cos(self.alpha) * s + self.g * math.sin(self.alpha))
        if aboard:
            a += ((self.cx + self.mu * self.cz * s) * self.rho_area / (2 * m) * v * v
                  - self.thrust / m)
        else:
            a -= self.mu * brake / self.m_lt * s
        return a

    def launch(self, n, brake, x_release):
        """(rail length m, release speed m/s, peak acceleration g) of one launch."""
        def run(y0, t0, aboard, event):
            event.terminal = True
            sol = solve_ivp(lambda t, y: [y[1], self.accel(y[0], y[1], n, brake, aboard)],
                            (t0, t0 + 5.0), y0, method="RK45", events=event,
                            rtol=self.rtol, atol=self.atol)
            if not sol.t_events[0].size:
                raise RuntimeError("event not reached")
            return sol, sol.t_events[0][0], sol.y_events[0][0]

        def stopped(t, y):
            return y[1] + 1e-12 if y[1] < 0 else y[1]

        stopped.direction = 1
        peak = 0.0
        y, t = [self.x0, 0.0], 0.0
        for target in (0.0, x_release):
            def reach(t, y, target=target):
                return y[0] - target
            sol, t, y = run(y, t, True, reach)
            peak = max(peak, max(abs(self.accel(x, v, n, brake, True))
                                 for x, v in zip(sol.y[0], sol.y[1])))
        v_release = -y[1]
        _, _, y = run(y, t, False, stopped)
        return self.x0 - y[0], v_release, peak / self.g


def solve_min_rail(problem, n_bounds=(1, 20), brake_bounds=(0.0, 4000.0),
                   release_bounds=(-3.0, -0.5), rtol: float = RTOL, atol: float = ATOL,
                   ftol: float = FTOL, memo: bool = True):
    """Shortest rail: SLSQP over (n, brake, release), n rounded up, re-solved.

    ``rtol``, ``atol``: solve_ivp's tolerances; ``ftol``: SLSQP's.  ``memo``: the
    objective and the two constraints share one simulation per design (a careful
    user's cache); without it each simulates the launch itself, as a first script
    would.
    """
    cat = PaperCatapult(problem, rtol, atol)
    cache = {}

    def figures(n, brake, xr):
        key = (n, brake, xr)
        if key not in cache or not memo:
            try:
                cache[key] = cat.launch(n, brake, xr)
            except RuntimeError:  # the trolley stops before an event
                cache[key] = (1e3, 0.0, 1e3)
        return cache[key]

    def solve(z0, unpack, bounds):
        cons = [{"type": "ineq", "fun": lambda z: figures(*unpack(z))[1] - cat.need},
                {"type": "ineq", "fun": lambda z: cat.limit - figures(*unpack(z))[2]}]
        return minimize(lambda z: figures(*unpack(z))[0], z0, method="SLSQP", bounds=bounds,
                        constraints=cons, options={"ftol": ftol, "maxiter": 200,
                                                   "eps": 1e-7})

    c = problem.launcher.catapult
    z0 = [problem.launcher.cords.count / 20, c.brake_force / 4000, c.release_position]
    relaxed = solve(z0, lambda z: (20 * z[0], 4000 * z[1], z[2]),
                    [(n_bounds[0] / 20, n_bounds[1] / 20), (brake_bounds[0] / 4000,
                     brake_bounds[1] / 4000), release_bounds])
    n = min(math.ceil(20 * relaxed.x[0] - 1e-6), n_bounds[1])
    final = solve(relaxed.x[1:], lambda z: (n, 4000 * z[0], z[1]),
                  [(brake_bounds[0] / 4000, brake_bounds[1] / 4000), release_bounds])
    brake, xr = 4000 * final.x[0], final.x[1]
    rail, speed, peak = cat.launch(n, brake, xr)
    return {"cord_count": n, "brake_force": brake, "release_position": xr,
            "rail_length": rail, "release_speed": speed, "peak_acceleration_g": peak,
            "evaluations": relaxed.nfev + final.nfev, "success": bool(final.success),
            "relaxed_count": 20 * relaxed.x[0]}


def array_summary(values) -> str:
    v = np.asarray(values)
    return f"median {np.median(v):.4f} s (min {v.min():.4f}, max {v.max():.4f}, n={v.size})"
