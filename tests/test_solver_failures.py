"""Solver trouble: failed solves are reported as failed, unverified designs never as optimal."""

import dataclasses

import yaml

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.optimiser import Optimiser
from catapult_opt.problem import from_dict
from catapult_opt.report import optimisation_report
from catapult_opt.transcription import LaunchNLP


def test_unverifiable_design_is_not_reported_as_optimal(tmp_path, capsys):
    """A grid far too coarse for a 1e-8 agreement: refined three times, then refused."""
    doc = dict(catapult_opt.load_problem("paper_max_mass").document)
    doc["optimise"] = dict(doc["optimise"], verify_tolerance=1e-8, substeps=1,
                           intervals={"power_stroke": 2, "inertial_run": 2, "braking": 2})
    result = Optimiser().optimise(from_dict(doc))
    assert not result.feasible
    assert result.solver["refinements"] == 3
    assert result.solver["grid"]["intervals"] == [16, 16, 16]
    assert any("relative difference" in p for p in result.diagnosis)
    assert "NO VERIFIED OPTIMUM" in optimisation_report(result)
    # the CLI says so with exit code 1
    path = tmp_path / "strict.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["optimise", str(path)]) == 1
    assert "NO VERIFIED OPTIMUM" in capsys.readouterr().out


def test_a_count_whose_solve_fails_is_reported_with_its_status(monkeypatch):
    """Counts 14-19 for 140 kg (17 and 18 can launch); every solve of 18 cords fails."""
    real = LaunchNLP.solve
    calls = {"n": 0}

    def failing_for_18(self, parameters, bounds, w0, lam=None):
        sol = real(self, parameters, bounds, w0, lam)
        lo, hi = bounds.lower, bounds.upper
        j = self.structure.free.index("cord_count")
        k = self._blocks["design"].start + j
        count = lo[k] * parameters["scale.cord_count"]
        if lo[k] == hi[k] and round(count) == 18:
            calls["n"] += 1
            return dataclasses.replace(sol, success=False, status="Maximum_Iterations_Exceeded")
        return sol

    monkeypatch.setattr(LaunchNLP, "solve", failing_for_18)
    doc = dict(catapult_opt.load_problem("paper_min_rail").document)
    doc["optimise"] = dict(doc["optimise"], variables={
        "cords.count": {"min": 14, "max": 19},
        "catapult.release_position": {"min": -1.5, "max": -0.5}})
    doc["uav"] = dict(doc["uav"], mass=140.0)
    doc["cords"] = dict(doc["cords"], count=17)
    result = Optimiser().optimise(from_dict(doc))
    assert calls["n"] == 3   # warm, then cold from the simulated guess, then a straight line
    assert result.failed_counts == {18: "Maximum_Iterations_Exceeded"}
    assert set(result.feasible_counts) == {17}
    assert result.feasible and result.design["cord_count"] == 17
    text = optimisation_report(result)
    assert "18 cords: the solver failed (Maximum_Iterations_Exceeded)" in text
    assert "cannot meet them: 14-16, 19 cords" in text
    assert result.to_dict()["failed_counts"] == {"18": "Maximum_Iterations_Exceeded"}
