"""environment.headwind and cords.force_scale, against closed forms, in both fidelities."""

import math

import pytest

import catapult_opt
from catapult_opt.problem import from_dict

W_REQUIRED = 30.0   # m/s of airspeed, 1.15 x v_stall below


def thrust_and_drag_problem(fidelity: str, headwind: float):
    """No cord force, no friction, no lift: thrust against drag and gravity along the rail."""
    doc = catapult_opt.load_problem("paper_example").document
    doc = {key: (dict(v) if isinstance(v, dict) else v) for key, v in doc.items()}
    doc["fidelity"] = fidelity
    doc["uav"].update(thrust=3000.0, drag_coefficient=0.4, lift_coefficient=0.0,
                      stall_speed=W_REQUIRED / 1.15)
    doc["catapult"].update(friction=0.0, release_position=-0.5, elevation=2.0)
    none = {"coefficients": {"a1": 0.0, "a2": 0.0, "a3": 0.0}}
    doc["cords"]["curve"] = {"reference_length": 5.0, "max_elongation": 5.5,
                             "loading": none, "unloading": none}
    doc["environment"] = {"air_density": 1.225, "headwind": headwind}
    return from_dict(doc)


def drag_only_launch(m: float, k: float, thrust: float, w: float, travel: float):
    """(time, ground speed) after ``travel`` m of M dU/dt = T - k U |U|, U = V + w, V(0) = 0.

    The airspeed U starts at w.  With a = sqrt(T/k) and b = sqrt(T k)/M, a
    headwind gives U = a tanh(b t + atanh(w/a)); a tailwind (w < 0) first
    pushes, U = a tan(b t + atan(w/a)) until U = 0 at t1, then
    U = a tanh(b (t - t1)).  The ground distance, the integral of U - w, is in
    closed form; the time at ``travel`` is its root, found by bisection.
    """
    a, b = math.sqrt(thrust / k), math.sqrt(thrust * k) / m

    if w >= 0:
        c = math.atanh(w / a)

        def state(t):
            return (m / k * (math.log(math.cosh(b * t + c)) - math.log(math.cosh(c))) - w * t,
                    a * math.tanh(b * t + c) - w)
    else:
        c = math.atan(w / a)
        t1 = -c / b
        s1 = -m / k * (math.log(math.cos(b * t1 + c)) - math.log(math.cos(c))) - w * t1

        def state(t):
            if t <= t1:
                return (-m / k * (math.log(math.cos(b * t + c)) - math.log(math.cos(c))) - w * t,
                        a * math.tan(b * t + c) - w)
            return (s1 + m / k * math.log(math.cosh(b * (t - t1))) - w * (t - t1),
                    a * math.tanh(b * (t - t1)) - w)

    lo, hi = 0.0, 10.0
    for _ in range(200):  # the distance grows with t
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if state(mid)[0] < travel else (lo, mid)
    return lo, state(lo)[1]


@pytest.mark.parametrize("fidelity", ["paper", "full"])
@pytest.mark.parametrize("headwind", [-3.0, 0.0, 4.0])
def test_headwind_against_the_closed_form_of_a_drag_only_launch(fidelity, headwind):
    """Thrust against drag on the airspeed (and gravity along the rail), no cord force."""
    problem = thrust_and_drag_problem(fidelity, headwind)
    trajectory, perf = catapult_opt.simulate(problem)
    m, k = 195.0, 0.4 * 1.225 * 2.9 / 2
    t_net = 3000.0 - m * 9.81 * math.sin(math.radians(2.0))
    travel = trajectory.start_position + 0.5
    t_release, ground = drag_only_launch(m, k, t_net, headwind, travel)
    assert perf.release_time == pytest.approx(t_release, rel=1e-8)
    assert perf.release_speed == pytest.approx(ground, rel=1e-8)
    # the requirement is on the airspeed: the ground speed needed falls by w
    assert perf.required_release_speed == pytest.approx(W_REQUIRED - headwind, rel=1e-12)
    assert perf.margins["release_speed"] == pytest.approx(ground - (W_REQUIRED - headwind),
                                                          rel=1e-7)
    # drag's work: the change of kinetic energy it accounts for closes the audit
    assert abs(perf.energy.residual) < 1e-6 * perf.energy.supplied


def test_headwind_lowers_the_speed_needed_in_the_optimiser():
    """The heaviest UAV: a 3 m/s headwind lets it leave 3 m/s slower, so it is heavier."""
    problem = catapult_opt.load_problem("paper_max_mass")
    calm = catapult_opt.optimise(problem)
    windy = catapult_opt.optimise(problem.with_values({"environment.headwind": 3.0}))
    assert calm.feasible and windy.feasible
    assert windy.design["uav_mass"] > calm.design["uav_mass"]
    perf = windy.verified.performance
    assert perf.required_release_speed == pytest.approx(30.00005 - 3.0, rel=1e-9)
    assert perf.margins["release_speed"] >= 0
    assert perf.release_speed < calm.verified.performance.release_speed


@pytest.mark.parametrize("fidelity", ["paper", "full"])
def test_force_scale_multiplies_every_cord_force(paper_problem, fidelity):
    """Scaling the force by s is a cord of s times the stiffness: the same as s times n cords."""
    base = paper_problem if fidelity == "paper" else paper_problem.with_values(
        {"fidelity": "full"})
    scaled = base.with_values({"cords.force_scale": 1.25, "cords.count": 16})
    more = base.with_values({"cords.count": 20})
    _, a = catapult_opt.simulate(scaled)
    _, b = catapult_opt.simulate(more)
    for figure in ("release_speed", "peak_acceleration_g", "rail_length", "rest_time"):
        assert getattr(a, figure) == pytest.approx(getattr(b, figure), rel=1e-9), figure
    assert a.energy.cords == pytest.approx(b.energy.cords, rel=1e-9)


@pytest.mark.parametrize("changes, key", [
    ({"cords.force_scale": 0.0}, "cords.force_scale = 0.0"),
    ({"cords.force_scale": -1.0}, "cords.force_scale = -1.0"),
    ({"environment.headwind": 45.0}, "environment.headwind = 45.0"),
])
def test_bad_values_are_refused_naming_the_key(paper_problem, changes, key):
    with pytest.raises(catapult_opt.ProblemError) as err:
        paper_problem.with_values(changes)
    assert any(e.startswith(key) for e in err.value.errors), err.value.errors
