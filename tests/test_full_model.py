"""Fidelity full: each correction against a closed-form or independent answer.

Every test names its reference: a closed form (spring-mass motion, energy
conservation, the polynomial integral of a cord curve), a published table (the
ISA), an independent scipy integration, or the paper model itself.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import catapult_opt
from catapult_opt.cords import shipped_cord
from catapult_opt.dynamics import (
    CORRECTIONS,
    Dynamics,
    Mode,
    Params,
    cord_force,
    cord_tension,
    forces,
    parameter_values,
    start_position,
)
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import simulate
from catapult_opt.problem import ProblemError, from_dict

TOL = 1e-3  # verification agreement demanded of an optimum, as in test_optimise


def full(problem, *on, **values):
    """The problem under fidelity full with only the corrections ``on``."""
    changes = {"fidelity": "full", **{f"corrections.{c}": c in on for c in CORRECTIONS}}
    changes.update({k.replace("__", "."): v for k, v in values.items()})
    return problem.with_values(changes)


def linear_cord_problem(k=1000.0, **changes):
    """A frictionless, drag-free launcher with linear cords F1 = k x1 on both branches."""
    doc = catapult_opt.load_problem("paper_example").document
    doc = {key: (dict(v) if isinstance(v, dict) else v) for key, v in doc.items()}
    doc["uav"].update(thrust=0.0, drag_coefficient=0.0, lift_coefficient=0.0)
    doc["catapult"].update(friction=0.0, release_position=-0.5)
    line = {"coefficients": {"a1": k, "a2": 0.0, "a3": 0.0}}
    doc["cords"]["curve"] = {"reference_length": 5.0, "max_elongation": 5.5,
                             "loading": line, "unloading": line}
    problem = from_dict(doc)
    return problem.with_values(changes) if changes else problem


# -- all corrections off is the paper ---------------------------------------------

def test_every_correction_off_reproduces_the_paper(paper_problem, paper_run):
    _, paper = paper_run
    trajectory, off = simulate(full(paper_problem))
    assert trajectory.failure is None
    for figure in ("release_time", "release_speed", "peak_acceleration_g", "rail_length",
                   "rest_time", "rest_position", "farthest_position"):
        assert getattr(off, figure) == pytest.approx(getattr(paper, figure), rel=1e-9), figure
    for term, value in paper.energy.to_dict().items():
        assert off.energy.to_dict()[term] == pytest.approx(value, rel=1e-9, abs=1e-9), term


def test_fidelity_names_round_trip(paper_problem):
    assert paper_problem.with_values({"fidelity": "full"}).fidelity == "full"
    assert full(paper_problem, "mirror", "hysteresis").fidelity == "full[hysteresis,mirror]"
    with pytest.raises(ValueError, match="unknown fidelity"):
        Dynamics("full[bogus]")


# -- effective mass: spring-mass motion -----------------------------------------

def test_effective_mass_gives_the_spring_mass_quarter_period():
    """x/2 elongation, linear cord, d -> 0: M_eff x'' = -K x + M g sin(alpha), closed form."""
    k, n, d = 1000.0, 20, 1e-7
    slider, pulley, cords = 12.0, 3.0, 60.0
    problem = full(linear_cord_problem(k, **{"catapult.pulley_offset": d}), "effective_mass",
                   **{"catapult__slider_mass": slider, "catapult__travelling_pulley_mass":
                      pulley, "cords__mass": cords})
    trajectory, perf = simulate(problem)
    m = 175.0 + 20.0
    m_eff = m + (slider + pulley + cords / 3) / 4      # 2:1 reeving: a quarter
    stiffness = n * k / 4                             # S = n k x/4 on the trolley
    x0 = 8.0
    x_eq = m * 9.81 * math.sin(math.radians(15.0)) / stiffness  # gravity on M only
    omega = math.sqrt(stiffness / m_eff)
    t1 = math.acos(-x_eq / (x0 - x_eq)) / omega       # x(t) = x_eq + (x0 - x_eq) cos wt
    v1 = (x0 - x_eq) * omega * math.sin(omega * t1)
    event = trajectory.event("position (1)")
    assert event["t"] == pytest.approx(t1, rel=1e-7)
    assert -event["v"] == pytest.approx(v1, rel=1e-7)
    # the machine carries (m_eff - m) v^2 / 2 of the energy at release
    assert perf.energy.kinetic_machine == pytest.approx(
        (m_eff - m) * perf.release_speed**2 / 2, rel=1e-9)


# -- rope geometry with pre-stretch, and the Lagrange term M'(x) v^2 / 2 ----------

def test_rope_geometry_with_effective_mass_conserves_energy():
    """x1 = (r - d)/2 + e b0, linear cord, mass at the slider's speed: closed-form speeds."""
    k, n, d, b0, pre, stretch = 1000.0, 20, 0.25, 5.0, 0.1, 0.8
    slider = 40.0
    problem = full(linear_cord_problem(k), "rope_geometry", "effective_mass",
                   **{"cords__pre_stretch": pre, "catapult__slider_mass": slider})
    trajectory, perf = simulate(problem)
    m, mgs = 195.0, 195.0 * 9.81 * math.sin(math.radians(15.0))
    x0 = math.sqrt((2 * (stretch - pre) * b0 + d) ** 2 - d**2)
    assert trajectory.start_position == pytest.approx(x0, rel=1e-12)

    def x1(x):
        return (math.hypot(x, d) - d) / 2 + pre * b0

    def speed(x):
        # 1/2 M(x) v^2 = cords' energy released - work against gravity
        m_x = m + slider / 4 * x**2 / (x**2 + d**2)
        energy = n * k * (x1(x0) ** 2 - x1(x) ** 2) / 2 - mgs * (x0 - x)
        return math.sqrt(2 * energy / m_x)

    at_1 = trajectory.event("position (1)")
    # to the integrator's error (CVODES at 1e-10 through the spike at the dead centre)
    assert -at_1["v"] == pytest.approx(speed(0.0), rel=1e-7)   # the slider at rest here
    release = trajectory.event("release")
    assert -release["v"] == pytest.approx(speed(-0.5), rel=1e-7)
    assert abs(perf.energy.residual) / perf.energy.supplied < 1e-6


