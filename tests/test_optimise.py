"""The optimiser on the paper's problems, checked by simulation and enumeration."""

import json

import numpy as np
import pytest

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import simulate

TOL = 1e-3  # the NLP's figures must agree with the re-simulation to 0.1 %


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


@pytest.fixture(scope="module")
def min_rail(optimiser):
    return optimiser.optimise(catapult_opt.load_problem("paper_min_rail"))


def test_min_rail_is_about_9m_with_20_cords(min_rail):
    assert min_rail.feasible
    assert 8.5 <= min_rail.rail_length <= 9.5
    assert min_rail.design["cord_count"] == 20
    assert isinstance(min_rail.design["cord_count"], int)


def test_min_rail_is_verified_by_simulation(min_rail):
    check = min_rail.verified
    assert check.ok
    for figure in ("rail_length", "release_speed", "peak_acceleration_g"):
        assert check.agreement[figure] <= TOL, figure
    assert check.performance.rail_length == pytest.approx(min_rail.rail_length, rel=TOL)
    assert all(m >= -TOL for m in check.performance.margins.values())


def test_min_rail_design_simulates_to_the_reported_figures(min_rail):
    # an independent re-simulation from the reported design, through the public API
    problem = catapult_opt.load_problem("paper_min_rail")
    d = min_rail.design
    changed = problem.with_values({"cords.count": d["cord_count"],
                                   "catapult.brake_force": d["brake_force"],
                                   "catapult.release_position": d["release_position"]})
    _, perf = simulate(changed)
    assert perf.rail_length == pytest.approx(min_rail.rail_length, rel=TOL)
    assert perf.feasible


def test_max_mass_is_about_175kg(optimiser):
    result = optimiser.optimise(catapult_opt.load_problem("paper_max_mass"))
    assert result.feasible and result.verified.ok
    mass = result.design["uav_mass"]
    assert 170 <= mass <= 185
    assert result.objective == mass
    for figure in ("rail_length", "release_speed", "peak_acceleration_g"):
        assert result.verified.agreement[figure] <= TOL
    # the reported mass launches in simulation, with every margin >= 0 ...
    assert result.verified.performance.feasible
    assert result.to_dict()["verified"]["requirements_met"] is True
    problem = catapult_opt.load_problem("paper_max_mass")
    _, at_optimum = simulate(problem.with_values({"uav.mass": mass}))
    assert at_optimum.feasible
    # ... and is within 0.1 % of the heaviest that does: 0.1 % more fails the speed
    _, heavier = simulate(problem.with_values({"uav.mass": mass * (1 + TOL)}))
    assert heavier.margins["release_speed"] < 0


def test_integer_optimum_matches_brute_force_enumeration(optimiser):
    """Counts 14-19 and a free release position, against a grid of simulations."""
    base = catapult_opt.load_problem("paper_min_rail")
    doc = dict(base.document)
    doc["optimise"] = dict(doc["optimise"], variables={
        "cords.count": {"min": 14, "max": 19},
        "catapult.release_position": {"min": -1.5, "max": -0.5}})
    doc["uav"] = dict(doc["uav"], mass=140.0)
    doc["cords"] = dict(doc["cords"], count=17)
    problem = catapult_opt.problem.from_dict(doc)
    result = optimiser.optimise(problem)
    brute = {}
    for n in range(14, 20):
        rails = []
        for x_release in np.linspace(-1.5, -0.5, 11):
            _, perf = simulate(problem.with_values({"cords.count": n,
                                                    "catapult.release_position": x_release}))
            if perf.feasible:
                rails.append(perf.rail_length)
        if rails:
            brute[n] = min(rails)
    assert brute, "the enumeration found no feasible design"
    assert set(result.feasible_counts) == set(brute)
    for n, design in result.count_designs.items():
        # the NLP's design for each count, re-simulated, beats every grid point
        _, perf = simulate(problem.with_values({
            "cords.count": n, "catapult.release_position": design["release_position"]}))
        # requirements hold up to the NLP's verified tolerance (0.1 % of each limit)
        assert perf.margins["release_speed"] >= -TOL * 30.0
        assert perf.margins["acceleration"] >= -TOL * 10.0
        assert perf.rail_length <= brute[n] * (1 + 1e-9)
        assert result.feasible_counts[n] == pytest.approx(perf.rail_length, rel=TOL)
    assert result.design["cord_count"] == min(brute, key=brute.get)
    assert result.verified.performance.rail_length <= min(brute.values()) * (1 + 1e-9)


def test_infeasible_problem_is_diagnosed(optimiser, tmp_path, capsys):
    problem = catapult_opt.load_problem("paper_min_rail").with_values(
        {"uav.stall_speed": 40.0})
    result = optimiser.optimise(problem)
    assert not result.feasible
    text = "\n".join(result.diagnosis)
    # the best design found falls short of 1.15 * 40 = 46 m/s by the simulated amount
    perf = result.verified.performance
    assert perf.margins["release_speed"] < -10
    assert (f"release speed {perf.release_speed:.2f} m/s is "
            f"{-perf.margins['release_speed']:.2f} m/s short of the 46.00 m/s needed") in text
    assert "acceleration" not in text  # the limit that holds is not blamed
    # and from the command line: exit code 1, no traceback, the diagnosis printed
    path = tmp_path / "fast_uav.yaml"
    path.write_text(catapult_opt.problem.resolve("paper_min_rail").read_text()
                    .replace("stall_speed: 26.087", "stall_speed: 40.0"))
    assert main(["optimise", str(path)]) == 1
    out = capsys.readouterr()
    assert "INFEASIBLE" in out.out and "m/s short of the 46.00 m/s needed" in out.out
    assert "Traceback" not in out.err


def test_second_solve_of_a_structure_rebuilds_nothing(optimiser):
    problem = catapult_opt.load_problem("paper_max_mass")
    first = optimiser.optimise(problem)
    again = optimiser.optimise(problem.with_values({"uav.thrust": 300.0}))
    assert again.solver["build_time"] == 0.0
    assert again.design["uav_mass"] > first.design["uav_mass"]  # more thrust, more mass


def test_cli_optimise_json(tmp_path):
    out = tmp_path / "opt.json"
    assert main(["optimise", "paper_max_mass", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert isinstance(data["design"]["cord_count"], int)
    for key in ("brake_force", "release_position", "uav_mass"):
        assert isinstance(data["design"][key], float)
    assert set(data["feasible_counts"]) == {"20"}
    assert data["verified"]["ok"] is True
    assert data["verified"]["margins"]["release_speed"] >= -TOL * 30
    assert data["solver"]["iterations"] > 0 and data["solver"]["time"] > 0
    assert data["objective"]["value"] == pytest.approx(data["design"]["uav_mass"])


def test_design_file_re_simulates_to_the_verified_figures(tmp_path, capsys):
    design = tmp_path / "optimum.yaml"
    assert main(["optimise", "paper_min_rail", "--design", str(design)]) == 0
    capsys.readouterr()
    out = tmp_path / "check.json"
    assert main(["simulate", str(design), "--json", str(out)]) == 0   # meets every requirement
    data = json.loads(out.read_text())
    reference = Optimiser().optimise(catapult_opt.load_problem("paper_min_rail"))
    assert data["rail_length"] == pytest.approx(
        reference.verified.performance.rail_length, rel=1e-9)
    assert data["release"]["position"] == pytest.approx(reference.design["release_position"],
                                                        abs=1e-12)
