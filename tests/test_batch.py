"""The batch simulator against the event-driven one (CVODES, tolerance 1e-10), the reference.

Each test draws random launches of a shipped problem, simulates them one by
one with `simulation.Simulator` and all at once with `batch.BatchSimulator`,
and compares release speed, peak acceleration and rail length at the grade's
stated tolerance.  paper_vs_full's dead-centre spike at x = 0 (a few ms wide)
is where the peak refinement matters.
"""

import numpy as np
import pytest
from references import scattered

import catapult_opt.batch as batch
from catapult_opt import batch_functions, cache
from catapult_opt.batch import START_FAILURE, BatchSimulator
from catapult_opt.dynamics import INDEX, PARAMETERS, parameter_values
from catapult_opt.performance import evaluate
from catapult_opt.problem import load_problem
from catapult_opt.settings import MONTE_CARLO, VERIFICATION, BatchSettings
from catapult_opt.simulation import Simulator

COMPARED = ("release_speed", "peak_acceleration_g", "rail_length")


def reference(problems):
    """The event-driven simulator's performance of each problem, to point (3)."""
    sim = Simulator(problems[0].fidelity, problems[0].simulation)
    out = []
    for q in problems:
        p = parameter_values(q.launcher)
        out.append(evaluate(sim.run(p, until="farthest"), q, p))
    return out


@pytest.fixture(scope="module")
def paper_launches():
    problems = scattered(load_problem("paper_example"), 16, seed=11)
    return problems, reference(problems)


@pytest.fixture(scope="module")
def full_launches():
    problems = scattered(load_problem("paper_vs_full"), 6, seed=12)
    return problems, reference(problems)


def relative_errors(result, ref):
    return {f: np.abs(getattr(result, f) - [getattr(r, f) for r in ref])
            / np.abs([getattr(r, f) for r in ref]) for f in COMPARED}


@pytest.mark.parametrize("grade", [MONTE_CARLO, VERIFICATION], ids=["monte_carlo",
                                                                    "verification"])
@pytest.mark.parametrize("launches", ["paper_launches", "full_launches"])
def test_batch_agrees_with_the_event_driven_simulator(grade, launches, request):
    problems, ref = request.getfixturevalue(launches)
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    result = BatchSimulator(problems[0].fidelity, grade).run(params)
    assert all(r.failure is None for r in ref) and not result.failed.any()
    for figure, err in relative_errors(result, ref).items():
        assert err.max() <= grade.tolerance, (figure, err.max())
    times = np.array([r.release_time for r in ref])
    assert np.allclose(result.release_time, times, rtol=grade.tolerance, atol=0)
    assert np.allclose(result.release_position, [r.release_position for r in ref], atol=1e-9)
    assert result.event_residual.max() < 1e-9
    assert result.estimated_error <= grade.tolerance / 4


def test_the_dead_centre_spike_needs_the_peak_refinement(full_launches, monkeypatch):
    """Without refining the local maxima the 2 ms grid misses the spike's top."""
    problems, ref = full_launches
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    fixed = BatchSettings(step=2e-3, tolerance=1.0)  # no halving: the grid as it is
    peak = "peak_acceleration_g"
    refined = relative_errors(BatchSimulator("full", fixed).run(params), ref)[peak]
    monkeypatch.setattr(batch._Run, "_refine", lambda self, idx, ph: None)
    grid_only = relative_errors(BatchSimulator("full", fixed).run(params), ref)[peak]
    assert grid_only.max() > 10 * refined.max()
    assert refined.max() < 1e-5


def test_the_error_estimate_halves_the_step_until_it_is_met(paper_launches):
    problems, ref = paper_launches
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    coarse = BatchSimulator("paper", BatchSettings(step=8e-3, tolerance=1.0)).run(params)
    strict = BatchSimulator("paper", BatchSettings(step=8e-3, tolerance=1e-7)).run(params)
    assert coarse.step == 8e-3 and strict.step < 8e-3
    assert strict.estimated_error <= 1e-7 / 4
    # the estimate is RK4's actual error, not a guess: within a factor 3 of it here
    actual = max(e.max() for e in relative_errors(coarse, ref).values())
    assert actual / 3 <= coarse.estimated_error <= 3 * actual


def test_margins_come_from_the_requirements_as_the_simulation_s_do(paper_launches):
    problems, ref = paper_launches
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    result = BatchSimulator("paper", VERIFICATION).run(params)
    stall = [q.launcher.stall_speed() for q in problems]
    margins, limits = result.margins(problems[0].requirements, stall)
    assert set(margins) == set(ref[0].margins)
    for name in margins:
        assert np.allclose(limits[name], [r.limits[name] for r in ref], rtol=1e-12)
        assert np.allclose(margins[name], [r.margins[name] for r in ref], rtol=0, atol=1e-5)


def test_failures_are_named_as_the_event_driven_simulator_names_them():
    base = load_problem("paper_example")
    problems = [
        base.with_values({"cords.count": 1, "catapult.elevation": 30.0}),  # cannot start
        base.with_values({"catapult.release_position": -6.0}),      # stops before release
        base.with_values({"cords.count": 2, "catapult.elevation": 40.0,
                          "catapult.friction": 0.3}),               # stops before (1)
        base,
    ]
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    result = BatchSimulator("paper", VERIFICATION).run(params)
    ref = reference(problems)
    assert result.failure[0] == ref[0].failure == START_FAILURE
    for i in (1, 2):
        assert ref[i].failure is not None and result.failure[i] == ref[i].failure
    assert "before the release position" in result.failure[1]
    assert "before position (1)" in result.failure[2]
    assert result.failure[3] is None and ref[3].failure is None
    for i, r in enumerate(ref):
        assert result.rail_length[i] == pytest.approx(r.rail_length, rel=1e-6, abs=1e-9)
        assert result.release_speed[i] == pytest.approx(r.release_speed, rel=1e-6)
        assert result.peak_acceleration_g[i] == pytest.approx(r.peak_acceleration_g, rel=1e-6)