def test_cords_never_push_and_the_rope_is_just_taut_at_position_1(paper_problem):
    """Tension n F(x1) >= 0 on every branch and side; with e_pre = 0 it is 0 at x = 0."""
    problem = full(paper_problem, *CORRECTIONS)
    p = Params(parameter_values(problem.launcher))
    xs = np.linspace(-3.0, 8.5, 2301)
    for side in (1, -1):
        for direction in (1, -1):
            mode = Mode(False, side, direction)
            tension = np.array([float(cord_tension(x, p, mode, problem.fidelity))
                                for x in xs if np.sign(x) in (side, 0)])
            assert tension.min() >= 0.0
    mode = Mode(True, 1, -1)
    assert float(cord_tension(0.0, p, mode, problem.fidelity)) == 0.0
    assert float(forces(0.0, -30.0, p, mode, problem.fidelity)["cords"]) == 0.0


@pytest.mark.parametrize("changes, key", [
    ({"cords.pre_stretch": -0.05}, "cords.pre_stretch"),    # a slack rope is refused
    ({"cords.pre_stretch": 0.8}, "cords.pre_stretch"),
    ({"catapult.fixed_pulley_inertia": 0.1}, "catapult.fixed_pulley_radius"),
    ({"environment.altitude": 500.0}, "environment.altitude"),  # air_density also given
    ({"corrections.mirror": "yes"}, "corrections.mirror"),
    ({"cords.pre_stretch": 0.2, "optimise": {"objective": "maximise efficiency", "variables":
      {"cords.stretch": {"min": 0.1, "max": 0.8}}}}, "optimise.variables.cords.stretch.min"),
    ({"environment.altitude": 12000.0, "environment.air_density": None},
     "environment.altitude"),
])
def test_validation_names_the_key(paper_problem, changes, key):
    with pytest.raises(ProblemError) as err:
        paper_problem.with_values({"fidelity": "full", **changes})
    assert any(e.startswith(key) for e in err.value.errors), err.value.errors


def test_compare_refuses_a_paper_problem(capsys):
    from catapult_opt.cli import main

    assert main(["compare", "paper_example"]) == 2
    assert "needs a problem of fidelity full" in capsys.readouterr().err


def test_full_only_inputs_are_refused_under_paper(paper_problem):
    with pytest.raises(ProblemError, match="uav.thrust_zero_speed = 60.0: used only by "
                                           "fidelity full"):
        paper_problem.with_values({"uav.thrust_zero_speed": 60.0})


# -- hysteresis by the elongation rate --------------------------------------------

