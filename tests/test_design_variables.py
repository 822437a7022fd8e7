"""The design variables cords.free_length and catapult.pulley_offset, against enumeration.

Each optimum is checked against a brute-force grid of simulations (the
event-driven simulator, independent of the NLP), as the cord-count test in
test_optimise does, and each variable is swept.
"""

import numpy as np
import pytest

import catapult_opt
from catapult_opt.dynamics import parameter_values
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import evaluate, simulator_for
from catapult_opt.problem import from_dict
from catapult_opt.sweeps import sweep

TOL = 1e-3   # verification agreement and requirement tolerance of an optimum
REL = 1e-6   # a sweep point against a single optimise (warm and cold IPOPT solves)


def variant(name: str, objective: str, variables: dict, **changes) -> catapult_opt.Problem:
    doc = dict(catapult_opt.load_problem(name).document)
    doc["optimise"] = dict(doc["optimise"], objective=objective, variables=variables)
    problem = from_dict(doc)
    return problem.with_values(changes) if changes else problem


def launch(problem, **values):
    """The simulated performance of ``problem`` with dotted keys changed (to point (3))."""
    p = problem.with_values({k.replace("__", "."): v for k, v in values.items()})
    params = parameter_values(p.launcher)
    return evaluate(simulator_for(p).run(params, until="farthest"), p, params)


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


@pytest.fixture(scope="module")
def free_length_problem():
    """The shortest rail of the paper's catapult with the cords' free length free."""
    return variant("paper_min_rail", "minimise rail_length",
                   {"cords.free_length": {"min": 3.0, "max": 8.0},
                    "catapult.release_position": {"min": -3.0, "max": -0.3}})


def test_free_length_optimum_beats_a_grid_of_simulations(optimiser, free_length_problem):
    result = optimiser.optimise(free_length_problem)
    assert result.feasible and result.verified.ok
    b0 = result.design["free_length"]
    assert 3.0 < b0 < 8.0   # an interior optimum: shorter cords store too little energy
    rail = result.verified.performance.rail_length
    brute = {}
    for length in np.round(np.arange(4.0, 6.01, 0.1), 10):
        for x_release in np.linspace(-3.0, -0.3, 10):
            perf = launch(free_length_problem, cords__free_length=float(length),
                          catapult__release_position=float(x_release))
            if perf.feasible:
                brute[(float(length), float(x_release))] = perf.rail_length
    assert brute, "the enumeration found no feasible design"
    best = min(brute, key=brute.get)
    # the optimum is no longer than any feasible grid point, and it lies within a
    # grid step of the best of them
    assert rail <= brute[best] * (1 + 1e-9)
    assert abs(best[0] - b0) <= 0.1 + 1e-9
    assert best[1] == result.design["release_position"] == pytest.approx(-0.3, abs=1e-6)
    # the grid point just below the optimum's length cannot reach the release speed
    shorter = launch(free_length_problem, cords__free_length=b0 - 0.05,
                     catapult__release_position=-0.3)
    assert shorter.margins["release_speed"] < 0
    # the design as reported re-simulates to the verified rail
    again = launch(free_length_problem, cords__free_length=b0, catapult__release_position=-0.3)
    assert again.rail_length == pytest.approx(rail, rel=1e-9)
    assert again.margins["release_speed"] >= 0 and again.margins["acceleration"] >= 0


def heaviest(problem, d: float) -> float:
    """The heaviest UAV that meets every requirement at pulley offset d, by bisection."""
    lo, hi = 165.0, 200.0
    assert launch(problem, catapult__pulley_offset=d, uav__mass=lo).feasible
    assert not launch(problem, catapult__pulley_offset=d, uav__mass=hi).feasible
    for _ in range(22):  # 35 kg / 2^22: 1e-5 kg
        mid = (lo + hi) / 2
        if launch(problem, catapult__pulley_offset=d, uav__mass=mid).feasible:
            lo = mid
        else:
            hi = mid
    return lo


def test_pulley_offset_optimum_beats_a_grid_of_simulations(optimiser):
    """Under the paper's model the release speed peaks at an offset of about 0.2 m."""
    problem = variant("paper_max_mass", "maximise uav.mass",
                      {"uav.mass": {"min": 50.0, "max": 400.0},
                       "catapult.pulley_offset": {"min": 0.05, "max": 1.0}})
    result = optimiser.optimise(problem)
    assert result.feasible and result.verified.ok
    d, mass = result.design["pulley_offset"], result.design["uav_mass"]
    assert 0.05 < d < 1.0    # interior
    grid = [float(v) for v in np.round(np.arange(0.05, 0.5, 0.05), 10)]
    brute = {g: heaviest(problem, g) for g in grid}
    best = max(brute, key=brute.get)
    # within the verification tolerance of the best grid point (the back-off keeps a
    # verified optimum about 1e-4 inside the limit the simulation allows), and no
    # grid point much better: the optimum of d is found, not a bound
    assert mass >= brute[best] * (1 - TOL)
    assert mass <= brute[best] * (1 + TOL)
    assert abs(best - d) <= 0.05 + 1e-9
    # pushed to the mass the simulation allows, the optimum's offset beats every grid offset
    assert heaviest(problem, d) >= brute[best] * (1 - 1e-6)
    # the reported design launches in simulation, and 0.1 % more mass does not
    assert launch(problem, catapult__pulley_offset=d, uav__mass=mass).feasible
    assert not launch(problem, catapult__pulley_offset=d, uav__mass=mass * (1 + TOL)).feasible


@pytest.mark.parametrize("path, key, bounds", [
    ("cords.free_length", "free_length", {"min": 3.0, "max": 8.0}),
    ("catapult.pulley_offset", "pulley_offset", {"min": 0.05, "max": 1.0})])
def test_new_design_variables_sweep_point_by_point(path, key, bounds):
    problem = variant("paper_min_rail", "minimise rail_length",
                      {path: bounds, "catapult.release_position": {"min": -3.0, "max": -0.3}})
    table = sweep(problem, {"uav.mass": [160.0, 170.0]})
    assert table.unit(f"design.{key}") == "m"
    for row in table.rows:
        single = Optimiser().optimise(problem.with_values({"uav.mass": row["uav.mass"]}))
        assert row["verified"] is single.feasible is True
        assert row["objective"] == pytest.approx(single.objective, rel=REL)
        # at an interior optimum the objective is stationary in the variable, so a
        # difference of REL in the objective allows about sqrt(REL) in the variable
        assert row[f"design.{key}"] == pytest.approx(single.design[key], rel=10 * REL**0.5)
        # the row's figures are the re-simulation's
        perf = launch(problem, uav__mass=row["uav.mass"], **{
            path.replace(".", "__"): row[f"design.{key}"],
            "catapult__release_position": row["design.release_position"]})
        assert perf.rail_length == pytest.approx(row["rail_length"], rel=1e-6)


@pytest.mark.parametrize("bounds, fragment", [
    ({"min": -1.0, "max": 6.0}, "optimise.variables.cords.free_length.min = -1.0"),
    ({"min": 6.0, "max": 4.0}, "min = 6.0 is above max = 4.0"),
    ({"min": 6.0, "max": 8.0}, "exclude the value given, cords.free_length = 5.0 (m)")])
def test_free_length_bounds_are_validated(bounds, fragment):
    with pytest.raises(catapult_opt.ProblemError) as err:
        variant("paper_min_rail", "minimise rail_length", {"cords.free_length": bounds})
    assert any(fragment in e for e in err.value.errors), err.value.errors
