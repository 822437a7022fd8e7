"""Verification of optima by the compiled batch integrator, CVODES the reference."""

import numpy as np
import pytest

import catapult_opt
from catapult_opt import batch
from catapult_opt.dynamics import parameter_values
from catapult_opt.optimiser import Optimiser
from catapult_opt.performance import evaluate, simulator_for
from catapult_opt.sweeps import sweep
from catapult_opt.verify import verify

FIGURES = ("rail_length", "release_speed", "peak_acceleration_g")


@pytest.mark.parametrize("name, take", [("study_envelope", (3, 6)), ("study_rail_mass", (4,)),
                                        ("study_elevation", (4,))])
def test_fast_check_agrees_with_cvodes_over_the_shipped_studies(name, take):
    """Every verified optimum of a sample of each study's grid, both ways, to 1e-6."""
    problem = catapult_opt.load_problem(name)
    axes = problem.sweep.axes
    vary = {a.path: list(a.values[::k]) for a, k in zip(axes, take)}
    table = sweep(problem, vary)
    checked = 0
    for row in table.rows:
        if not row["verified"]:
            continue
        design = {k: row[f"design.{p}"] for k, p in (
            ("cords.count", "cord_count"), ("catapult.brake_force", "brake_force"),
            ("catapult.release_position", "release_position"), ("uav.mass", "uav_mass"))}
        point = problem.with_values({**{a.path: row[a.path] for a in axes}, **design})
        p = parameter_values(point.launcher)
        reference = evaluate(simulator_for(point).run(p, until="farthest"), point, p)
        (fast,), close = batch.performances(point, p[:, None])
        for figure in FIGURES:
            assert getattr(fast, figure) == pytest.approx(getattr(reference, figure),
                                                          rel=1e-6), (name, figure)
        checked += 1
    assert checked >= 5


def test_a_close_call_falls_back_to_the_event_driven_simulator(monkeypatch):
    problem = catapult_opt.load_problem("paper_max_mass")
    result = Optimiser(fast_verification=True).optimise(problem)
    assert result.feasible and result.verified.trajectory is None   # the fast check did it
    figures = result.solution.figures
    p = figures["parameters"]
    simulator = simulator_for(problem)
    real = batch.performances

    def every_launch_close(*args, **kwargs):
        perfs, close = real(*args, **kwargs)
        return perfs, np.ones_like(close, dtype=bool)

    monkeypatch.setattr(batch, "performances", every_launch_close)
    again = verify(problem, p, figures, simulator, 1e-3, fast=True)
    assert again.trajectory is not None                             # CVODES ran
    reference = verify(problem, p, figures, simulator, 1e-3)
    assert again.ok == reference.ok is True
    for figure in FIGURES:
        assert getattr(again.performance, figure) == getattr(reference.performance, figure)


def test_fast_check_is_skipped_where_it_cannot_judge():
    """The efficiency objective needs the energy audit; a load limit needs the loads."""
    from catapult_opt.verify import fast_check_applies

    assert fast_check_applies(catapult_opt.load_problem("paper_min_rail"))
    assert not fast_check_applies(catapult_opt.load_problem("paper_min_rail").with_values(
        {"requirements.max_rope_tension": 15000.0}))
    doc = dict(catapult_opt.load_problem("paper_min_rail").document)
    doc["optimise"] = dict(doc["optimise"], objective="maximise efficiency",
                           variables={"catapult.release_position": {"min": -3.0, "max": -0.5}})
    efficient = catapult_opt.problem.from_dict(doc)
    assert not fast_check_applies(efficient)
    result = Optimiser(fast_verification=True).optimise(efficient)
    assert result.verified.trajectory is not None and result.verified.performance.energy
