"""Monte Carlo reliability: counts against a loop of the event-driven simulator, intervals
against binomial values, and the uncertainty section's validation."""

import copy
import json

import numpy as np
import pytest
import yaml
from scipy.stats import binom, binomtest

from catapult_opt import reliability
from catapult_opt.binomial import clopper_pearson
from catapult_opt.cli import main
from catapult_opt.dynamics import parameter_values
from catapult_opt.performance import evaluate, simulate
from catapult_opt.problem import from_dict, load_problem, resolve
from catapult_opt.simulation import Simulator

SHIPPED = yaml.safe_load(resolve("paper_reliability").read_text())


def loop_of_the_event_driven_simulator(problem, samples, seed):
    """Per sample, whether it meets each requirement, by `Simulator` one launch at a time.

    The samples are the section's own draws, each turned into a problem by
    `Problem.with_values` (not by the reliability module's own path).
    """
    drawn = problem.uncertainty.sample(samples, seed)
    sim = Simulator(problem.fidelity, problem.simulation)
    met = None
    for i in range(samples):
        q = problem.with_values({k: float(v[i]) for k, v in drawn.items()})
        p = parameter_values(q.launcher)
        perf = evaluate(sim.run(p, until="farthest"), q, p)
        row = {name: perf.failure is None and m >= 0 for name, m in perf.margins.items()}
        row["all"] = perf.feasible
        met = {k: [] for k in row} if met is None else met
        for k, v in row.items():
            met[k].append(v)
    return {k: np.array(v) for k, v in met.items()}


def test_counts_equal_a_loop_of_the_event_driven_simulator_on_500_samples():
    problem = load_problem("paper_reliability")
    result = reliability(problem, samples=500, seed=7)
    expected = loop_of_the_event_driven_simulator(problem, 500, seed=7)
    assert set(result.met) == set(expected)
    for name, met in expected.items():
        assert result.count(name) == int(met.sum()), name
        assert np.array_equal(result.met[name], met), name
    assert 0 < result.count() < 500   # the example has no margin: both outcomes occur


def test_launches_close_to_a_limit_are_settled_by_the_event_driven_simulator():
    """The required speed scattered by 1e-6 about the nominal release speed: every sample
    is a close call, which only the finer grade and then the reference can decide."""
    doc = copy.deepcopy(SHIPPED)
    _, nominal = simulate(from_dict(doc))
    doc["uncertainty"] = {"uav.stall_speed": {"normal": [nominal.release_speed / 1.15, 3e-5]}}
    problem = from_dict(doc)
    result = reliability(problem, samples=60, seed=1)
    assert len(result.settled["verification"]) == 60
    assert 0 < len(result.settled["event_driven"]) < 60
    expected = loop_of_the_event_driven_simulator(problem, 60, seed=1)
    assert np.array_equal(result.met["all"], expected["all"])
    assert 0 < result.count() < 60


@pytest.mark.parametrize("k,n", [(0, 10), (10, 10), (3, 7), (1, 500), (499, 500),
                                 (250, 500), (9876, 10000)])
def test_the_interval_is_clopper_pearson(k, n):
    lo, hi = clopper_pearson(k, n, 0.95)
    exact = binomtest(k, n).proportion_ci(0.95, method="exact")
    assert lo == pytest.approx(exact.low, abs=1e-12)
    assert hi == pytest.approx(exact.high, abs=1e-12)
    # its definition: at the bounds the binomial tails hold 2.5 % each
    if k > 0:
        assert binom.sf(k - 1, n, lo) == pytest.approx(0.025, rel=1e-9)
    if k < n:
        assert binom.cdf(k, n, hi) == pytest.approx(0.025, rel=1e-9)


def test_the_interval_at_the_ends_has_its_closed_form():
    n = 40
    assert clopper_pearson(0, n) == (0.0, pytest.approx(1 - 0.025 ** (1 / n), abs=1e-14))
    assert clopper_pearson(n, n) == (pytest.approx(0.025 ** (1 / n), abs=1e-14), 1.0)
    with pytest.raises(ValueError):
        clopper_pearson(5, 4)


def test_the_draws_are_reproducible_and_each_input_has_its_own_stream():
    problem = load_problem("paper_reliability")
    a = problem.uncertainty.sample(100, seed=5)
    b = problem.uncertainty.sample(100, seed=5)
    c = problem.uncertainty.sample(100, seed=6)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["uav.mass"], c["uav.mass"])
    doc = copy.deepcopy(SHIPPED)
    del doc["uncertainty"]["cords.force_scale"]
    fewer = from_dict(doc).uncertainty.sample(100, seed=5)
    assert np.array_equal(fewer["uav.mass"], a["uav.mass"])
    mass = a["uav.mass"]
    assert mass.min() >= 165.0 and mass.max() <= 185.0       # truncated normal
    assert abs(np.mean(problem.uncertainty.sample(20000, 0)["uav.mass"]) - 175) < 0.1


def test_samples_outside_the_valid_range_are_reported_and_count_as_failing():
    doc = copy.deepcopy(SHIPPED)
    doc["uncertainty"] = {"catapult.friction": {"normal": [0.02, 0.02]}}  # mu >= 0 only
    result = reliability(from_dict(doc), samples=200, seed=2)
    invalid = [r for r in result.invalid if r is not None]
    drawn = result.inputs["catapult.friction"]
    assert len(invalid) == int(np.count_nonzero(drawn < 0)) > 0
    assert "catapult.friction" in invalid[0]
    assert not result.met["all"][drawn < 0].any()
    assert result.to_dict()["samples_invalid"] == len(invalid)


