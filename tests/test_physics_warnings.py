"""Physics warnings at the point of use: printed, in the JSON, errors under --strict."""

import copy
import csv
import json

import pytest
import yaml

from catapult_opt.cli import main
from catapult_opt.dynamics import parameter_values
from catapult_opt.energy import EnergyAudit
from catapult_opt.performance import simulate
from catapult_opt.problem import from_dict, load_problem, resolve, shipped_problems
from catapult_opt.validity import RESIDUAL_FLOOR, result_warnings

EXAMPLE = yaml.safe_load(resolve("paper_example").read_text())


def document(**changes) -> dict:
    doc = copy.deepcopy(EXAMPLE)
    for path, value in changes.items():
        group, key = path.split("__")
        doc.setdefault(group, {})[key] = value
    return doc


def write(tmp_path, doc, name="p.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return path


def keys(perf) -> set:
    return {w.key for w in perf.warnings}


def test_a_pulley_offset_of_10_m_is_no_longer_printed_as_ok(tmp_path, capsys):
    path = write(tmp_path, document(catapult__pulley_offset=10.0, uav__stall_speed=15.0))
    out = tmp_path / "run.json"
    assert main(["simulate", str(path), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    e = data["energy"]
    # the audit itself says energy is created: E_KF > A_C + A_T
    assert e["kinetic"] > e["cords"] + e["thrust"]
    warned = {w["key"]: w for w in data["warnings"]}
    assert warned["efficiency"]["value"] == pytest.approx(e["kinetic"] / (e["cords"]
                                                                         + e["thrust"]))
    assert warned["catapult.pulley_offset"]["value"] == 10.0
    assert warned["energy.friction_rope"]["value"] == pytest.approx(e["friction_rope"])
    assert "Warnings: the model is outside its range" in text
    assert "all requirements hold - but the model is outside its range" in text
    # --strict refuses the input before any work
    assert main(["simulate", "--strict", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "--strict: catapult.pulley_offset = 10 m" in captured.err


def test_maximise_efficiency_over_the_offset_is_flagged_and_refused_under_strict(tmp_path,
                                                                               capsys):
    doc = copy.deepcopy(EXAMPLE)
    doc["uav"]["stall_speed"] = 5.0
    doc["optimise"] = {"objective": "maximise efficiency",
                       "variables": {"catapult.pulley_offset": {"min": 0.1, "max": 100.0}}}
    path = write(tmp_path, doc)
    out = tmp_path / "opt.json"
    assert main(["optimise", str(path), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "OPTIMUM (verified by simulation) - but the model is outside its range" in text
    data = json.loads(out.read_text())
    assert data["objective"]["value"] > 1
    assert {"efficiency", "catapult.pulley_offset"} <= {w["key"] for w in data["warnings"]}
    assert main(["optimise", "--strict", str(path)]) == 2  # the first guess is fine: d = 0.25
    assert "--strict: the model is outside its range (3 warning(s) above)" in \
        capsys.readouterr().err


@pytest.mark.parametrize("name", shipped_problems())
def test_the_shipped_problems_raise_no_warning(name):
    problem = load_problem(name)
    _, perf = simulate(problem)
    assert perf.warnings == ()


def test_the_full_model_takes_a_large_offset_without_creating_energy():
    problem = from_dict({**document(catapult__pulley_offset=10.0), "fidelity": "full"})
    _, perf = simulate(problem)
    assert perf.energy.kinetic < perf.energy.supplied and perf.warnings == ()


@pytest.mark.parametrize("elevation, warned", [(6.9, True), (7.0, False), (20.0, False),
                                               (30.0, True)])
def test_elevations_outside_the_papers_range_are_flagged(elevation, warned):
    _, perf = simulate(from_dict(document(catapult__elevation=elevation)))
    assert ("catapult.elevation" in keys(perf)) is warned


def test_a_release_speed_beyond_the_papers_is_flagged():
    _, perf = simulate(from_dict(document(uav__mass=20.0)))
    assert perf.release_speed > 45.0 and "release.speed" in keys(perf)


def test_thrust_decaying_below_zero_is_flagged():
    doc = document(uav__thrust_zero_speed=20.0)
    doc["fidelity"] = "full"
    _, perf = simulate(from_dict(doc))
    assert perf.release_speed > 20.0 and "uav.thrust_zero_speed" in keys(perf)


@pytest.mark.parametrize("residual, warned", [(1e-3, True), (0.5 * RESIDUAL_FLOOR, False)])
def test_an_energy_balance_that_does_not_close_is_flagged(residual, warned):
    problem = load_problem("paper_example")
    _, perf = simulate(problem)
    e = perf.energy
    # the same audit with the drag's work off by the residual (a share of the supply)
    bad = EnergyAudit(e.cords, e.thrust, e.kinetic, e.gravity, e.friction_rail,
                      e.friction_lift, e.friction_rope, e.drag - residual * e.supplied)
    found = result_warnings(problem.fidelity, parameter_values(problem.launcher), bad, 30.0,
                            0.0, 1e-10)
    assert ("energy.residual_relative" in {w.key for w in found}) is warned


def test_a_sweep_marks_the_points_outside_the_range_and_fails_under_strict(tmp_path, capsys):
    out = tmp_path / "s.csv"
    args = ["sweep", "paper_example", "--task", "simulate", "--vary",
            "catapult.pulley_offset=0.25,10", "--csv", str(out)]
    assert main(args) in (0, 1)
    assert "Warnings: 1 point(s) outside the model's range" in capsys.readouterr().out
    messages = {float(r["catapult.pulley_offset"]): r["message"]
                for r in csv.DictReader(out.open())}
    assert "warning: " not in messages[0.25]
    assert "warning: catapult.pulley_offset = 10 m" in messages[10.0]
    assert "warning: efficiency = " in messages[10.0]
    assert main([*args, "--strict"]) == 2
