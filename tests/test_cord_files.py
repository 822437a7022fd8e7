"""A user's cord data from a file in the shipped format, and the checks on any cord data.

References: the shipped table and its fit (the paper's eq. 37); the same table
rewritten in other units; hand-made bad tables, each fault named with its line.
"""

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.cords import shipped_cord
from catapult_opt.report import problem_yaml, simulation_report

SHIPPED = resources.files("catapult_opt.data").joinpath("paper-d30.csv").read_text("utf-8")


def rows(text=SHIPPED):
    return [line for line in text.splitlines() if line[:1] not in ("#", "c") and line]


def table(rows_, header="curve,elongation_m,force_N", free="5.0"):
    return f"# free_length_m: {free}\n{header}\n" + "\n".join(rows_) + "\n"


def problem_with_cord(tmp_path, text, name="my_cord.csv", where="cords"):
    """A problem file in tmp_path naming a cord file in a subdirectory."""
    (tmp_path / where).mkdir(exist_ok=True)
    (tmp_path / where / name).write_text(text)
    doc = catapult_opt.load_problem("paper_example").document
    doc["cords"]["curve"] = f"{where}/{name}"
    import yaml

    path = tmp_path / "problem.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_a_cord_file_in_the_shipped_format_gives_the_shipped_fit(tmp_path, monkeypatch):
    path = problem_with_cord(tmp_path, SHIPPED)
    monkeypatch.chdir(Path.home())  # relative to the problem file, not the current directory
    model = catapult_opt.load_problem(path).launcher.cords.model
    shipped = shipped_cord("paper-d30")
    for branch in ("loading", "unloading"):
        np.testing.assert_allclose(getattr(model, branch).coefficients,
                                   getattr(shipped, branch).coefficients, rtol=1e-9)
    assert model.reference_length == 5.0 and model.max_elongation == shipped.max_elongation


def test_percent_and_kilonewtons_give_the_same_fit(tmp_path):
    converted = []
    for line in rows():
        curve, x, f = line.split(",")
        converted.append(f"{curve},{float(x) / 5.0 * 100:.10g},{float(f) / 1000:.10g}")
    path = problem_with_cord(tmp_path, table(converted, "curve,elongation_percent,force_kN"))
    model = catapult_opt.load_problem(path).launcher.cords.model
    shipped = shipped_cord("paper-d30")
    for branch in ("loading", "unloading"):
        np.testing.assert_allclose(getattr(model, branch).coefficients,
                                   getattr(shipped, branch).coefficients, rtol=1e-9)


def _edit(index, new):
    out = rows()
    out[index] = new
    return out


@pytest.mark.parametrize("case, text, fragments", [
    ("negative force", table(_edit(3, "loading,0.38,-1008.94")),
     ["line 6", "force -1008.94 N is negative", "can only pull"]),
    ("elongation goes back", table(_edit(3, "loading,0.1,1008.94")),
     ["line 6", "elongation 0.1 m is not above the 0.2 m of line 5"]),
    ("force falls by a lot", table(_edit(10, "loading,2.05,1000.0")),
     ["line 13", "loading force falls by", "a cord's force grows"]),
    ("percent in a metre column", table([f"{c},{float(x) / 5 * 100:g},{f}" for c, x, f in
                                         (r.split(",") for r in rows())]),
     ["elongations reach 110 m", "22 times the free length", "look like percent"]),
    ("curves swapped", table([r.replace("unloading", "tmp").replace("loading", "unloading")
                              .replace("tmp", "loading") for r in rows()]),
     ["unloading curve lies above the loading curve", "swapped"]),
    ("too few points", table([r for r in rows() if not r.startswith("unloading")][:]
                             + ["unloading,0,0", "unloading,1,900", "unloading,2,1300"]),
     ["unloading: 3 point(s)", "at least 4"]),
    ("unknown unit", table(rows(), "curve,elongation_inch,force_N"),
     ["elongation_inch", "unknown elongation unit"]),
    ("no free length", "curve,elongation_m,force_N\n" + "\n".join(rows()),
     ["no '# free_length_m: <m>' line"]),
    ("not a number", table(_edit(2, "loading,0.2,abc")), ["line 5, column force_N",
                                                          "'abc' is not a number"]),
])
def test_bad_cord_files_are_refused_naming_file_and_line(tmp_path, capsys, case, text,
                                                         fragments):
    path = problem_with_cord(tmp_path, text)
    assert main(["simulate", str(path)]) == 2, case
    err = capsys.readouterr().err
    for fragment in ["cords.curve = 'cords/my_cord.csv'", *fragments]:
        assert fragment in err, (case, fragment, err)


