"""The simulator against an independent integrator and closed-form solutions."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from catapult_opt.cords import CordCurve, CordModel, shipped_cord
from catapult_opt.dynamics import parameter_values
from catapult_opt.hardware import Catapult, CordSet, Environment, Launcher, Uav
from catapult_opt.settings import SimulationSettings
from catapult_opt.simulation import Simulator


def paper_eq32(launcher):
    """The paper's eq. (32) in plain numpy, written from the paper, for scipy."""
    u, c, k, e = launcher.uav, launcher.catapult, launcher.cords, launcher.environment
    lower, upper = k.model.unloading.coefficients, k.model.loading.coefficients
    alpha, g, d, mu = math.radians(c.elevation), e.gravity, c.pulley_offset, c.friction

    def fe(x):
        a1, a2, a3 = lower if x > 0 else upper
        return k.count * (a3 / 8 * x**3 + a2 / 4 * x**2 + a1 / 2 * x)

    def xddot(x, v, released):
        s = np.sign(v)
        m = c.trolley_mass if released else u.mass + c.trolley_mass
        a = (-(abs(x) + mu * d) / (2 * m * math.hypot(x, d)) * fe(x)
             - mu * g * math.cos(alpha) * s + g * math.sin(alpha))
        if released:
            return a - mu * c.brake_force / c.trolley_mass * s
        rho_a = e.air_density * u.reference_area
        return a + (u.drag_coefficient * rho_a + mu * u.lift_coefficient * rho_a * s) \
            / (2 * m) * v * v - u.thrust / m

    return xddot


def test_paper_launch_matches_scipy_on_eq32(paper_problem, paper_run):
    launcher = paper_problem.launcher
    xddot = paper_eq32(launcher)
    x0 = 2 * launcher.cords.stretch * launcher.cords.free_length

    def release(t, y):
        return y[0] - launcher.catapult.release_position
    release.terminal = True

    def stop(t, y):
        return y[1]
    stop.terminal, stop.direction = True, 1

    launch = solve_ivp(lambda t, y: [y[1], xddot(y[0], -1e-9 if y[1] == 0 else y[1], False)],
                       (0, 2), [x0, 0.0], method="DOP853", events=release,
                       rtol=1e-11, atol=1e-11)
    t_f, y_f = launch.t_events[0][0], launch.y_events[0][0]
    brake = solve_ivp(lambda t, y: [y[1], xddot(y[0], y[1], True)], (t_f, t_f + 1), y_f,
                      method="DOP853", events=stop, rtol=1e-11, atol=1e-11)
    _, perf = paper_run
    assert perf.release_time == pytest.approx(t_f, rel=1e-7)
    assert perf.release_speed == pytest.approx(-y_f[1], rel=1e-7)
    assert perf.farthest_position == pytest.approx(brake.y_events[0][0][0], rel=1e-7)


def lossless(curve_model, count=20, stretch=0.8, release=-0.6737):
    """The paper's hardware with every loss removed and a tiny pulley offset."""
    return Launcher(Uav(175.0, 0.0, 0.0, 0.0, 2.9, 26.0),
                    Catapult(20.0, 0.0, 0.0, 1e-7, 0.0, release),
                    CordSet(count, 5.0, stretch, curve_model), Environment(1.225, 9.81))


def test_lossless_launch_conserves_energy():
    model = shipped_cord("paper-d30")
    launcher = lossless(model)
    tr = Simulator(settings=SimulationSettings(max_time=0.6)).run(parameter_values(launcher))
    at_1 = tr.event("position (1)")
    kinetic = (175.0 + 20.0) * at_1["v"] ** 2 / 2
    stored = 20 * model.unloading.work(4.0)   # the cords' work from 4 m to 0
    assert kinetic == pytest.approx(stored, rel=1e-6)


def test_linear_cord_is_a_spring_mass_system():
    k = 1500.0  # N/m per cord, both branches
    linear = CordModel("linear", CordCurve(k, 0.0, 0.0), CordCurve(k, 0.0, 0.0), 5.0, 5.5)
    launcher = lossless(linear)
    tr = Simulator(settings=SimulationSettings(max_time=1.5)).run(parameter_values(launcher))
    # the trolley sees n k / 4 per metre (x1 = x/2 and S = Fe/2)
    stiffness, x0 = 20 * k / 4, 8.0
    omega = math.sqrt(stiffness / 195.0)
    at_1 = tr.event("position (1)")
    assert at_1["t"] == pytest.approx(math.pi / (2 * omega), rel=1e-6)
    assert -at_1["v"] == pytest.approx(x0 * omega, rel=1e-6)
    # inside the run x(t) = x0 cos(omega t)
    run = (tr.t < at_1["t"]) & tr.aboard
    np.testing.assert_allclose(tr.x[run], x0 * np.cos(omega * tr.t[run]), atol=1e-6 * x0)
    # after release the trolley alone swings with amplitude sqrt(x^2 + (v/omega')^2)
    rel = tr.event("release")
    omega_lt = math.sqrt(stiffness / 20.0)
    amplitude = math.hypot(rel["x"], rel["v"] / omega_lt)
    assert tr.event("farthest")["x"] == pytest.approx(-amplitude, rel=1e-6)
