"""The time history CSV of `simulate paper_example`, read back as a user would read it.

Its x is re-derived from its own v by the trapezoid rule (to 1e-6 m), its release
row is the JSON's release, and its acceleration is the paper's eq. (32) written
independently for scipy (`test_simulation_reference.paper_eq32`) at its own states.
"""

import csv
import json

import numpy as np
import pytest
from test_simulation_reference import paper_eq32

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.dynamics import FORCES


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    d = tmp_path_factory.mktemp("history")
    out, data = d / "launch.csv", d / "launch.json"
    assert main(["simulate", "paper_example", "--trajectory", str(out), "--json",
                 str(data)]) == 0
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    names, units, body = rows[0], rows[1], rows[2:]
    columns = {name: [row[i] for row in body] for i, name in enumerate(names)}
    return names, dict(zip(names, units)), columns, json.loads(data.read_text())


def numbers(columns, name):
    return np.array([float(v) for v in columns[name]])


def test_csv_names_its_columns_and_their_units(written):
    names, units, columns, _ = written
    assert names[:9] == ["t", "phase", "uav_aboard", "x", "travel", "v", "speed", "a",
                         "acceleration_g"]
    assert [f"force.{f}" for f in FORCES] == names[9:9 + len(FORCES)]
    assert units["t"] == "s" and units["x"] == "m" and units["v"] == "m/s"
    assert units["a"] == "m/s^2" and units["acceleration_g"] == "g"
    assert all(units[f"force.{f}"] == "N" for f in FORCES)
    assert set(columns["phase"]) == {"power stroke", "inertial run", "braking", "oscillation"}


def test_trapezoid_on_v_reproduces_x(written):
    _, _, columns, _ = written
    t, x, v = (numbers(columns, c) for c in ("t", "x", "v"))
    again = x[0] + np.concatenate([[0.0], np.cumsum(np.diff(t) * (v[1:] + v[:-1]) / 2)])
    assert np.max(np.abs(again - x)) <= 1e-6
    # on the 2 ms output grid alone it would not: the table is sampled finer
    assert np.median(np.diff(t)[np.diff(t) > 0]) < 2e-3 / 4
    assert t[-1] == pytest.approx(2.87, rel=0.05)  # rest at the paper's t_k


def test_release_row_is_the_jsons_release(written):
    _, _, columns, data = written
    phase = columns["phase"]
    j = next(i for i in range(1, len(phase)) if phase[i - 1] == "inertial run"
             and phase[i] == "braking")
    for name in ("t", "x"):
        assert float(columns[name][j - 1]) == float(columns[name][j])  # the event, twice
    release = data["release"]
    assert float(columns["t"][j]) == release["time"]
    assert float(columns["x"][j]) == release["position"]
    # speed is written to 12 significant digits (t, x, v, a exactly)
    assert float(columns["speed"][j]) == pytest.approx(release["speed"], rel=1e-11)
    assert columns["uav_aboard"][j - 1] == "1" and columns["uav_aboard"][j] == "0"
    assert float(columns["travel"][j]) == pytest.approx(8.0 + 0.6737, abs=1e-9)


def test_rows_follow_the_papers_equation_and_their_forces_sum_to_the_motion(written,
                                                                           paper_problem):
    _, _, columns, _ = written
    x, v, a = (numbers(columns, c) for c in ("x", "v", "a"))
    aboard = np.array(columns["uav_aboard"]) == "1"
    xddot = paper_eq32(paper_problem.launcher)
    picks = [i for i in range(0, len(x), 97) if v[i] != 0.0]
    expected = [xddot(x[i], v[i], not aboard[i]) for i in picks]
    assert a[picks] == pytest.approx(expected, rel=1e-9, abs=1e-9)
    total = sum(numbers(columns, f"force.{f}") for f in FORCES) \
        + numbers(columns, "force.machine_inertia")
    # forces of up to 17 kN written to 12 digits, over 195 kg: 1e-8 m/s^2 is their rounding
    assert total / numbers(columns, "effective_mass") == pytest.approx(a, rel=1e-9, abs=1e-8)


def test_api_gives_the_same_table_for_an_optimum():
    result = catapult_opt.optimise(catapult_opt.load_problem("paper_min_rail"))
    history = catapult_opt.time_history(result)
    assert history.trapezoid_error <= 1e-6
    release = history.data["phase"].index("braking")
    assert history.data["speed"][release] == pytest.approx(
        result.verified.performance.release_speed, rel=1e-10)
    assert history.unit("force.cords") == "N" and len(history) > 10_000


def test_outputs_are_checked_before_any_work(tmp_path, capsys):
    problem = tmp_path / "p.yaml"
    problem.write_text(catapult_opt.problem.resolve("paper_example").read_text())
    assert main(["simulate", str(problem), "--trajectory", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert main(["simulate", str(problem), "--report", str(problem)]) == 2
    assert "is the problem file itself" in capsys.readouterr().err
    out = tmp_path / "same.csv"
    assert main(["optimise", "paper_min_rail", "--trajectory", str(out), "--report",
                 str(out)]) == 2
    assert "the same file" in capsys.readouterr().err
