"""`catapult-opt simulate` as a user meets it: JSON keys, shipped names, clear errors."""

import json
import subprocess
import sys

import pytest

from catapult_opt.cli import main
from catapult_opt.problem import resolve

REQUIRED_KEYS = ["release.time", "release.speed", "release.position", "peak_acceleration_g",
                 "rail_length", "rest.time", "rest.position", "energy.cords", "energy.thrust",
                 "energy.kinetic", "energy.gravity", "energy.friction", "energy.drag",
                 "energy.residual", "efficiency"]


def lookup(data, dotted):
    for key in dotted.split("."):
        data = data[key]
    return data


def test_simulate_writes_json_and_plots(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # a shipped problem by name, from any directory
    out = tmp_path / "run.json"
    assert main(["simulate", "paper_example", "--json", str(out),
                 "--plots", str(tmp_path / "figs")]) == 0
    data = json.loads(out.read_text())
    for key in REQUIRED_KEYS:
        assert isinstance(lookup(data, key), float), key
    assert data["release"]["speed"] == pytest.approx(30.0, rel=0.01)
    assert data["energy"]["friction"] == pytest.approx(
        sum(data["energy"][k] for k in ("friction_rail", "friction_lift", "friction_rope")))
    pngs = sorted(p.name for p in (tmp_path / "figs").glob("*.png"))
    assert pngs == ["fig5_cord_curves.png", "fig6_until_release.png", "fig7_distance.png",
                    "fig8_speed.png", "fig9_acceleration.png"]
    assert "all requirements hold" in capsys.readouterr().out


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "catapult_opt", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_missing_file_is_a_clear_error(tmp_path):
    r = run_cli("simulate", str(tmp_path / "nothere.yaml"))
    assert r.returncode == 2
    assert "nothere.yaml" in r.stderr and "no such file" in r.stderr
    assert "Traceback" not in r.stderr


def test_misspelt_shipped_name_suggests_the_right_one():
    r = run_cli("simulate", "paper_exampel")
    assert r.returncode == 2 and "did you mean 'paper_example'" in r.stderr


def test_yaml_syntax_error_names_the_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nuav: {mass: 175\ncatapult: [\n")
    r = run_cli("simulate", str(bad))
    assert r.returncode == 2
    assert "bad.yaml" in r.stderr and "YAML syntax error" in r.stderr and "line" in r.stderr
    assert "Traceback" not in r.stderr


def test_output_over_the_problem_file_is_refused(tmp_path):
    problem = tmp_path / "p.yaml"
    problem.write_text(resolve("paper_example").read_text())
    before = problem.read_text()
    r = run_cli("simulate", str(problem), "--json", str(problem))
    assert r.returncode == 2 and "problem file itself" in r.stderr
    assert problem.read_text() == before


def test_output_that_is_a_directory_is_refused_before_any_work(tmp_path):
    r = run_cli("simulate", "paper_example", "--json", str(tmp_path))
    assert r.returncode == 2 and "is a directory" in r.stderr
    assert r.stdout == ""  # refused before simulating


def test_plots_path_that_is_a_file_is_refused_before_any_work(tmp_path):
    afile = tmp_path / "figures"
    afile.write_text("not a directory")
    r = run_cli("simulate", "paper_example", "--plots", str(afile))
    assert r.returncode == 2 and "is a file; expected a directory" in r.stderr
    assert r.stdout == "" and afile.read_text() == "not a directory"


def test_two_outputs_on_one_file_are_refused(tmp_path):
    out = tmp_path / "both.out"
    r = run_cli("sweep", "paper_max_mass", "--vary", "uav.thrust=200:300:2", "--csv", str(out),
                "--json", str(out))
    assert r.returncode == 2 and "two outputs name the same file" in r.stderr
    assert not out.exists()
