"""The Python API: numpy and pandas inputs, DataFrames and Datasets out, names accepted,
every argument checked (TypeError/ValueError naming the parameter), fuzzed by hypothesis."""

import itertools
import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import catapult_opt
from catapult_opt import ProblemError
from catapult_opt.sweep_grid import axis

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "python-api.md"
README = ROOT / "README.md"


@pytest.fixture(scope="module")
def envelope():
    """A corner of the envelope study: 8 and 20 cords, 26-32 m/s required, numpy inputs."""
    study = catapult_opt.load_problem("study_envelope")
    return catapult_opt.sweep(study, {"cords.count": np.array([8, 20]),
                                      "uav.stall_speed": np.linspace(26.0, 32.0, 3) / 1.15})


NUMPY_FORMS = [
    (np.linspace(150.0, 160.0, 3), [150.0, 155.0, 160.0]),
    (np.arange(150.0, 161.0, 5.0), [150.0, 155.0, 160.0]),
    (pd.Series([150.0, 155.0]), [150.0, 155.0]),
    (pd.Index([150.0, 155.0]), [150.0, 155.0]),
    ([np.float32(150.0), np.int64(155)], [150.0, 155.0]),
    (np.array(150.0), [150.0]),  # 0-d
    (np.float64(150.0), [150.0]),
    ((150, 155.5), [150.0, 155.5]),
]


@pytest.mark.parametrize("spec,values", NUMPY_FORMS, ids=[type(s).__name__ for s, _ in NUMPY_FORMS])
def test_numpy_and_pandas_values_make_the_axis_the_plain_list_makes(spec, values):
    assert axis("uav.mass", spec) == axis("uav.mass", values)
    assert all(type(v) is float for v in axis("uav.mass", spec).values)


def test_integer_keys_take_ranges_and_numpy_integers():
    assert axis("cords.count", range(8, 21, 4)).values == (8, 12, 16, 20)
    assert axis("cords.count", np.array([8, 12])).values == (8, 12)
    assert all(type(v) is int for v in axis("cords.count", np.int64(8)).values)


def test_with_values_takes_numpy_scalars_and_0d_arrays():
    problem = catapult_opt.load_problem("paper_example")
    changed = problem.with_values({"cords.count": np.int64(12), "uav.mass": np.array(170.0),
                                   "catapult.elevation": np.float32(12.5)})
    assert changed.launcher.cords.count == 12 and changed.launcher.uav.mass == 170.0
    assert type(changed.document["cords"]["count"]) is int  # plain, so YAML can write it
    assert changed.document["catapult"]["elevation"] == 12.5


def test_to_pandas_is_in_grid_order_with_numeric_dtypes_and_nan_for_unverified(envelope):
    frame = envelope.to_pandas()
    # grid order: the first key slowest, each key's values as given (brute force)
    speeds = [26.0 / 1.15, 29.0 / 1.15, 32.0 / 1.15]
    assert list(zip(frame["cords.count"], frame["uav.stall_speed"])) == list(
        itertools.product([8, 20], speeds))
    assert [r["cords.count"] for r in envelope.rows] == [8, 8, 8, 20, 20, 20]
    assert [r["uav.stall_speed"] for r in envelope.rows][3:] == speeds[::-1]  # serpentine
    assert frame["cords.count"].dtype == np.int64 and frame["objective"].dtype == float
    assert frame["margin.rail_length"].dtype == float  # no limit set: all NaN, not objects
    assert frame["verified"].dtype == bool
    by_point = {r["point"]: r for r in envelope.rows}
    for _, row in frame.iterrows():
        raw = by_point[row["point"]]
        if raw["verified"]:
            assert row["objective"] == raw["objective"] and row["rail_length"] == raw[
                "rail_length"]
        else:  # 32 m/s: nothing launches; the closest design's figures are not shown
            assert raw["status"] == "infeasible" and raw["rail_length"] is not None
            assert math.isnan(row["objective"]) and math.isnan(row["rail_length"])
            assert pd.isna(row["design.cord_count"])
            assert row["required_release_speed"] == pytest.approx(32.0, rel=1e-12)
    assert frame.attrs["units"]["objective"] == "kg"
    assert frame.attrs["units"]["uav.stall_speed"] == "m/s"
    raw = envelope.to_pandas(only_verified=False)
    assert raw["rail_length"].notna().all()


def test_to_xarray_has_a_dimension_per_swept_key(envelope):
    ds = envelope.to_xarray()
    assert ds["objective"].dims == ("cords.count", "uav.stall_speed")
    assert list(ds["cords.count"].values) == [8, 20]
    assert ds["objective"].attrs["units"] == "kg"
    assert ds["uav.stall_speed"].attrs["units"] == "m/s"
    pivot = envelope.to_pandas().pivot(index="cords.count", columns="uav.stall_speed",
                                       values="objective")
    np.testing.assert_array_equal(ds["objective"].values, pivot.values)


