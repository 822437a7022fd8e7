"""Sensitivities and binding limits against finite differences of re-optimisations."""

import json

import pytest

import catapult_opt
from catapult_opt.advice import Advisor
from catapult_opt.cli import main
from catapult_opt.optimiser import Optimiser
from catapult_opt.transcription import NlpParameters

REL = 1e-2   # the envelope theorem against a central difference of two re-optimisations


@pytest.fixture(scope="module")
def optimiser():
    return Optimiser()


def reoptimised_at(advisor: Advisor, path: str, x: float) -> float:
    """The objective with ``path`` = x, by a re-solve of the optimum's NLP (same count)."""
    changed = advisor._vector(advisor.problem.with_values({path: x}))
    return advisor.reoptimised(NlpParameters(advisor.solution.parameters.names, changed))


def central_difference(advisor: Advisor, path: str, h: float) -> float:
    """(V(x + h) - V(x - h)) / 2h; where x + h is not a valid input (a stretch at the
    maker's limit), the second-order one-sided difference (3 V(x) - 4 V(x - h) + V(x - 2h)) / 2h.
    """
    value = advisor.problem.document[path.split(".")[0]][path.split(".")[1]]
    try:
        ahead = reoptimised_at(advisor, path, value + h)
    except catapult_opt.ProblemError:
        behind = [reoptimised_at(advisor, path, value - k * h) for k in (0, 1, 2)]
        return (3 * behind[0] - 4 * behind[1] + behind[2]) / (2 * h)
    return (ahead - reoptimised_at(advisor, path, value - h)) / (2 * h)


@pytest.mark.parametrize("name", ["paper_min_rail", "paper_max_mass", "robust_min_rail"])
def test_every_sensitivity_agrees_with_re_optimisation(optimiser, name):
    """robust_min_rail has the start stretch free (interior) and four scenarios."""
    result = optimiser.optimise(catapult_opt.load_problem(name))
    assert result.feasible
    advisor = Advisor(result)
    table = advisor.sensitivities()
    checked = 0
    for s in table:
        if not abs(s.elasticity) > 1e-3:   # too small to difference against IPOPT's tolerance
            continue
        # small enough that no other limit becomes active (the robust scenarios sit
        # within tenths of a m/s of theirs), large enough for IPOPT's 1e-8
        h = 1.0 if s.path == "cords.count" else 1e-3 * max(abs(s.value), 1e-2)
        fd = central_difference(advisor, s.path, h)
        assert fd == pytest.approx(s.derivative, rel=REL), (s.path, fd, s.derivative)
        checked += 1
    assert checked >= 6, checked
    # sorted by the size of the elasticity, each elasticity d x / V
    sizes = [abs(s.elasticity) for s in table if s.elasticity == s.elasticity]
    assert sizes == sorted(sizes, reverse=True)
    for s in table:
        if s.value:
            assert s.elasticity == pytest.approx(s.derivative * s.value / result.objective,
                                                 rel=1e-12)


def test_binding_limits_are_the_active_ones_and_their_multipliers_re_optimise(optimiser):
    result = optimiser.optimise(catapult_opt.load_problem("paper_min_rail"))
    limits = {b.name: b for b in Advisor(result).binding_limits()}
    # the brake at its 4000 N bound and the release point at -0.5 m: the optimum's
    # rail shortens with more of either; neither requirement is active (20 cords)
    assert set(limits) == {"catapult.brake_force (max)", "catapult.release_position (max)"}
    for b in limits.values():
        assert b.predicted < 0 and b.reoptimised < 0
        assert b.reoptimised == pytest.approx(b.predicted, rel=0.05)  # 1 step: nearly linear
    assert "100 N more would change the rail length by" in limits[
        "catapult.brake_force (max)"].text


def test_release_speed_multiplier_is_the_heaviest_mass_per_m_s(optimiser):
    """maximise uav.mass: d(mass)/d(required speed) from the multiplier, against re-solving."""
    result = optimiser.optimise(catapult_opt.load_problem("paper_max_mass"))
    advisor = Advisor(result)
    (b,) = [b for b in advisor.binding_limits() if b.name == "requirements.stall_margin"]
    key = "tighten.release_speed"
    small = 1e-3
    moved = advisor.solution.parameters.replace({key: advisor.solution.parameters[key] - small})
    fd = (advisor.reoptimised(moved) - result.objective) / small
    assert fd == pytest.approx(b.predicted / b.step, rel=REL)