def test_hysteresis_follows_the_elongation_rate_through_the_oscillation(paper_problem):
    """Cord work between events = n (W(x1_a) - W(x1_b)) on the branch of the motion."""
    problem = full(paper_problem, "rope_geometry", "hysteresis", "mirror")
    trajectory, perf = simulate(problem)
    assert perf.rest_time > 0 and len(trajectory.events) > 6
    cord = shipped_cord("paper-d30")  # measured on b0 = 5 m, the example's cords
    d, n = 0.25, 20

    def x1(x):
        return (math.hypot(x, d) - d) / 2

    j_cords = 0  # FORCES index of the cords
    marks = [(0.0, trajectory.start_position, 0.0)] + [
        (e["t"], e["x"], None) for e in trajectory.events if e["kind"] != "rest"]
    checked = 0
    for (ta, xa, _), (tb, xb, _) in zip(marks, marks[1:]):
        if tb == ta:
            continue
        ia = np.nonzero(trajectory.t == ta)[0][-1]
        ib = np.nonzero(trajectory.t == tb)[0][0]
        work = trajectory.work[ib, j_cords] - trajectory.work[ia, j_cords]
        stretching = abs(xb) > abs(xa)
        curve = cord.loading if stretching else cord.unloading
        expected = n * (curve.work(x1(xa)) - curve.work(x1(xb)))
        assert work == pytest.approx(expected, rel=1e-7, abs=1e-6), (ta, tb)
        checked += 1
    assert checked >= 6


def test_rest_check_uses_the_branch_of_each_direction(paper_problem):
    """At rest the hysteresis band adds to the friction that holds the trolley."""
    problem = full(paper_problem, "hysteresis")
    p = parameter_values(problem.launcher)
    x = 1.0
    drive, hold = Dynamics(problem.fidelity).static_balance(x, p, aboard=False)
    pp = Params(p)
    up = float(cord_force(x, pp, Mode(False, 1, 1), problem.fidelity))     # loading
    down = float(cord_force(x, pp, Mode(False, 1, -1), problem.fidelity))  # unloading
    r = math.hypot(x, 0.25)
    friction = 0.1 * (20 * 9.81 * math.cos(math.radians(15)) + 4000.0)
    assert hold == pytest.approx(friction + x / (2 * r) * (up - down) / 2
                                 + 0.1 * 0.25 / (2 * r) * (up - down) / 2, rel=1e-12)
    assert drive < 0  # the cords pull the trolley toward position (1)


# -- rope-normal friction, mirror ------------------------------------------------

def test_rope_friction_opposes_the_motion(paper_problem):
    problem = full(paper_problem, "rope_friction")
    trajectory, perf = simulate(problem)
    rope = trajectory.work[:, 1]  # FORCES index of rope_friction
    assert np.all(np.diff(rope) <= 1e-9)  # never does positive work
    p = Params(parameter_values(problem.launcher))
    for direction in (1, -1):
        f = forces(2.0, 10.0 * direction, p, Mode(True, 1, direction), problem.fidelity)
        tension = float(cord_tension(2.0, p, Mode(True, 1, direction), problem.fidelity))
        s_sin_beta = tension / 2 * 0.25 / math.hypot(2.0, 0.25)   # S sin(beta)
        assert float(f["rope_friction"]) == pytest.approx(-direction * 0.1 * s_sin_beta,
                                                          rel=1e-12)
    # the paper's term helps during the power stroke; the corrected one costs energy
    assert perf.energy.friction_rope > 0


def test_mirror_is_the_loading_curve_reflected(paper_problem):
    problem = full(paper_problem, "mirror")
    p = Params(parameter_values(problem.launcher))
    g1 = shipped_cord("paper-d30").loading
    for x in (-0.3, -0.6737, -2.0):
        mode = Mode(True, -1, -1)
        assert float(cord_force(x, p, mode, problem.fidelity)) == pytest.approx(
            -20 * g1.force(abs(x) / 2), rel=1e-12)
        printed = float(cord_force(x, p, mode, "paper"))
        assert printed < -20 * g1.force(abs(x) / 2)  # the paper's: stiffer than the data


# -- thrust decay, eq. (20), against an independent scipy integration -------------

def test_thrust_decay_against_scipy(paper_problem):
    v_s = 60.0
    problem = full(paper_problem, "thrust_decay", **{"uav__thrust_zero_speed": v_s})
    trajectory, _ = simulate(problem)
    m, mu, g, a = 195.0, 0.1, 9.81, math.radians(15.0)
    rho_a = 1.225 * 2.9
    paper_eq37, d, n = (1609.0, -617.95, 81.032), 0.25, 20
    cord = shipped_cord("paper-d30").unloading  # the stroke's curve (x > 0)

    def rhs(_, y):  # the paper's eq. (32) for v < 0, x > 0, with T = T0 (1 - |v|/v_S)
        x, v = y
        r = math.hypot(x, d)
        fe = n * cord.force(x / 2)
        thrust = 250.0 * (1 + v / v_s)
        force = (-(x + mu * d) / (2 * r) * fe - thrust + m * g * math.sin(a)
                 + mu * m * g * math.cos(a) - mu * 0.05 * rho_a * v**2 / 2
                 + 0.4 * rho_a * v**2 / 2)
        return [v, force / m]

    def at_1(_, y):
        return y[0]
    at_1.terminal = True
    assert cord.coefficients == pytest.approx(paper_eq37, rel=1e-3)  # the fit is eq. (37)
    sol = solve_ivp(rhs, (0, 1), [8.0, 0.0], events=at_1, rtol=1e-12, atol=1e-12,
                    method="DOP853")
    event = trajectory.event("position (1)")
    assert event["t"] == pytest.approx(sol.t_events[0][0], rel=1e-8)
    assert event["v"] == pytest.approx(sol.y_events[0][0][1], rel=1e-8)


