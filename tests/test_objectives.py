"""The other objectives and requirements, each against simulation or enumeration."""

import numpy as np
import pytest

import catapult_opt
from catapult_opt.atmosphere import stall_speed
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import simulate
from catapult_opt.problem import from_dict

TOL = 1e-3
BASE = catapult_opt.load_problem("paper_min_rail")


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


def variant(objective, variables, **changes):
    doc = dict(BASE.document)
    doc["optimise"] = dict(doc["optimise"], objective=objective, variables=variables)
    for path, value in changes.items():
        group, key = path.split(".")
        doc[group] = dict(doc[group], **{key: value})
    return from_dict(doc)


def test_min_peak_acceleration_matches_enumeration(optimiser):
    problem = variant("minimise peak_acceleration", {"cords.count": {"min": 10, "max": 20}},
                      **{"uav.mass": 140.0, "cords.count": 18,
                         "catapult.release_position": -0.5})
    result = optimiser.optimise(problem)
    brute = {}
    for n in range(10, 21):
        _, perf = simulate(problem.with_values({"cords.count": n}))
        if perf.feasible:
            brute[n] = perf.peak_acceleration_g
    assert set(result.feasible_counts) == set(brute)
    assert result.design["cord_count"] == min(brute, key=brute.get)
    assert result.objective == pytest.approx(min(brute.values()), rel=TOL)


def test_min_cord_count_is_the_fewest_that_can_launch(optimiser):
    problem = variant("minimise cords.count", {"cords.count": {"min": 10, "max": 20},
                                               "catapult.release_position":
                                                   {"min": -3.0, "max": -0.5}},
                      **{"uav.mass": 140.0, "cords.count": 18})
    result = optimiser.optimise(problem)
    n = result.design["cord_count"]
    assert result.feasible and result.objective == n
    # one cord fewer cannot reach 30 m/s at any release point of a coarse grid
    for x_release in np.linspace(-3.0, -0.5, 11):
        _, perf = simulate(problem.with_values({"cords.count": n - 1,
                                                "catapult.release_position": x_release}))
        assert not perf.feasible


def test_max_efficiency_beats_a_grid_of_release_points(optimiser):
    problem = variant("maximise efficiency", {"catapult.release_position":
                                              {"min": -3.0, "max": -0.5}})
    result = optimiser.optimise(problem)
    assert result.feasible
    simulated = result.verified.performance.energy.efficiency
    assert result.objective == pytest.approx(simulated, rel=TOL)
    for x_release in np.linspace(-3.0, -0.5, 6):
        _, perf = simulate(problem.with_values({"catapult.release_position": x_release}))
        if perf.feasible:
            assert simulated >= perf.energy.efficiency * (1 - 1e-9)


def test_stall_speed_from_lift_grows_with_the_mass(optimiser):
    problem = variant("maximise uav.mass", {"uav.mass": {"min": 50.0, "max": 400.0}},
                      **{"uav.stall_speed": None, "uav.max_lift_coefficient": 1.4})
    result = optimiser.optimise(problem)
    assert result.feasible
    mass = result.design["uav_mass"]
    v_stall = stall_speed(mass, 9.81, 1.225, 2.9, 1.4)   # sqrt(2 m g / (rho A CL))
    perf = result.verified.performance
    assert perf.stall_speed == pytest.approx(v_stall, rel=1e-12)
    assert perf.release_speed == pytest.approx(1.15 * v_stall, rel=TOL)


def test_rail_limit_that_cannot_be_met_is_diagnosed(optimiser):
    problem = variant("maximise uav.mass", {"uav.mass": {"min": 50.0, "max": 400.0},
                                            "catapult.release_position":
                                                {"min": -3.0, "max": -0.5}},
                      **{"requirements.max_rail_length": 9.3})
    result = optimiser.optimise(problem)
    assert not result.feasible
    rail = result.verified.performance.rail_length
    assert rail > 9.3
    text = "\n".join(result.diagnosis)
    assert f"the rail needed, {rail:.3f} m, is {rail - 9.3:.3f} m longer than the 9.3 m" in text
    assert "release speed" not in text   # met up to the NLP's tolerance: not a cause
