"""Robust design over scenarios, against brute-force enumeration by simulation."""

import numpy as np
import pytest
import yaml

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.dynamics import parameter_values
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import evaluate, simulator_for
from catapult_opt.problem import from_dict
from catapult_opt.scenarios import problems as scenario_problems

TOL = 1e-3  # verification agreement and requirement tolerance of an optimum
AGED_COLD = {"cold": {"cords.force_scale": 1.05}, "aged": {"cords.force_scale": 0.95}}


def shortest_rail(mass: float, scenarios: dict | None, counts=(14, 20)) -> catapult_opt.Problem:
    """paper_min_rail for a lighter UAV: the count and the release point free, the worst rail."""
    doc = dict(catapult_opt.load_problem("paper_min_rail").document)
    doc["optimise"] = dict(doc["optimise"], scenario_objective="worst", variables={
        "cords.count": {"min": counts[0], "max": counts[1]},
        "catapult.release_position": {"min": -1.5, "max": -0.5}})
    doc["uav"] = dict(doc["uav"], mass=mass)
    doc["cords"] = dict(doc["cords"], count=17)
    doc["scenarios"] = scenarios
    return from_dict(doc)


def launch(problem, **values):
    """Performance of ``problem`` simulated to the farthest point, dotted keys changed."""
    p = problem.with_values({k.replace("__", "."): v for k, v in values.items()})
    params = parameter_values(p.launcher)
    return evaluate(simulator_for(p).run(params, until="farthest"), p, params)


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


@pytest.mark.parametrize("name", ["paper_min_rail", "paper_max_mass"])
def test_one_scenario_equal_to_the_nominal_gives_the_nominal_optimum(optimiser, name):
    problem = catapult_opt.load_problem(name)
    alone = Optimiser().optimise(problem)
    twice = optimiser.optimise(problem.with_values(
        {"scenarios": {"same": {"uav.thrust": problem.launcher.uav.thrust}}}))
    assert twice.feasible and twice.verified.ok
    assert set(twice.verified.scenarios) == {"nominal", "same"}
    assert twice.objective == pytest.approx(alone.objective, rel=1e-8)
    for key, value in alone.design.items():
        assert twice.design[key] == pytest.approx(value, rel=1e-8, abs=1e-8), key


def test_robust_optimum_matches_brute_force_over_every_scenario(optimiser):
    """145 kg, cords +-5 %: the nominal optimum's 17 cords fail the aged cords."""
    problem = shortest_rail(145.0, AGED_COLD)
    cases = scenario_problems(problem)
    assert [n for n, _ in cases] == ["nominal", "cold", "aged"]
    nominal = optimiser.optimise(problem.without_scenarios())
    assert nominal.feasible
    d = nominal.design
    failed = [name for name, case in cases if not launch(
        case, cords__count=d["cord_count"], catapult__release_position=d["release_position"]
    ).feasible]
    assert failed == ["aged"]   # the nominal optimum misses the speed with aged cords

    robust = optimiser.optimise(problem)
    assert robust.feasible and robust.verified.ok
    # brute force: a design is feasible when every scenario's launch is; its rail is
    # the longest of them
    brute = {}
    for n in range(14, 21):
        for x_release in np.linspace(-1.5, -0.5, 11):
            perfs = [launch(case, cords__count=n, catapult__release_position=float(x_release))
                     for _, case in cases]
            if all(p.feasible for p in perfs):
                brute.setdefault(n, []).append(max(p.rail_length for p in perfs))
    assert set(robust.feasible_counts) == set(brute)
    best = min(brute, key=lambda n: min(brute[n]))
    assert robust.design["cord_count"] == best == d["cord_count"] + 1
    assert robust.verified.rail_length <= min(brute[best]) * (1 + 1e-9)
    assert robust.rail_length == pytest.approx(robust.verified.rail_length, rel=TOL)
    for n, design in robust.count_designs.items():
        rails = [launch(case, cords__count=n,
                        catapult__release_position=design["release_position"]).rail_length
                 for _, case in cases]
        assert max(rails) <= min(brute[n]) * (1 + 1e-9)
    # every scenario verified; with 18 whole cords and the release point at its bound
    # no requirement is active, and none is reported as binding
    for name, check in robust.verified.scenarios.items():
        assert check.ok and check.performance.feasible, name
    smallest = min(m / abs(check.performance.limits[k])
                   for check in robust.verified.scenarios.values()
                   for k, m in check.performance.margins.items())
    assert smallest > TOL and robust.to_dict()["binding"] == []


