"""catapult-opt calibrate: bad records and sections give exit 2 and say where; the output
problem file is one that simulate accepts, with the fitted values in it."""

import json

import numpy as np
import pytest
import yaml

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.records import parse_record

GOOD = "time_s,position_m\n" + "".join(f"{0.002 * i:.3f},{0.5 * 80 * (0.002 * i) ** 2:.6f}\n"
                                        for i in range(20))


def _bad(lines: dict) -> str:
    """GOOD with some lines (1-based) replaced."""
    rows = GOOD.splitlines()
    for number, text in lines.items():
        rows[number - 1] = text
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize("case, text, fragments", [
    ("NaN", _bad({5: "0.008,nan"}), ["bad.csv", "line 5", "position_m", "not a number"]),
    ("empty cell", _bad({6: "0.010,"}), ["line 6", "position_m", "empty"]),
    ("time not increasing", _bad({7: "0.008,0.003"}),
     ["line 7", "time_s", "not after", "line 6", "must increase"]),
    ("missing time column", GOOD.replace("time_s,", "clock_s,"),
     ["unknown column 'clock_s'", "no time column"]),
    ("no measured column", "time_s\n0\n0.002\n0.004\n", ["no measured column"]),
    ("unknown unit", GOOD.replace("position_m", "position_furlong"),
     ["position_furlong", "unknown unit 'furlong'", "m or mm or cm"]),
    ("unknown column", GOOD.replace("position_m", "positon_m"),
     ["positon_m", "did you mean 'position'"]),
    ("fewer samples than parameters", "time_s,position_m\n0,0\n0.002,0.0002\n",
     ["bad.csv", "2 samples", "fewer than the 3 parameters"]),
    ("travel measured the other way", GOOD.replace(",0.", ",-0."),
     ["position_m", "travel goes negative", "flip its sign"]),
    ("a row too short", _bad({4: "0.006"}), ["line 4", "1 cells, the header has 2"]),
])
def test_a_bad_record_exits_2_naming_file_line_and_column(tmp_path, capsys, case, text,
                                                         fragments):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert main(["calibrate", "paper_calibration", "--data", str(path)]) == 2, case
    err = capsys.readouterr().err
    for fragment in fragments:
        assert fragment in err, (case, fragment, err)
    assert "Traceback" not in err


def test_units_from_the_header_are_converted_to_si():
    si = parse_record("time_s,position_m,speed_m/s,acceleration_m/s^2\n0,0,0,9.80665\n"
                      "0.002,0.001,0.5,19.6133\n", "si.csv")
    other = parse_record("time (ms),position [mm],speed_km/h,acceleration_g\n0,0,0,1\n"
                         "2,1,1.8,2\n", "other.csv")
    np.testing.assert_allclose(other.time, si.time, rtol=1e-12)
    for channel in si.channels:
        np.testing.assert_allclose(other.channels[channel], si.channels[channel], rtol=1e-12)


def test_samples_before_the_pin_release_are_left_out():
    record = parse_record("time_s,speed_m/s\n-0.004,0\n-0.002,0\n0,0\n0.002,0.2\n", "r.csv")
    assert record.before_start == 2 and list(record.time) == [0.0, 0.002]


@pytest.mark.parametrize("section, fragment", [
    ({"parameters": {"catapult.frictoin": {"min": 0, "max": 0.3}}},
     "calibrate.parameters.catapult.frictoin: not a numeric key of the launcher; did you mean "
     "'catapult.friction'"),
    ({"parameters": {"cords.count": {"min": 10, "max": 30}}},
     "calibrate.parameters.cords.count: an integer key cannot be fitted"),
    ({"parameters": {"catapult.friction": {"min": 0.2, "max": 0.3}}},
     "the bounds [0.2, 0.3] exclude the value given, catapult.friction = 0.1"),
    ({"parameters": {"catapult.friction": {"min": 0.3, "max": 0.1}}},
     "min = 0.3 is not below max = 0.1"),
    ({"parameters": {"catapult.friction": {"min": 0, "max": 0.3}},
      "runs": {"a.csv": {"catapult.friction": 0.1}}},
     "calibrate.runs.a.csv.catapult.friction: fitted (calibrate.parameters)"),
    ({"parameters": {"catapult.friction": {"min": 0, "max": 0.3}},
      "runs": {"a.csv": {"uav.mass": -5.0}}}, "calibrate.runs.a.csv.uav.mass = -5.0"),
    ({"parameters": {}}, "calibrate.parameters = {}: expected at least one key to fit"),
])
def test_a_bad_calibrate_section_names_the_key(section, fragment):
    problem = catapult_opt.load_problem("paper_calibration")
    with pytest.raises(catapult_opt.ProblemError) as err:
        problem.with_values({"calibrate": section})
    assert any(fragment in e for e in err.value.errors), err.value.errors


@pytest.mark.parametrize("key, bounds, fragment", [
    ("uav.stall_speed", {"min": 20.0, "max": 30.0}, "does not enter the launch's equation"),
    ("environment.temperature_offset", {"min": -20.0, "max": 20.0}, "not linear in it"),
])
def test_keys_the_fit_cannot_vary_are_refused_with_the_reason(key, bounds, fragment):
    problem = catapult_opt.load_problem("paper_calibration").with_values({
        "environment.air_density": None,
        "calibrate.parameters": {key: bounds, "catapult.friction": {"min": 0, "max": 0.3}}})
    with pytest.raises(catapult_opt.ProblemError) as err:
        catapult_opt.calibrate(problem)
    assert any(f"calibrate.parameters.{key}" in e and fragment in e
               for e in err.value.errors), err.value.errors


def test_calibrated_problem_file_simulates_with_the_fitted_values(tmp_path, capsys,
                                                                 monkeypatch):
    monkeypatch.chdir(tmp_path)  # the shipped example runs by name from any directory
    out, report = tmp_path / "out" / "calibrated.yaml", tmp_path / "fit.json"
    code = main(["calibrate", "paper_calibration", "--out", str(out), "--json", str(report),
                 "--plots", str(tmp_path / "plots")])
    text = capsys.readouterr().out
    assert code == 0, text
    fit = json.loads(report.read_text())
    doc = yaml.safe_load(out.read_text())
    assert "calibrate" not in doc
    for key, entry in fit["parameters"].items():
        group, name = key.split(".")
        assert doc[group][name] == pytest.approx(entry["value"], rel=1e-12)
        lo, hi = entry["interval_95"]
        assert f"{key} = {entry['value']:.6g} (95 %: {lo:.6g} to {hi:.6g})" in out.read_text()
    assert main(["simulate", str(out)]) in (0, 1)
    assert "LAUNCH FAILS" not in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == [
        f"calibration_run_{m}.{f}" for m in ("120kg", "175kg") for f in ("png", "svg")]
    for heading in ("Fitted values with 95 % confidence intervals", "Correlation of the fitted",
                    "RMS per run and channel", "re-simulation"):
        assert heading in text