def test_cli_sensitivities_table_json_and_tornado(tmp_path, capsys):
    out, figs = tmp_path / "opt.json", tmp_path / "figs"
    assert main(["optimise", "paper_max_mass", "--sensitivities", "--json", str(out),
                 "--plots", str(figs)]) == 0
    text = capsys.readouterr().out
    assert "Sensitivities of the optimum" in text and "uav.stall_speed" in text
    data = json.loads(out.read_text())
    rows = {r["path"]: r for r in data["sensitivities"]}
    # trolley mass: each kg more of trolley is a kg less of UAV at the same speed
    assert rows["catapult.trolley_mass"]["derivative"] == pytest.approx(-1.0, rel=1e-3)
    assert data["binding_limits"][0]["name"] == "requirements.stall_margin"
    assert (figs / "tornado.png").stat().st_size > 10_000


# -- repair advice --------------------------------------------------------------------
@pytest.fixture(scope="module")
def light_uav_repairs(optimiser):
    from catapult_opt.repair import repairs

    problem = catapult_opt.load_problem("light_uav_three_cords")
    assert not optimiser.optimise(problem).feasible
    return problem, {r.knob.split(" (")[0] if "with" not in r.knob else "combined": r
                     for r in repairs(problem, optimiser)}


def test_repair_advice_for_a_40_kg_uav_on_three_cords(light_uav_repairs, optimiser):
    """About 19 cords at about 11 g; or longer cords; or a slower-stalling UAV."""
    from catapult_opt.repair import apply

    problem, advice = light_uav_repairs
    combined = advice["combined"]
    count = combined.changes["optimise.variables.cords.count.max"]
    assert 17 <= count <= 21 and 10.5 <= combined.needed <= 11.5
    longer = advice["cords.free_length"]
    assert longer.needed > problem.launcher.cords.free_length
    assert advice["uav.stall_speed"].needed < problem.launcher.uav.stall_speed
    for r in (combined, longer, advice["uav.stall_speed"]):
        assert r.verified, r.text
        # independently: the change applied gives an optimum whose design launches
        result = optimiser.optimise(apply(problem, r.changes))
        assert result.feasible
        _, perf = catapult_opt.simulate(result.design_problem())
        assert perf.feasible
    # the knobs that cannot help are said to be so, and sorted last
    cannot = [r for r in advice.values() if r.needed is None]
    assert cannot and all("cannot help" in r.text or "not found" in r.text for r in cannot)


def test_repair_is_the_smallest_change(light_uav_repairs, optimiser):
    """1 % less than the cord length advised, or 1 % more stall speed, no longer launches."""
    from catapult_opt.repair import apply

    problem, advice = light_uav_repairs
    for key, factor in (("cords.free_length", 0.99), ("uav.stall_speed", 1.01)):
        r = advice[key]
        short = apply(problem, {key: r.needed * factor})
        assert not optimiser.optimise(short).feasible, key


def test_cli_prints_what_to_change_for_an_infeasible_problem(tmp_path, capsys):
    out, design = tmp_path / "advice.json", tmp_path / "design.yaml"
    assert main(["optimise", "light_uav_three_cords", "--json", str(out),
                 "--design", str(design)]) == 1
    captured = capsys.readouterr()
    text = captured.out
    # no design to write, and the command says so rather than leaving the user to look
    assert not design.exists()
    assert f"--design {design}: not written, as there is no verified optimum" in captured.err
    assert "What to change" in text and "cords.free_length: 2.6 ->" in text
    data = json.loads(out.read_text())
    assert any(r["knob"] == "cords.free_length" and r["verified"] for r in data["repairs"])


def test_repair_of_a_robust_design_answers_its_hardest_scenario(optimiser):
    """The acceleration limit and the stall speed from every scenario, not the nominal one.

    With a stiffer-cord scenario and a softer-cord one in a tailwind, the nominal launch
    needed 9.852 g: the advice was to lower the 10 g limit (and to raise the stall
    speed), which cannot help.  The limit must hold in the stiff scenario and the stall
    speed in the tailwind: each advised value applied launches in every scenario, and 1 %
    less help does not.
    """
    from catapult_opt.problem import from_dict
    from catapult_opt.repair import Repairer, apply

    robust = catapult_opt.load_problem("robust_min_rail")
    problem = from_dict({**robust.document, "scenarios": {
        "cold": {"cords.force_scale": 1.05},
        "aged_tailwind": {"cords.force_scale": 0.95, "environment.headwind": -1.0}}},
        robust.source)
    assert not optimiser.optimise(problem).feasible
    repairer = Repairer(problem, optimiser)
    acceleration, stall = repairer.acceleration_knob(), repairer.stall_knob()
    assert acceleration.needed > problem.requirements.max_acceleration
    assert stall.needed < problem.launcher.uav.stall_speed
    for r, key, less in ((acceleration, "requirements.max_acceleration", 0.99),
                         (stall, "uav.stall_speed", 1.01)):
        assert r.verified, r.text
        result = optimiser.optimise(apply(problem, r.changes))
        assert result.feasible and all(v.ok for v in result.verified.scenarios.values())
        assert not optimiser.optimise(apply(problem, {key: r.needed * less})).feasible, key