def test_missing_pandas_is_a_clear_message(envelope, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"pip install 'catapult-opt\[pandas\]'"):
        envelope.to_pandas()


def test_simulate_returns_a_result_that_still_unpacks(paper_problem):
    launch = catapult_opt.simulate("paper_example")  # a shipped name
    trajectory, performance = launch
    assert launch.trajectory is trajectory and launch.performance is performance
    assert launch.figures["rail_length"] == performance.rail_length
    assert launch.margins == performance.margins and launch.energy is performance.energy
    history = launch.to_pandas()
    assert len(history) == len(trajectory.t) and history.attrs["units"]["work.cords"] == "J"
    # the time history against the energy audit: the cords' work at release, eq. (44)
    release = trajectory.event("release")
    at = history.index[history["t"] == release["t"]][0]
    assert history.loc[at, "work.cords"] == pytest.approx(launch.energy.cords, rel=1e-12)
    assert history.loc[at, "x"] == pytest.approx(release["x"], abs=1e-12)


def test_every_entry_point_takes_a_problem_a_path_or_a_shipped_name(paper_problem):
    path = catapult_opt.problem.resolve("paper_min_rail")
    for given_as in ("paper_min_rail", path, str(path)):
        result = catapult_opt.optimise(given_as)
        assert result.feasible and result.design["cord_count"] == 20
    assert catapult_opt.simulate(paper_problem).feasible
    with pytest.raises(ProblemError, match="fidelity full"):  # reached the comparison's check
        catapult_opt.compare("paper_example")
    table = catapult_opt.sweep("paper_example", {"uav.mass": [170.0]}, task="simulate")
    assert table.rows[0]["status"] == "ok"


MISUSES = [
    (lambda: catapult_opt.load_problem({"uav": {}}), TypeError, "name_or_path"),
    (lambda: catapult_opt.load_problem(None), TypeError, "name_or_path"),
    (lambda: catapult_opt.simulate(3.5), TypeError, "problem"),
    (lambda: catapult_opt.simulate("paper_example", simulator="fast"), TypeError, "simulator"),
    (lambda: catapult_opt.optimise("paper_min_rail", warm="garbage"), TypeError, "warm"),
    (lambda: catapult_opt.optimise("paper_min_rail", optimiser=1), TypeError, "optimiser"),
    (lambda: catapult_opt.compare(["paper_vs_full"]), TypeError, "problem"),
    (lambda: catapult_opt.compare("paper_vs_full", breakdown="no"), TypeError, "breakdown"),
    (lambda: catapult_opt.sweep("paper_max_mass", vary="uav.mass"), TypeError, "vary"),
    (lambda: catapult_opt.sweep("paper_max_mass", vary=[]), ValueError, "vary"),
    (lambda: catapult_opt.sweep("paper_max_mass", vary={}), ValueError, "nothing to vary"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, workers=0),
     ValueError, "workers = 0"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, workers=2.7),
     ValueError, "workers = 2.7"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, workers=True),
     TypeError, "workers"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, workers=10_000),
     ValueError, "workers"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, task="fly"),
     ValueError, "task"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, resume="yes"),
     TypeError, "resume"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, csv_path=""),
     ValueError, "csv_path"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, on_row=5),
     TypeError, "on_row"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, scheduler=8786),
     TypeError, "scheduler"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, workers=2,
                                scheduler="tcp://127.0.0.1:1"), ValueError, "give one"),
    (lambda: catapult_opt.sweep("paper_max_mass", {"uav.mass": "heavy"}), ValueError,
     "uav.mass"),
    (lambda: catapult_opt.load_problem("paper_example").with_values("uav.mass"), TypeError,
     "changes"),
    (lambda: catapult_opt.load_problem("paper_example").with_values({"uav.mass.x": 1}),
     ProblemError, "uav.mass.x"),
    (lambda: catapult_opt.load_problem("paper_example").with_values({"uav.mass": "heavy"}),
     ProblemError, "uav.mass"),
]


@pytest.mark.parametrize("call,kind,named", MISUSES, ids=[m[2] for m in MISUSES])
def test_a_misused_argument_is_refused_naming_it(call, kind, named):
    with pytest.raises(kind) as caught:
        call()
    assert named in str(caught.value)


def test_a_bad_scheduler_address_is_refused_naming_it(monkeypatch):
    monkeypatch.setattr("catapult_opt.cluster.CONNECT_TIMEOUT", 0.5)  # nothing listens there
    with pytest.raises(catapult_opt.SweepError, match=r"scheduler 'tcp://127\.0\.0\.1:9'"):
        catapult_opt.sweep("paper_max_mass", {"uav.mass": [170]}, scheduler="tcp://127.0.0.1:9")


