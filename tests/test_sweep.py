"""Sweeps: each point against a single optimise call, warm starts, workers, resume, errors."""

import csv
import io
import json
import signal
import subprocess
import sys
import time

import pytest

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.errors import GridError
from catapult_opt.optimiser import Optimiser
from catapult_opt.progress import Progress
from catapult_opt.sweep_grid import axis, parse_vary, serpentine
from catapult_opt.sweep_plots import label, sweep_figures
from catapult_opt.sweep_table import read_csv
from catapult_opt.sweeps import PointSolver, sweep

# Warm and cold IPOPT solves of one NLP converge to the same KKT point within
# IPOPT's tolerance (1e-8, scaled); 1e-6 relative on the objective leaves room
# for the different paths there, far inside the verify tolerance (1e-3).
REL = 1e-6
SPEEDS = [25.0, 25.5, 26.0, 26.5]  # uav.stall_speed, m/s


@pytest.fixture(scope="module")
def max_mass():
    return catapult_opt.load_problem("paper_max_mass")


@pytest.fixture(scope="module")
def speed_sweep(max_mass):
    return sweep(max_mass, {"uav.stall_speed": SPEEDS})


def test_serpentine_order_visits_every_point_by_single_steps():
    a, b = axis("cords.count", [8, 12]), axis("uav.mass", "100:120:3")
    points = serpentine([a, b])
    assert [(p["cords.count"], p["uav.mass"]) for p in points] == [
        (8, 100.0), (8, 110.0), (8, 120.0), (12, 120.0), (12, 110.0), (12, 100.0)]
    three = serpentine([a, b, axis("catapult.elevation", [10, 15])])
    assert len({tuple(p.values()) for p in three}) == 2 * 3 * 2  # full factorial
    for p, q in zip(three, three[1:]):  # neighbours differ by one step of one axis
        assert sum(p[k] != q[k] for k in p) == 1


def test_min_rail_sweep_matches_single_optimise_calls_point_by_point():
    problem = catapult_opt.load_problem("paper_min_rail")
    masses = [150.0, 165.0, 175.0]
    table = sweep(problem, {"uav.mass": masses})
    assert [row["uav.mass"] for row in table.rows] == masses
    for row in table.rows:
        single = Optimiser().optimise(problem.with_values({"uav.mass": row["uav.mass"]}))
        assert row["verified"] is single.feasible is True
        assert row["status"] == "optimal"
        assert row["design.cord_count"] == single.design["cord_count"]
        assert row["objective"] == pytest.approx(single.objective, rel=REL)
        assert row["design.release_position"] == pytest.approx(
            single.design["release_position"], rel=REL)
        margins = single.verified.performance.margins
        assert row["margin.release_speed"] == pytest.approx(margins["release_speed"], abs=1e-4)


def test_warm_started_sweep_needs_fewer_iterations_than_cold_solves(max_mass, speed_sweep):
    cold = [Optimiser().optimise(max_mass.with_values({"uav.stall_speed": v})) for v in SPEEDS]
    rows = speed_sweep.rows
    assert [r["start"] for r in rows] == ["cold", "warm", "warm", "warm"]
    for row, single in zip(rows, cold):
        assert row["objective"] == pytest.approx(single.objective, rel=REL)
    warm_total = sum(r["iterations"] for r in rows)
    cold_total = sum(c.solver["iterations"] for c in cold)
    assert warm_total < cold_total, (warm_total, cold_total)
    # the first point is solved cold in both, so it costs the same
    assert rows[0]["iterations"] == cold[0].solver["iterations"]


def test_two_workers_give_the_same_table_with_chained_warm_starts(max_mass, speed_sweep):
    table = sweep(max_mass, {"uav.stall_speed": SPEEDS}, workers=2)
    assert [r["start"] for r in table.rows] == ["cold", "warm", "cold", "warm"]
    for row, one in zip(table.rows, speed_sweep.rows):
        assert row["uav.stall_speed"] == one["uav.stall_speed"]
        assert row["objective"] == pytest.approx(one["objective"], rel=REL)
        assert row["verified"] is True


def test_csv_and_json_round_trip(speed_sweep, tmp_path):
    speed_sweep.write_csv(tmp_path / "s.csv")
    speed_sweep.write_json(tmp_path / "s.json")
    back = read_csv(tmp_path / "s.csv", speed_sweep.axes)
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["units"]["objective"] == "kg" and data["units"]["uav.stall_speed"] == "m/s"
    for row, csv_row, json_row in zip(speed_sweep.rows, back, data["rows"]):
        for key in ("uav.stall_speed", "objective", "iterations", "verified", "status"):
            assert csv_row[key] == row[key] == json_row[key], key  # exact: repr round-trips