def test_virtual_machine_fallback_without_a_compiler(monkeypatch, paper_launches):
    problems, _ = paper_launches
    params = np.column_stack([parameter_values(q.launcher) for q in problems[:4]])
    compiled = BatchSimulator("paper", MONTE_CARLO).run(params)
    monkeypatch.setenv("PATH", "")
    monkeypatch.delenv("CC", raising=False)
    assert cache.compiler() is None
    batch_functions.functions.cache_clear()
    try:
        fallback = BatchSimulator("paper", MONTE_CARLO)
        assert not fallback.compiled
        vm = fallback.run(params)
    finally:
        batch_functions.functions.cache_clear()
    assert compiled.compiled and not vm.compiled
    for f in COMPARED:
        assert np.allclose(getattr(vm, f), getattr(compiled, f), rtol=1e-12, atol=0)


def test_compiled_code_is_cached_by_its_hash_and_a_broken_compiler_falls_back(
        monkeypatch, tmp_path):
    import casadi as ca

    monkeypatch.setenv("CATAPULT_OPT_CACHE", str(tmp_path))
    x = ca.SX.sym("x")
    twice = ca.Function("twice", [x], [2 * x])
    first = cache.compiled([twice], "probe")
    assert first is not None and float(first["twice"](3.0)) == 6.0
    libraries = list(tmp_path.glob("probe-*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    assert cache.compiled([twice], "probe") is not None      # loaded, not compiled again
    assert libraries[0].stat().st_mtime_ns == stamp
    thrice = ca.Function("twice", [x], [3 * x])                # same name, other code
    assert float(cache.compiled([thrice], "probe")["twice"](3.0)) == 9.0
    assert len(list(tmp_path.glob("probe-*.so"))) == 2
    monkeypatch.setenv("CC", "false")                          # a compiler that fails
    with pytest.warns(UserWarning, match="virtual machine"):
        assert cache.compiled([ca.Function("other", [x], [x + 1])], "probe") is None
    monkeypatch.setenv("CATAPULT_OPT_COMPILE", "0")
    assert cache.compiler() is None


def test_bad_parameter_matrix_is_refused():
    with pytest.raises(ValueError, match=f"expected {len(PARAMETERS)} rows"):
        BatchSimulator("paper").run(np.zeros((5, 3)))


def test_one_launch_and_a_batch_give_the_same_figures(paper_launches):
    """Each launch is its own: batch width and chunk length do not change its figures."""
    problems, _ = paper_launches
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    settings = BatchSettings(step=2e-3, tolerance=1.0)
    together = BatchSimulator("paper", settings).run(params)
    alone = BatchSimulator("paper", settings).run(params[:, [5]])
    for f in COMPARED:
        assert getattr(alone, f)[0] == pytest.approx(getattr(together, f)[5], rel=1e-12)
    assert params[INDEX["uav_mass"], 5] == problems[5].launcher.uav.mass


def test_performances_give_the_simulation_s_margins_and_flag_close_calls(paper_launches):
    """The fast check of a design, against `performance.evaluate` on the event-driven run."""
    problems, ref = paper_launches
    base = problems[0]
    params = np.column_stack([parameter_values(q.launcher) for q in problems])
    perfs, close = batch.performances(base, params)
    for perf, r in zip(perfs, ref):
        assert perf.failure is None and perf.feasible == r.feasible
        for name in r.margins:
            assert perf.limits[name] == pytest.approx(r.limits[name], rel=1e-12)
            assert perf.margins[name] == pytest.approx(r.margins[name], abs=2e-6 * 40)
        for f in COMPARED:
            assert getattr(perf, f) == pytest.approx(getattr(r, f), rel=1e-6)
    # every margin here is far from its limit (>= 1 mm/s, 1 mg): no close call
    assert min(abs(m) for r in ref for m in r.margins.values()) > 1e-3
    assert not close.any()
    # a stall speed that puts the release speed 1e-7 m/s from its limit: a close call
    need = ref[0].release_speed + base.launcher.environment.headwind + 1e-7
    edge = base.with_values({"uav.stall_speed": need / base.requirements.stall_margin})
    perf, flagged = batch.performances(edge, params[:, [0]])
    assert flagged[0] and abs(perf[0].margins["release_speed"]) < 1e-5


@pytest.mark.parametrize("name", ["paper_min_rail", "paper_max_mass"])
def test_the_fast_check_of_a_verified_optimum_agrees_with_cvodes(name):
    """The optimiser's re-simulation (CVODES) and the batch check of the same design."""
    from catapult_opt import optimise

    result = optimise(load_problem(name))
    cvodes = result.verified.performance
    perfs, close = batch.performances(result.problem,
                                      np.asarray(result.solution.figures["parameters"])[:, None])
    for f in COMPARED:
        assert getattr(perfs[0], f) == pytest.approx(getattr(cvodes, f), rel=1e-6)
    for k, m in cvodes.margins.items():
        assert perfs[0].margins[k] == pytest.approx(m, abs=1e-6 * 40)
    # paper_max_mass sits 1.8 mm/s above its speed limit: 30x the close-call band
    assert not close[0]