def test_shipped_robust_problem_binds_where_the_simulation_says(optimiser):
    """robust_min_rail: the start stretch free, so the worst scenarios sit on their limits."""
    result = optimiser.optimise(catapult_opt.load_problem("robust_min_rail"))
    assert result.feasible and result.verified.ok
    binding = {(b["scenario"], b["requirement"]) for b in result.to_dict()["binding"]}
    scenarios = result.verified.scenarios
    # independently: the smallest relative margin of each requirement, over the scenarios
    for requirement in ("acceleration", "release_speed"):
        name, check = min(scenarios.items(), key=lambda item: item[1].performance.margins[
            requirement] / item[1].performance.limits[requirement])
        margin = check.performance.margins[requirement] / check.performance.limits[requirement]
        assert (margin <= TOL) == ((name, requirement) in binding)
        assert margin >= 0
    assert binding  # the design is pushed onto at least one limit in some scenario
    assert not any(case == "nominal" for case, _ in binding)


def test_worst_objective_is_the_longest_rail_and_nominal_objective_the_nominal_one(optimiser):
    worst = optimiser.optimise(shortest_rail(145.0, AGED_COLD))
    doc = dict(worst.problem.document)
    doc["optimise"] = dict(doc["optimise"], scenario_objective="nominal")
    nominal_case = optimiser.optimise(from_dict(doc))
    rails = {n: v.performance.rail_length for n, v in nominal_case.verified.scenarios.items()}
    assert nominal_case.objective == pytest.approx(rails["nominal"], rel=TOL)
    assert worst.objective == pytest.approx(max(
        v.performance.rail_length for v in worst.verified.scenarios.values()), rel=TOL)
    assert worst.objective >= nominal_case.objective - 1e-9


def test_infeasible_robust_problem_names_the_scenario_and_the_requirement(optimiser):
    """125 kg: 15 cords miss the speed with aged cords, 16 break 10 g with cold ones."""
    result = optimiser.optimise(shortest_rail(125.0, AGED_COLD, counts=(10, 20)))
    assert not result.feasible
    text = "\n".join(result.diagnosis)
    scenarios = result.verified.scenarios
    failing = {name: v.performance.failing(TOL) for name, v in scenarios.items()}
    assert any(failing.values())
    for name, requirements in failing.items():
        perf = scenarios[name].performance
        for requirement in requirements:
            margin = perf.margins[requirement]
            assert f"in scenario {name!r}" in text
            if requirement == "release_speed":
                assert f"is {-margin:.2f} m/s short" in text
            if requirement == "acceleration":
                assert f"limit by {-margin:.2f} g" in text
    # each count can meet the requirements of some scenarios, never of all: checked by
    # simulation at the counts either side of the nominal optimum, at every release point
    for n in (15, 16):
        for x_release in np.linspace(-1.5, -0.5, 6):
            assert not all(launch(case, cords__count=n,
                                  catapult__release_position=float(x_release)).feasible
                           for _, case in scenario_problems(result.problem))


BAD = [
    ({"cold": {"cords.force_scal": 1.05}}, ["scenarios.cold.cords.force_scal",
                                             "did you mean 'cords.force_scale'"]),
    ({"cold": {"cords.count": 12}}, ["scenarios.cold.cords.count", "design variable"]),
    ({"cold": {}}, ["scenarios.cold = {}", "expected a mapping"]),
    ({"cold": {"cords.force_scale": "stiff"}}, ["scenarios.cold.cords.force_scale = 'stiff'"]),
    ({"cold": {"cords.force_scale": -1.0}}, ["scenarios.cold: ", "cords.force_scale = -1.0"]),
    ({"nominal": {"uav.mass": 150.0}}, ["scenarios.nominal", "other than 'nominal'"]),
    ({"cold": {"optimise.substeps": 3}}, ["scenarios.cold.optimise.substeps", "not a numeric"]),
    ([1, 2], ["scenarios = [1, 2]", "expected a mapping"]),
]


@pytest.mark.parametrize("section, fragments", BAD, ids=[b[1][0] for b in BAD])
def test_bad_scenarios_section_is_exit_2_naming_the_key(tmp_path, capsys, section, fragments):
    doc = yaml.safe_load(catapult_opt.problem.resolve("paper_min_rail").read_text())
    doc["scenarios"] = section
    path = tmp_path / "robust.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["optimise", str(path)]) == 2
    err = capsys.readouterr().err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert "Traceback" not in err
