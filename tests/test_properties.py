# derandomized: CI runs the very examples seen here; widen max_examples to explore
"""Property-based tests (hypothesis): valid problems balance energy; mutations never crash."""

import copy

import numpy as np
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from catapult_opt.cli import main
from catapult_opt.dynamics import parameter_values
from catapult_opt.performance import evaluate
from catapult_opt.problem import from_dict, resolve
from catapult_opt.settings import SimulationSettings
from catapult_opt.simulation import Simulator

BASE = yaml.safe_load(resolve("paper_example").read_text())
# the audit is to release; 5 s bounds the oscillation
SIMULATOR = Simulator(settings=SimulationSettings(max_time=5.0))


def ranged(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


valid_problems = st.fixed_dictionaries({
    "uav": st.fixed_dictionaries({
        "mass": ranged(20, 400), "thrust": ranged(0, 1000), "drag_coefficient": ranged(0, 1),
        "lift_coefficient": ranged(0, 1), "reference_area": ranged(0.5, 10),
        "stall_speed": ranged(10, 50)}),
    "catapult": st.fixed_dictionaries({
        "trolley_mass": ranged(5, 60), "elevation": ranged(1, 30), "friction": ranged(0, 0.3),
        "pulley_offset": ranged(0.05, 1.0), "brake_force": ranged(0, 8000),
        "release_position": ranged(-2.0, -0.05)}),
    "cords": st.fixed_dictionaries({
        "count": st.integers(1, 30), "free_length": ranged(2, 8), "stretch": ranged(0.2, 0.8),
        "curve": st.just("paper-d30")}),
    "environment": st.fixed_dictionaries({"air_density": ranged(0.9, 1.3)}),
})


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(valid_problems)
def test_random_valid_problems_balance_their_energy(doc):
    problem = from_dict({"name": "random", "fidelity": "paper", **doc})  # as SIMULATOR
    p = parameter_values(problem.launcher)
    trajectory = SIMULATOR.run(p)
    perf = evaluate(trajectory, problem, p)
    event("released" if trajectory.event("release") else "not released")
    if perf.failure is None or trajectory.event("release") is not None:
        e = perf.energy
        assert abs(e.residual) <= 1e-3 * e.supplied   # the stated bound: 0.1 %
        assert perf.release_speed > 0
        # the verification stops at point (3): no later swing may reach further (without
        # friction or brake a swing may come back to it, up to the integration error)
        farthest = trajectory.event("farthest")
        if farthest is not None:
            assert np.min(trajectory.x) >= farthest["x"] - 1e-6
    else:  # a launch too weak to release says so, in words
        assert any(words in perf.failure for words in
                   ("stops at", "cannot overcome", "not released within"))
    assert np.all(np.isfinite(trajectory.x)) and np.all(np.isfinite(trajectory.v))


def leaf_paths(node, prefix=""):
    for key, value in node.items():
        path = f"{prefix}{key}"
        yield path
        if isinstance(value, dict):
            yield from leaf_paths(value, path + ".")


PATHS = sorted(leaf_paths(BASE))
junk = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                 st.lists(st.integers(), max_size=3),
                 st.dictionaries(st.text(max_size=4), st.integers(), max_size=2))


@st.composite
def mutations(draw):
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        *parents, leaf = draw(st.sampled_from(PATHS)).split(".")
        node = doc
        for key in parents:
            node = node.get(key) if isinstance(node, dict) else None
        if not isinstance(node, dict):
            continue
        action = draw(st.sampled_from(["replace", "delete", "rename"]))
        if action == "delete":
            node.pop(leaf, None)
        elif action == "rename":
            node[leaf + draw(st.sampled_from(["s", "_", "x"]))] = node.pop(leaf, None)
        else:
            node[leaf] = draw(junk)
    return doc


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(mutations())
def test_mutated_files_never_crash(tmp_path, capsys, doc):
    path = tmp_path / "mutated.yaml"
    path.write_text(yaml.safe_dump(doc))
    code = main(["simulate", str(path)])
    out = capsys.readouterr()
    assert code in (0, 1, 2)
    # an unexpected exception would print the last-resort message that points to --debug
    assert "Traceback" not in out.err and "--debug" not in out.err, out.err
    if code == 2:
        assert str(path) in out.err