def test_a_design_variable_may_scatter():
    doc = yaml.safe_load(resolve("paper_max_mass").read_text())
    doc["uncertainty"] = {"uav.mass": {"uniform": [170.0, 180.0]}}
    doc["optimise"]["variables"]["uav.mass"] = {"min": 174.0, "max": 176.0}
    result = reliability(from_dict(doc), samples=50, seed=0)
    assert all(r is None for r in result.invalid)   # outside the bounds is still a launch


def test_cli_writes_the_report_json_and_histograms(tmp_path, capsys):
    out, plots = tmp_path / "r.json", tmp_path / "plots"
    rc = main(["reliability", "paper_reliability", "--samples", "300", "--seed", "4",
               "--json", str(out), "--plots", str(plots)])
    text = capsys.readouterr().out
    assert rc == 0
    assert "Clopper-Pearson" in text and "every requirement" in text
    data = json.loads(out.read_text())
    r = data["requirements"]["all"]
    assert r["samples"] == 300 and 0 < r["met"] < 300
    assert r["interval"][0] < r["probability"] < r["interval"][1]
    assert data["seed"] == 4 and len(data["worst"]) == 5
    assert set(data["worst"][0]["inputs"]) == {"cords.force_scale", "uav.mass",
                                               "environment.headwind"}
    assert (plots / "reliability.png").stat().st_size > 10000


def write(tmp_path, uncertainty, base=None):
    doc = copy.deepcopy(base or SHIPPED)
    doc["uncertainty"] = uncertainty
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


BAD = [
    ("unknown key", {"uav.masss": {"normal": [175, 3]}},
     ["uncertainty.uav.masss", "unknown key", "did you mean 'uav.mass'"]),
    ("negative sd", {"uav.mass": {"normal": [175, -3]}},
     ["uncertainty.uav.mass.normal", "sd = -3", "negative"]),
    ("lo above hi", {"cords.force_scale": {"uniform": [1.05, 0.95]}},
     ["uncertainty.cords.force_scale.uniform", "lo = 1.05", "above hi = 0.95"]),
    ("empty section", {}, ["uncertainty", "empty section"]),
    ("null section", None, ["uncertainty", "empty section"]),
    ("unknown distribution", {"uav.mass": {"gaussian": [175, 3]}},
     ["uncertainty.uav.mass", "expected one distribution", "normal: [mean, sd]"]),
    ("wrong arity", {"uav.mass": {"normal": [175]}},
     ["uncertainty.uav.mass.normal", "[mean, sd]"]),
    ("an integer key", {"cords.count": {"uniform": [18, 22]}},
     ["uncertainty.cords.count", "integer"]),
    ("not an input", {"requirements.max_acceleration": {"normal": [10, 1]}},
     ["uncertainty.requirements.max_acceleration", "not an input that can scatter"]),
    ("a full-model input under paper", {"cords.mass": {"normal": [200, 10]}},
     ["uncertainty.cords.mass", "fidelity full"]),
    ("centre outside the range", {"uav.mass": {"normal": [-5, 1]}},
     ["uncertainty.uav.mass.normal", "centre -5", "(0, 10000] (kg)"]),
    ("truncation far in the tail", {"uav.mass": {"truncated_normal": [175, 1, 190, 200]}},
     ["uncertainty.uav.mass.truncated_normal", "holds only"]),
    ("mode outside", {"catapult.friction": {"triangular": [0.1, 0.3, 0.2]}},
     ["uncertainty.catapult.friction.triangular", "mode = 0.3"]),
]


@pytest.mark.parametrize("case,section,fragments", BAD, ids=[c[0] for c in BAD])
def test_bad_uncertainty_sections_exit_2_naming_the_key(case, section, fragments, tmp_path,
                                                        capsys):
    rc = main(["reliability", str(write(tmp_path, section))])
    err = capsys.readouterr().err
    assert rc == 2, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert "Traceback" not in err


def test_missing_section_and_bad_arguments_exit_2(tmp_path, capsys):
    assert main(["reliability", "paper_example"]) == 2
    assert "uncertainty: missing section" in capsys.readouterr().err
    assert main(["reliability", "paper_reliability", "--samples", "0"]) == 2
    assert "--samples 0" in capsys.readouterr().err


def test_a_centre_that_is_invalid_with_the_others_is_refused(tmp_path, capsys):
    """Each centre in range, but together they break a rule across keys."""
    path = write(tmp_path, {"cords.stretch": {"uniform": [0.7, 0.85]}})   # centre 0.775 ok
    assert main(["reliability", str(path)]) == 0
    path = write(tmp_path, {"cords.stretch": {"uniform": [0.75, 0.95]}})  # centre 0.85 > 0.8
    assert main(["reliability", str(path)]) == 2
    err = capsys.readouterr().err
    assert "uncertainty: with every input at its centre" in err and "cords.max_stretch" in err


def test_samples_are_built_as_with_values_builds_them():
    """The reliability check's fast path validates only the keys it changes."""
    from catapult_opt.problem import ProblemError, with_numbers

    for name in ("paper_reliability", "paper_vs_full"):
        problem = load_problem(name)
        changes = {"uav.mass": 171.5, "cords.force_scale": 0.97, "environment.headwind": -2.0,
                   "catapult.friction": 0.12}
        fast, slow = with_numbers(problem, changes), problem.with_values(changes)
        assert fast.document == slow.document and fast.launcher == slow.launcher
        assert fast.uncertainty == slow.uncertainty and fast.fidelity == slow.fidelity
        for bad in ({"catapult.friction": -0.01}, {"cords.stretch": 0.85}):
            with pytest.raises(ProblemError) as a:
                with_numbers(problem, bad)
            with pytest.raises(ProblemError) as b:
                problem.with_values(bad)
            assert a.value.errors == b.value.errors