def test_a_small_fall_of_the_force_is_a_warning_in_the_report(tmp_path):
    # 2 N less than the point before: load-cell noise, read as such
    path = problem_with_cord(tmp_path, table(_edit(10, "loading,2.05,1586.51")))
    problem = catapult_opt.load_problem(path)
    assert any("loading force falls by 2 N" in w and "noise" in w for w in problem.warnings)
    _, perf = catapult_opt.simulate(problem)
    assert "loading force falls by 2 N" in simulation_report(problem, perf)


def test_a_cord_name_that_is_neither_shipped_nor_a_file_says_so(tmp_path, capsys):
    path = problem_with_cord(tmp_path, SHIPPED)
    text = path.read_text().replace("cords/my_cord.csv", "cords/missing.csv")
    path.write_text(text)
    assert main(["simulate", str(path)]) == 2
    assert "cords.curve = 'cords/missing.csv': no such cord file" in capsys.readouterr().err


def test_cord_points_in_percent_are_refused_in_a_problem_file():
    points = [[float(x) / 5 * 100, float(f)] for _, x, f in (r.split(",") for r in rows()
                                                              if r.startswith("loading"))]
    curve = {"reference_length": 5.0, "loading": {"points": points},
             "unloading": {"points": points}}
    with pytest.raises(catapult_opt.ProblemError) as err:
        catapult_opt.load_problem("paper_example").with_values({"cords.curve": curve})
    assert any(e.startswith("cords.curve.loading:") and "look like percent" in e
               for e in err.value.errors), err.value.errors


def test_a_written_problem_names_its_cord_file_from_where_it_is_written(tmp_path):
    path = problem_with_cord(tmp_path, SHIPPED)
    problem = catapult_opt.load_problem(path)
    elsewhere = tmp_path / "results" / "deep"
    elsewhere.mkdir(parents=True)
    (elsewhere / "copy.yaml").write_text(problem_yaml(problem, "copy", elsewhere))
    again = catapult_opt.load_problem(elsewhere / "copy.yaml")
    assert again.document["cords"]["curve"] == "../../cords/my_cord.csv"
    np.testing.assert_allclose(again.launcher.cords.model.loading.coefficients,
                               problem.launcher.cords.model.loading.coefficients, rtol=0)


def test_the_report_gives_the_cord_fit_residuals_and_correlation(paper_problem, paper_run):
    text = simulation_report(paper_problem, paper_run[1])
    for branch in ("loading", "unloading"):
        data = np.array([[float(x), float(f)] for c, x, f in (r.split(",") for r in rows())
                         if c == branch])
        basis = np.column_stack([data[:, 0] ** k for k in (1, 2, 3)])
        coefficients = np.linalg.lstsq(basis, data[:, 1], rcond=None)[0]
        residual = basis @ coefficients - data[:, 1]
        r = np.corrcoef(basis @ coefficients, data[:, 1])[0, 1]
        line = next(t for t in text.splitlines() if t.strip().startswith(branch))
        assert f"r = {r:.4f}" in line
        assert f"rms {np.sqrt(np.mean(residual**2)):.4g} N" in line
        assert f"max {np.max(np.abs(residual)):.4g} N ({len(data)} points)" in line