# -- ISA air density ------------------------------------------------------------

def test_isa_density_at_1000m(paper_problem):
    problem = paper_problem.with_values({"fidelity": "full", "environment.air_density": None,
                                         "environment.altitude": 1000.0})
    # ISA table (ICAO Doc 7488): 1.1116 kg/m^3 at 1000 m
    assert problem.launcher.environment.air_density == pytest.approx(1.1116, abs=1e-4)
    off = full(problem)  # atmosphere off: the altitude is ignored, sea level
    assert off.launcher.environment.air_density == 1.225


# -- the whole full model ---------------------------------------------------------

def test_full_model_energy_audit_closes():
    problem = catapult_opt.load_problem("paper_vs_full")
    assert problem.fidelity == "full"
    trajectory, perf = simulate(problem)
    assert trajectory.failure is None and perf.rest_time > 0
    e = perf.energy
    assert e.kinetic_machine > 0
    assert abs(e.residual) / e.supplied < 1e-6
    # the start position follows the rope geometry: sqrt((2 * 0.8 * 5 + d)^2 - d^2)
    p = Params(parameter_values(problem.launcher))
    assert float(start_position(p, problem.fidelity)) == pytest.approx(
        math.sqrt(8.25**2 - 0.0625), rel=1e-12)


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


@pytest.mark.parametrize("name", ["paper_min_rail", "paper_max_mass"])
def test_optimising_with_fidelity_full_is_verified(optimiser, name):
    problem = catapult_opt.load_problem(name).with_values({"fidelity": "full"})
    result = optimiser.optimise(problem)
    assert result.feasible and result.verified.ok
    for figure in ("rail_length", "release_speed", "peak_acceleration_g"):
        assert result.verified.agreement[figure] <= TOL, figure
    # the optimum re-simulated through the public API gives the reported figure
    d = result.design
    _, perf = simulate(problem.with_values({
        "cords.count": d["cord_count"], "catapult.brake_force": d["brake_force"],
        "catapult.release_position": d["release_position"], "uav.mass": d["uav_mass"]}))
    assert perf.rail_length == pytest.approx(result.rail_length, rel=TOL)


def test_compare_puts_the_paper_beside_the_full_model(paper_run, optimiser):
    from catapult_opt.comparison import compare, comparison_report

    result = compare(catapult_opt.load_problem("paper_vs_full"), optimiser, breakdown=False)
    # the paper column is the paper's example itself (same inputs, sea-level ISA density),
    # simulated on paper_vs_full's finer output grid: equal to the integrator's error
    _, paper = paper_run
    row = result.paper.row()
    for figure in ("release_speed", "peak_acceleration_g", "rail_length"):
        assert row[figure] == pytest.approx(getattr(paper, figure), rel=1e-7)
    assert result.paper.launch_mass.verified
    free = result.full.free_launch_mass
    assert free.verified and free.mass < result.paper.launch_mass.mass
    # independent check of the full model's launch mass: 0.5 kg more falls short of 30 m/s
    problem = catapult_opt.load_problem("paper_vs_full")
    _, at = simulate(problem.with_values({"uav.mass": free.mass}))
    _, heavier = simulate(problem.with_values({"uav.mass": free.mass + 0.5}))
    assert at.release_speed == pytest.approx(30.0, rel=TOL)
    assert heavier.release_speed < 30.0
    assert "Heaviest UAV launched at 30.00 m/s" in comparison_report(result)


def test_peak_between_samples_is_refined():
    """The dead-centre spike of paper_vs_full: 2 ms samples, refined, match 0.2 ms samples."""
    problem = catapult_opt.load_problem("paper_vs_full")
    _, fine = simulate(problem)                                    # 0.2 ms output grid
    _, coarse = simulate(problem.with_values({"simulation.step": 2e-3}))
    assert fine.peak_acceleration_g > 15.0                         # the spike, not the start
    assert coarse.peak_acceleration_g == pytest.approx(fine.peak_acceleration_g, rel=1e-6)