def test_interrupted_sweep_keeps_finished_points_and_resume_skips_them(
        max_mass, speed_sweep, tmp_path, monkeypatch):
    out = tmp_path / "sweep.csv"
    seen = []

    def stop_after_two(row, done, total):
        seen.append(row)
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(max_mass, {"uav.stall_speed": SPEEDS}, csv_path=out, on_row=stop_after_two)
    kept = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [float(r["uav.stall_speed"]) for r in kept] == SPEEDS[:2]
    assert [float(r["objective"]) for r in kept] == [r["objective"] for r in seen]
    before = out.read_text().splitlines()

    solved = []
    original = PointSolver.solve

    def spy(self, point, values, problem=None):
        solved.append(values["uav.stall_speed"])
        return original(self, point, values, problem)

    monkeypatch.setattr(PointSolver, "solve", spy)
    code = main(["sweep", "paper_max_mass", "--vary", "uav.stall_speed=25,25.5,26,26.5",
                 "--csv", str(out), "--resume"])
    assert code == 0
    assert solved == SPEEDS[2:]  # the finished points are not solved again
    after = out.read_text().splitlines()
    assert after[:3] == before[:3]  # header and the two finished rows, byte for byte
    final = read_csv(out, speed_sweep.axes)
    for row, whole in zip(final, speed_sweep.rows):  # an uninterrupted sweep
        assert row["objective"] == pytest.approx(whole["objective"], rel=REL)


def test_resume_refuses_the_csv_of_another_problem(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "paper_max_mass", "--task", "simulate", "--vary",
                 "uav.mass=170,175", "--csv", str(out)]) == 0
    capsys.readouterr()
    assert main(["sweep", "paper_example", "--vary", "uav.mass=170,175", "--csv", str(out),
                 "--resume"]) == 2
    assert "another problem" in capsys.readouterr().err


def test_simulate_sweep_matches_single_simulations(tmp_path):
    problem = catapult_opt.load_problem("paper_example")
    table = sweep(problem, {"catapult.elevation": [10.0, 15.0]}, task="simulate")
    for row in table.rows:
        _, perf = catapult_opt.simulate(problem.with_values(
            {"catapult.elevation": row["catapult.elevation"]}))
        assert row["release_speed"] == pytest.approx(perf.release_speed, rel=1e-12)
        assert row["verified"] is perf.feasible
    # a steeper rail costs speed: gravity works against the launch (paper eq. 32)
    assert table.rows[1]["release_speed"] < table.rows[0]["release_speed"]
    files = sweep_figures(table, tmp_path / "figs")
    assert [f.name for f in files] == ["sweep.png", "sweep_solver.png"]
    assert all(f.stat().st_size > 10_000 for f in files)
    assert label(table, "catapult.elevation").endswith("(deg)")
    assert label(table, "rail_length") == "rail length needed (m)"


BAD_VARY = [
    (["--vary", "uav.masss=120:190:36"], ["uav.masss", "did you mean 'uav.mass'"]),
    (["--vary", "uav.mass=120:190"], ["uav.mass", "START:STOP:COUNT"]),
    (["--vary", "uav.mass=heavy"], ["uav.mass", "'heavy' is not a number"]),
    (["--vary", "uav.mass"], ["'uav.mass'", "PATH=START:STOP:COUNT"]),
    (["--vary", "uav.mass=-5,10"], ["uav.mass = -5.0", "(0, 10000] (kg)"]),
    (["--vary", "cords.count=8.5,9"], ["cords.count = 8.5", "integer"]),
    (["--vary", "uav.mass=120:190:0"], ["uav.mass", "count '0'"]),
    (["--vary", "fidelity=1,2"], ["fidelity", "not a numeric key"]),
    (["--vary", "uav.mass=100,110", "--vary", "uav.mass=120"], ["twice"]),
    (["--vary", "catapult.elevation=0.2,10"], ["catapult.elevation = 0.2", "radians"]),
    (["--vary", "uav.mass=120,130", "--resume"], ["--resume needs --csv"]),
    (["--vary", "uav.mass=40,60"],  # valid mass, but outside optimise.variables' bounds
     ["at the sweep point uav.mass = 40.0", "optimise.variables.uav.mass", "exclude"]),
]


@pytest.mark.parametrize("args,expected", BAD_VARY, ids=[a[1] for a, _ in BAD_VARY])
def test_bad_vary_is_exit_2_naming_the_key(args, expected, capsys):
    assert main(["sweep", "paper_max_mass", *args]) == 2
    err = capsys.readouterr().err
    for text in expected:
        assert text in err, (text, err)
    assert "Traceback" not in err


