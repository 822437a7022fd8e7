"""SIGINT and SIGTERM stop a sweep within 2 s, keep every finished point, exit 130/143;
and stop every other long command (calibrate, reliability, an optimise with its advice)
and the API's long calls as quickly.

The signal is checked after every NLP solve and simulated segment, so it
stops the sweep whatever CasADi made of it (with Python's own handler,
CasADi turned a Ctrl-C inside a solve into a RuntimeError that the sweep's
retry swallowed, and the sweep ran on to the end).
"""

import csv
import io
import os
import random
import signal
import subprocess
import sys
import threading
import time

import pytest

from catapult_opt import interrupts
from catapult_opt.cli import main
from catapult_opt.optimiser import _NLPS
from catapult_opt.sweep_grid import axis, serpentine

VARY = "uav.stall_speed=20:27:40"  # m/s on paper_max_mass: about 1 s on one worker
POINTS = [p["uav.stall_speed"] for p in serpentine([axis("uav.stall_speed", "20:27:40")])]
LIMIT = 2.0  # s from the signal to the end of the sweep


def _kept(path):
    return list(csv.DictReader(io.StringIO(path.read_text()))) if path.exists() else []


def _check_kept(rows, stderr_text):
    """The CSV holds a prefix of the serpentine order, each row whole, as many as reported."""
    assert [int(r["point"]) for r in rows] == list(range(len(rows)))
    assert [float(r["uav.stall_speed"]) for r in rows] == POINTS[:len(rows)]
    assert all(r["status"] == "optimal" and r["problem_digest"] for r in rows)
    assert f"{len(rows)} of {len(POINTS)} points finished" in stderr_text


def test_twenty_random_sigints_stop_a_one_worker_sweep_within_2_s(tmp_path, capsys):
    # Random moments over the sweep: loading the problem, building the NLP (cleared
    # before each trial), inside IPOPT solves and CVODES simulations, between points.
    rng = random.Random(20)
    # as in a terminal (a background job of a script starts with SIGINT ignored)
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _twenty_sigints(rng, tmp_path, capsys)
    finally:
        signal.signal(signal.SIGINT, before)


def _twenty_sigints(rng, tmp_path, capsys):
    for trial in range(20):
        out = tmp_path / f"sweep{trial}.csv"
        _NLPS.clear()
        sent = {}

        def fire(sent=sent):
            sent["t"] = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)

        timer = threading.Timer(rng.uniform(0.0, 0.6), fire)
        timer.start()
        code = main(["sweep", "paper_max_mass", "--vary", VARY, "--csv", str(out)])
        end = time.perf_counter()
        timer.join()
        err = capsys.readouterr().err
        assert code == 130, (trial, err)
        assert end - sent["t"] < LIMIT, (trial, end - sent["t"])
        assert "Traceback" not in err and "continue with --resume" in err, err
        rows = _kept(out)
        assert len(rows) < len(POINTS), trial  # stopped, not run to the end
        _check_kept(rows, err)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored


@pytest.mark.parametrize("workers", [2])  # one worker: the test above, in this process
def test_sigterm_stops_a_cli_sweep_with_exit_143_and_resume_finishes(workers, tmp_path):
    out = tmp_path / "sweep.csv"
    args = [sys.executable, "-m", "catapult_opt", "sweep", "paper_max_mass", "--vary", VARY,
            "--workers", str(workers), "--csv", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if len(_kept(out)) >= 3:
            break
        time.sleep(0.01)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < LIMIT
    assert proc.returncode == 143, err
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    rows = _kept(out)
    assert 3 <= len(rows) < len(POINTS)
    # two workers solve two runs: the rows are each run's first points
    assert sorted({int(r["point"]) for r in rows}) == [int(r["point"]) for r in rows]
    assert f"{len(rows)} of {len(POINTS)} points finished" in err
    resume = err.split("continue with --resume:\n", 1)[1].strip().split()
    assert resume[:2] == ["catapult-opt", "sweep"] and resume[-1] == "--resume"
    assert main(resume[1:]) == 0  # the printed command, in this process
    assert [int(r["point"]) for r in _kept(out)] == list(range(len(POINTS)))


def test_a_signal_ignored_by_the_parent_stays_ignored():
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with interrupts.deferred():
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL  # recorded
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)
            interrupts.check()  # nothing was recorded
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)


