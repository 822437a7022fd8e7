"""The command line's small commands: --version, list, the optimize alias, a closed pipe."""

import json
import subprocess
import sys

import pytest

from catapult_opt import __version__
from catapult_opt.cli import main
from catapult_opt.cords import SHIPPED_CURVES
from catapult_opt.problem import resolve, shipped_problems


def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"catapult-opt {__version__}"


def test_list_names_every_shipped_problem_and_cord_on_a_line_each(capsys):
    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    problems = [p.name[:-5] for p in resolve("paper_example").parent.glob("*.yaml")]
    assert sorted(problems) == shipped_problems()  # the directory, read independently
    for name in [*problems, *SHIPPED_CURVES]:
        assert sum(line.split()[0] == name for line in lines if line.startswith("  ")) == 1
    envelope = next(line for line in lines if line.split()[0] == "study_envelope")
    assert "cords.count x uav.stall_speed" in envelope and "optimise" in envelope
    assert "compare" in next(line for line in lines if line.split()[0] == "paper_vs_full")


def test_optimize_is_optimise(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["optimise", "paper_min_rail", "--json", str(a)]) == 0
    assert main(["optimize", "paper_min_rail", "--json", str(b)]) == 0
    first, second = json.loads(a.read_text()), json.loads(b.read_text())
    assert first["design"] == second["design"] and first["rail_length"] == second["rail_length"]


def test_a_closed_pipe_ends_quietly():
    """`catapult-opt simulate paper_example | head`: the reader is gone before the report."""
    proc = subprocess.Popen([sys.executable, "-m", "catapult_opt", "simulate", "paper_example"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # as head does once it has its lines
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141  # 128 + SIGPIPE, as the shell reports it
    assert err == ""