def test_sweep_section_with_a_missing_path_is_exit_2(tmp_path, capsys):
    path = tmp_path / "study.yaml"
    path.write_text(catapult_opt.problem.resolve("paper_max_mass").read_text()
                    + "sweep:\n  vary:\n    uav.stal_speed: '20:30:3'\n")
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert "sweep.vary.uav.stal_speed" in err and "did you mean 'uav.stall_speed'" in err
    with pytest.raises(GridError, match="uav.stal_speed"):
        parse_vary("uav.stal_speed=20:30:3")


def test_output_over_the_problem_file_is_refused(tmp_path, capsys):
    path = tmp_path / "p.yaml"
    path.write_text(catapult_opt.problem.resolve("paper_max_mass").read_text())
    text = path.read_text()
    assert main(["sweep", str(path), "--vary", "uav.mass=170,175", "--csv", str(path)]) == 2
    assert "is the problem file itself" in capsys.readouterr().err
    assert path.read_text() == text


def test_progress_bar_only_on_a_terminal():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        bar = Progress(4, stream=stream, delay=0.0)
        bar.update(1)
        bar.close()
    assert "1/4 points" in tty.getvalue() and tty.getvalue().endswith("\n")
    assert pipe.getvalue() == ""
    quiet = Tty()
    bar = Progress(4, stream=quiet, delay=60.0)  # a quick run draws nothing
    bar.update(4)
    bar.close()
    assert quiet.getvalue() == ""


@pytest.mark.parametrize("name,points", [("study_envelope", 4 * 41), ("study_rail_mass", 25),
                                         ("study_elevation", 27)])
def test_shipped_studies_load_with_their_grids(name, points):
    problem = catapult_opt.load_problem(name)
    vary = problem.document["sweep"]["vary"]
    grid = serpentine([axis(path, spec) for path, spec in vary.items()])
    assert len(grid) == points


def test_elevation_study_heaviest_uav_is_limited_by_the_release_speed(tmp_path):
    out = tmp_path / "elev.json"
    assert main(["sweep", "study_elevation", "--vary", "catapult.elevation=7,20",
                 "--json", str(out), "--plots", str(tmp_path / "figs")]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert rows[0]["objective"] > rows[1]["objective"]  # steeper rail, lighter UAV
    base = catapult_opt.load_problem("study_elevation")
    for row in rows:  # independent: the simulator, at the mass found and 0.5 kg above
        at = base.with_values({"catapult.elevation": row["catapult.elevation"],
                               "uav.mass": row["objective"]})
        _, perf = catapult_opt.simulate(at)
        assert perf.margins["release_speed"] == pytest.approx(0.0, abs=1e-3 * 30)
        _, heavier = catapult_opt.simulate(at.with_values({"uav.mass": row["objective"] + 0.5}))
        assert heavier.margins["release_speed"] < 0


def test_envelope_ends_where_no_mass_can_be_launched():
    """Above 31.5 m/s required, 20 cords launch nothing: checked by simulation."""
    problem = catapult_opt.load_problem("study_envelope")
    stall = [31.5 / 1.15, 32.0 / 1.15]  # m/s, required speed / stall_margin
    table = sweep(problem, {"cords.count": [20], "uav.stall_speed": stall})
    ok, edge = table.rows
    assert ok["status"] == "optimal" and edge["status"] == "infeasible"
    # the feasible masses at 31.5 m/s lie between the 10 g limit (light) and the speed
    # (heavy), about 153-158.5 kg; at 32 m/s a 2 kg grid over them finds none
    masses = [140.0 + 2 * k for k in range(16)]
    feasible = [m for m in masses if catapult_opt.simulate(problem.with_values(
        {"cords.count": 20, "uav.stall_speed": stall[1], "uav.mass": m}))[1].feasible]
    assert feasible == []
    assert 150.0 < ok["objective"] < 165.0


def test_ctrl_c_of_a_two_worker_cli_sweep_keeps_its_points_and_resume_finishes(tmp_path):
    out = tmp_path / "sweep.csv"
    args = [sys.executable, "-m", "catapult_opt", "sweep", "paper_max_mass", "--vary",
            "uav.stall_speed=20:27:60", "--workers", "2", "--csv", str(out)]
    # Ctrl-C as in a terminal: a background job of a script (a CI run) starts with
    # SIGINT ignored, which the sweep respects
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if out.exists() and len(out.read_text().splitlines()) >= 4:  # header + 3 points
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "continue with --resume" in err and "Traceback" not in err
    kept = out.read_text().splitlines()
    assert 4 <= len(kept) < 61  # some points finished, not all
    done = subprocess.run([*args[:-4], "--csv", str(out), "--resume"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"({len(kept) - 1} read back from the CSV)" in done.stdout
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert len(rows) == 60 and all(r["status"] == "optimal" for r in rows)
    assert [int(r["point"]) for r in rows] == list(range(60))
    finished = {line for line in kept[1:]}
    assert finished <= set(out.read_text().splitlines())  # kept rows unchanged
