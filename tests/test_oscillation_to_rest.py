"""The oscillation after the farthest point: fast for many stiff cords, bounded, consistent."""

import math
import time

import pytest
import yaml

from catapult_opt.cli import main
from catapult_opt.cords import CordCurve, CordModel
from catapult_opt.dynamics import parameter_values
from catapult_opt.hardware import Catapult, CordSet, Environment, Launcher, Uav
from catapult_opt.limits import MAX_SWINGS
from catapult_opt.problem import resolve
from catapult_opt.settings import SimulationSettings
from catapult_opt.simulation import Simulator


def test_a_thousand_stiff_cords_come_to_rest_as_coulomb_damping_says():
    """A linear cord, no gravity, Coulomb friction: the closed-form decay of the swings.

    After release the trolley (mass m) sees the stiffness K = n k / 4 and a constant
    friction force f = mu (m g + F_BR): every half swing takes pi / omega and loses
    2 f / K of amplitude, and it rests at the first turning point with |x| <= f / K.
    """
    k, n, mu, brake, m = 1500.0, 1000, 0.1, 4000.0, 20.0
    linear = CordModel("linear", CordCurve(k, 0.0, 0.0), CordCurve(k, 0.0, 0.0), 5.0, 5.5)
    launcher = Launcher(Uav(175.0, 0.0, 0.0, 0.0, 2.9, 26.0),
                        Catapult(m, 0.0, mu, 1e-7, brake, -0.6737),
                        CordSet(n, 5.0, 0.8, linear), Environment(1.225, 9.81))
    t0 = time.perf_counter()
    tr = Simulator(settings=SimulationSettings(max_time=60.0)).run(parameter_values(launcher))
    elapsed = time.perf_counter() - t0
    stiffness, friction = n * k / 4, mu * (m * 9.81 + brake)
    omega = math.sqrt(stiffness / m)
    farthest, rest = tr.event("farthest"), tr.event("rest")
    amplitude, half_swings = -farthest["x"], 0
    while amplitude > friction / stiffness:
        amplitude -= 2 * friction / stiffness
        half_swings += 1
    assert half_swings > 500  # a stiff, long oscillation
    assert rest["t"] == pytest.approx(farthest["t"] + half_swings * math.pi / omega, rel=1e-6)
    assert abs(rest["x"]) == pytest.approx(amplitude, abs=1e-6)
    assert tr.failure is None and tr.unrested is None
    assert elapsed < 15.0, f"{elapsed:.1f} s to simulate {n} cords to rest"


def test_swings_are_bounded_and_the_launch_does_not_fail():
    """Almost no friction: the simulation stops at MAX_SWINGS turning points, not at rest."""
    k, n = 1500.0, 1000
    linear = CordModel("linear", CordCurve(k, 0.0, 0.0), CordCurve(k, 0.0, 0.0), 5.0, 5.5)
    launcher = Launcher(Uav(175.0, 0.0, 0.0, 0.0, 2.9, 26.0),
                        Catapult(20.0, 0.0, 1e-6, 1e-7, 0.0, -0.6737),
                        CordSet(n, 5.0, 0.8, linear), Environment(1.225, 9.81))
    tr = Simulator(settings=SimulationSettings(max_time=600.0)).run(parameter_values(launcher))
    assert tr.failure is None and tr.event("rest") is None
    assert f"{MAX_SWINGS} turning points" in tr.unrested
    assert sum(e["kind"] == "turning point" for e in tr.events) == MAX_SWINGS


def test_frictionless_design_is_the_same_answer_to_simulate_and_optimise(tmp_path, capsys):
    """No friction, hence no brake: the optimum optimise verifies, simulate confirms."""
    doc = yaml.safe_load(resolve("paper_min_rail").read_text())
    doc["catapult"]["friction"] = 0.0
    problem = tmp_path / "frictionless.yaml"
    problem.write_text(yaml.safe_dump(doc))
    design = tmp_path / "design.yaml"
    assert main(["optimise", str(problem), "--design", str(design)]) == 0
    assert "OPTIMUM (verified by simulation)" in capsys.readouterr().out
    assert main(["simulate", str(design)]) == 0
    out = capsys.readouterr().out
    assert "all requirements hold" in out and "LAUNCH FAILS" not in out
    assert "rest               not reached: with friction 0" in out