@pytest.mark.parametrize("page", [README, DOCS], ids=["README", "docs"])
def test_the_python_example_runs_with_numpy_inputs_and_a_pivot(page, tmp_path, monkeypatch):
    """The README's (and the docs') notebook example, as a user runs it: no conversion by hand."""
    monkeypatch.chdir(tmp_path)  # it writes a report
    blocks = re.findall(r"```python\n(.*?)```", page.read_text(encoding="utf-8"), re.S)
    assert blocks
    namespace = {}
    exec(compile("\n".join(blocks), str(page), "exec"), namespace)  # noqa: S102
    envelope = namespace["envelope"]
    assert list(envelope.columns) == [8, 20]
    # the paper's 30 m/s with 20 cords: 176.4 kg (README: the launch envelope)
    assert envelope.loc[envelope.index[np.isclose(envelope.index, 30.0)][0], 20] == \
        pytest.approx(176.4, abs=0.05)
    assert np.isnan(envelope.loc[envelope.index[np.isclose(envelope.index, 32.0)][0], 20])
    assert namespace["again"].feasible


# -- fuzzing the API's arguments --------------------------------------------------------
VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True),
    st.text(max_size=12), st.binary(max_size=6),
    st.lists(st.one_of(st.integers(-5, 500), st.floats(allow_nan=True), st.text(max_size=3)),
             max_size=4),
    st.dictionaries(st.text(max_size=12), st.one_of(st.integers(-5, 500), st.text(max_size=4)),
                    max_size=3),
    st.sampled_from([np.float64("nan"), np.int64(3), np.array([1.0, np.inf]), np.zeros((2, 2)),
                     np.array(7), pd.Series([1, 2]), object(), len, range(3), (1, "a"),
                     b"paper_example", Path("no/such/file.yaml"), "uav.mass", "paper_example",
                     {"uav.mass": [150.0, "x"]}, {"uav.mass": np.array([np.nan])},
                     {"cords.count": range(0, 3)}, {3: [1]}, {"fidelity": [1, 2]}]),
)
#: refusals that name what is wrong: our errors, TypeError, ValueError (GridError and
#: SweepError are ValueErrors)
CLEAR = (TypeError, ValueError, ProblemError)


def _calls(problem):
    """Each public function, with the argument to fuzz in each place."""
    return {
        "load_problem": lambda v: catapult_opt.load_problem(v),
        "with_values": lambda v: problem.with_values(v),
        "with_values.value": lambda v: problem.with_values({"uav.mass": v}),
        "simulate": lambda v: catapult_opt.simulate(problem, simulator=v),
        "optimise.warm": lambda v: catapult_opt.optimise(problem, warm=v),
        "compare": lambda v: catapult_opt.compare(v),
        "sweep.vary": lambda v: catapult_opt.sweep(problem, vary=v, task="simulate",
                                                   workers=1),
        "sweep.values": lambda v: catapult_opt.sweep(problem, vary={"uav.mass": v},
                                                     task="simulate", workers=1),
        "sweep.workers": lambda v: catapult_opt.sweep(problem, vary={"uav.mass": []},
                                                      task="simulate", workers=v),
        "sweep.task": lambda v: catapult_opt.sweep(problem, vary={"uav.mass": [170.0]},
                                                   task=v, workers=0),
        "column": lambda v: catapult_opt.SweepResult(problem, [], None, []).column(v),
        "time_history": lambda v: catapult_opt.time_history(v),
        "reliability": lambda v: catapult_opt.reliability(v, samples=20, progress=False),
        "reliability.samples": lambda v: catapult_opt.reliability(
            "paper_reliability", samples=v, progress=False),
        "reliability.seed": lambda v: catapult_opt.reliability(
            "paper_reliability", samples=20, seed=v, progress=False),
        "reliability.progress": lambda v: catapult_opt.reliability(
            "paper_reliability", samples=20, progress=v),
        "calibrate": lambda v: catapult_opt.calibrate(v),
        "calibrate.data": lambda v: catapult_opt.calibrate("paper_calibration", data=v),
        "calibrate.calibrator": lambda v: catapult_opt.calibrate("paper_calibration",
                                                                 calibrator=v),
    }


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(where=st.sampled_from(sorted(_calls(None))), value=VALUES)
def test_no_api_argument_reaches_a_bare_exception(paper_problem, where, value):
    call = _calls(paper_problem)[where]
    try:
        call(value)
    except CLEAR as err:
        message = str(err)
        assert message and not message.startswith(type(err).__name__), message
    # anything else (AttributeError, KeyError, IndexError, RuntimeError...) fails the test