def test_a_signal_recorded_after_the_last_check_still_interrupts():
    with pytest.raises(interrupts.Interrupted) as caught, interrupts.deferred():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.01)  # delivered, recorded, not acted on
    assert caught.value.signum == signal.SIGTERM and caught.value.exit_code == 143
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    interrupts.check()  # nothing left over for the next run


# -- the other long commands ------------------------------------------------------------
def _long_calibration(tmp_path):
    """A calibration of one record of 9,500 samples (about 7 s of fitting)."""
    import yaml

    from catapult_opt.problem import load_problem
    from catapult_opt.synthetic_records import synthetic_record, write_record

    base = load_problem("paper_calibration")
    truth = base.with_values({"catapult.friction": 0.12, "cords.force_scale": 0.95,
                              "uav.drag_coefficient": 0.5, "uav.mass": 175.0})
    record = synthetic_record(truth, 17_500.0, {"position": 0.002}, 1)
    write_record(record, tmp_path / "long.csv")
    doc = dict(base.document, calibrate={**base.document["calibrate"],
                                         "runs": {"long.csv": {"uav.mass": 175.0}}})
    path = tmp_path / "calibrate.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return ["calibrate", str(path)]


def _long_robust_advice(tmp_path):
    """An infeasible robust design of 8 scenarios and its advice (about 25 s)."""
    import yaml

    from catapult_opt.problem import resolve

    doc = yaml.safe_load(resolve("robust_min_rail").read_text())
    doc["scenarios"] = {f"s{i}": {"cords.force_scale": 0.95 + 0.1 * i / 7,
                                  "environment.headwind": -1 + 2 * (i % 4) / 3}
                        for i in range(8)}
    path = tmp_path / "robust8.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return ["optimise", str(path)]


@pytest.mark.parametrize("command", ["calibrate", "reliability", "optimise"])
def test_sigint_stops_a_long_command_within_2_s_with_exit_130(tmp_path, command):
    """calibrate swallowed a Ctrl-C inside IPOPT and fitted on to the end, exit 0."""
    args = {"calibrate": _long_calibration,
            "reliability": lambda _: ["reliability", "paper_reliability", "--samples",
                                      "200000"],
            "optimise": _long_robust_advice}[command](tmp_path)
    # Ctrl-C as in a terminal: a job started in the background of a script (as CI may
    # be) inherits SIGINT ignored, and a command keeps ignoring what it was started
    # ignoring
    proc = subprocess.Popen([sys.executable, "-m", "catapult_opt", *args], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(3.0)  # past the imports (about 1 s), well before the end (7 s or more)
    assert proc.poll() is None, "the command ended before the signal"
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < LIMIT
    assert proc.returncode == 130, err
    assert err.strip().endswith("interrupted") and "Traceback" not in err


def test_sigint_stops_an_api_calibration_with_interrupted(tmp_path):
    """A notebook's interrupt: the API call raises Interrupted, a KeyboardInterrupt."""
    import catapult_opt

    problem = _long_calibration(tmp_path)[1]
    timer = threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT))
    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal
    try:
        timer.start()
        t0 = time.monotonic()
        with pytest.raises(interrupts.Interrupted) as caught:
            catapult_opt.calibrate(problem)
        stopped = time.monotonic() - t0
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, before)
    assert caught.value.exit_code == 130 and isinstance(caught.value, KeyboardInterrupt)
    assert 1.5 <= stopped < 1.5 + LIMIT, stopped
    assert signal.getsignal(signal.SIGINT) is before
