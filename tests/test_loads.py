"""Structural loads against closed forms, and the load requirements in the optimiser."""

import math

import numpy as np
import pytest

import catapult_opt
from catapult_opt.cords import shipped_cord
from catapult_opt.dynamics import FORCES
from catapult_opt.problem import from_dict

N, MU, D, T, M, ALPHA = 20, 0.1, 0.25, 250.0, 195.0, math.radians(15.0)


def test_hold_back_load_is_the_static_balance_at_the_start(paper_run):
    """The pin holds the cords' rail component, the thrust and the paper's rope term, less gravity.

    Paper model at x0 = 8 m, v = 0: n F1(x0/2) (x0 + mu d) / (2 r0) + T - M g sin(alpha);
    friction does not help the pin.
    """
    trajectory, perf = paper_run
    x0 = trajectory.start_position
    r0 = math.hypot(x0, D)
    fe = N * shipped_cord("paper-d30").unloading.force(x0 / 2)
    expected = fe * (x0 + MU * D) / (2 * r0) + T - M * 9.81 * math.sin(ALPHA)
    assert perf.loads.hold_back_load == pytest.approx(expected, rel=1e-12)


def test_hold_back_load_under_the_full_model_excludes_friction(paper_problem):
    """Full model: the rope-normal term is friction here, so the pin holds S x0/r0 + T - M g sin."""
    problem = paper_problem.with_values({"fidelity": "full"})
    trajectory, perf = catapult_opt.simulate(problem)
    x0 = trajectory.start_position
    r0 = math.hypot(x0, D)
    x1 = (r0 - D) / 2   # rope geometry, no pre-stretch
    s = N * shipped_cord("paper-d30").unloading.force(x1) / 2
    assert perf.loads.hold_back_load == pytest.approx(
        s * x0 / r0 + T - M * 9.81 * math.sin(ALPHA), rel=1e-12)


def test_rope_tension_is_half_the_cord_force_through_the_2_to_1_reeving(paper_run):
    trajectory, perf = paper_run
    loads = trajectory.loads()
    np.testing.assert_allclose(loads["rope_tension"], loads["cord_tension"] / 2, rtol=1e-15)
    # at the start the cords are at their most stretched on the unloading curve (eq. 29)
    at_start = N * shipped_cord("paper-d30").unloading.force(trajectory.start_position / 2)
    assert perf.loads.peak_cord_tension == pytest.approx(at_start, rel=1e-12)
    assert perf.loads.peak_rope_tension == pytest.approx(at_start / 2, rel=1e-12)
    # pulley (9): the two legs, one to the trolley at angle beta, one along the rail
    x0 = trajectory.start_position
    assert perf.loads.peak_pulley_load == pytest.approx(
        at_start / 2 * math.sqrt(2 + 2 * x0 / math.hypot(x0, D)), rel=1e-12)


def test_brake_energy_is_its_work_in_the_audit_and_mu_f_br_times_the_path(paper_run):
    """After release the brake's friction is mu F_BR along every metre the trolley travels."""
    trajectory, perf = paper_run
    assert perf.loads.until == "rest"
    audit_work = -trajectory.work[-1, FORCES.index("brake")]
    assert perf.loads.brake_energy == pytest.approx(audit_work, rel=1e-12)
    after = ~trajectory.aboard
    path = np.sum(np.abs(np.diff(trajectory.x[after])))   # turning points are samples
    assert perf.loads.brake_energy == pytest.approx(MU * 4000.0 * path, rel=1e-7)
    assert perf.loads.peak_brake_power == pytest.approx(
        MU * 4000.0 * np.max(np.abs(trajectory.v[after])), rel=1e-9)


def test_trolley_deceleration_and_slider_speed(paper_run):
    trajectory, perf = paper_run
    after = ~trajectory.aboard
    assert perf.loads.peak_trolley_deceleration_g == pytest.approx(
        np.max(np.abs(trajectory.a[after])) / 9.81, rel=1e-12)
    assert perf.loads.peak_trolley_deceleration_g > 20   # tens of g once the UAV has gone
    # x1 = x/2 in the paper's model: the slider runs at half the trolley's speed
    assert perf.loads.peak_slider_speed == pytest.approx(np.max(np.abs(trajectory.v)) / 2,
                                                         rel=1e-12)


def free_length_problem(**requirements):
    doc = dict(catapult_opt.load_problem("paper_min_rail").document)
    doc["optimise"] = dict(doc["optimise"], variables=dict(
        doc["optimise"]["variables"], **{"cords.free_length": {"min": 4.0, "max": 7.0}}))
    doc["uav"] = dict(doc["uav"], mass=160.0)
    doc["requirements"] = dict(doc["requirements"], **requirements)
    return from_dict(doc)


@pytest.mark.parametrize("key, limit, figure", [
    ("max_rope_tension", 15000.0, "peak_rope_tension"),
    ("max_trolley_deceleration", 70.0, "peak_trolley_deceleration_g")])
def test_load_limit_below_the_nominal_peak_is_respected_in_simulation(key, limit, figure):
    free = catapult_opt.optimise(free_length_problem())
    _, unlimited = catapult_opt.simulate(free.design_problem())
    assert getattr(unlimited.loads, figure) > limit   # the limit bites
    result = catapult_opt.optimise(free_length_problem(**{key: limit}))
    assert result.feasible and result.verified.ok
    # the verification (to the farthest point) and an independent run to rest both keep it
    assert result.verified.performance.margins[key.replace("max_", "")] >= 0
    _, perf = catapult_opt.simulate(result.design_problem())
    assert getattr(perf.loads, figure) <= limit
    assert result.rail_length >= free.rail_length - 1e-9   # a limit costs rail, never gains
