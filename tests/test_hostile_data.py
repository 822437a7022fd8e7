"""Hostile inputs to robust design, reliability and calibration, each refused with its name.

The launch records and cord tables a problem names are read by the problem files'
guarded reader; the scenarios, the launches of a reliability run and the samples of a
calibration are bounded (`catapult_opt.limits`).  Every case here hung, reached the
catch-all message or quoted a whole value back before.
"""

import codecs
import os
import re
import shutil
import time
from importlib import resources

import numpy as np
import pytest
import yaml

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.errors import DataError
from catapult_opt.limits import MAX_LAUNCHES, MAX_RECORD_SAMPLES, MAX_SCENARIOS
from catapult_opt.problem import resolve
from catapult_opt.records import read_record

ROBUST = yaml.safe_load(resolve("robust_min_rail").read_text(encoding="utf-8"))
RELIABILITY = yaml.safe_load(resolve("paper_reliability").read_text(encoding="utf-8"))
CALIBRATION = yaml.safe_load(resolve("paper_calibration").read_text(encoding="utf-8"))
RECORD = resolve("paper_calibration").parent / "calibration" / "run_175kg.csv"
CORD = resources.files("catapult_opt.data").joinpath("paper-d30.csv")


def refused(capsys, args, fragments, seconds=8.0) -> str:
    """Run the command; it must end with exit 2 quickly, every fragment in its message."""
    t0 = time.perf_counter()
    assert main(args) == 2, args
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    for fragment in fragments:
        assert fragment in err, (fragment, err[:2000])
    assert "--debug" not in err and "Traceback" not in err
    assert len(err) < 1500, f"a message of {len(err)} characters"
    assert elapsed < seconds, f"{elapsed:.1f} s"
    return err


def calibration_file(tmp_path, records: dict) -> str:
    doc = {**CALIBRATION, "calibrate": {**CALIBRATION["calibrate"], "runs": records}}
    path = tmp_path / "calibrate.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return str(path)


# -- launch records and cord tables: the guarded reader ------------------------------
def hostile_bytes(tmp_path) -> dict:
    text = RECORD.read_bytes()
    return {
        "Latin-1": (text.replace(b"# synthetic", b"# synth\xe9tic", 1),
                    ["line 1, column 8: byte 0xe9 is not UTF-8", "Latin-1"]),
        "UTF-16 without a mark": (text.decode().encode("utf-16-le"),
                                  ["NUL bytes", "expected CSV text in UTF-8"]),
        "over the size limit": (text + b"# padding\n" * 120_000,
                                ["larger than 1,000,000 bytes", "launch record"]),
    }


@pytest.mark.parametrize("case", ["Latin-1", "UTF-16 without a mark", "over the size limit"])
def test_a_hostile_launch_record_is_refused_naming_it(tmp_path, capsys, case):
    data, fragments = hostile_bytes(tmp_path)[case]
    record = tmp_path / "record.csv"
    record.write_bytes(data)
    refused(capsys, ["calibrate", calibration_file(tmp_path, {str(record): {"uav.mass": 175.0}})],
            [str(record), *fragments])


@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "directory"])
def test_a_launch_record_that_is_not_a_regular_file_is_refused_at_once(tmp_path, capsys,
                                                                       special):
    # a pipe was read forever (waiting for a writer), /dev/zero until memory ran out
    target = {"fifo": tmp_path / "pipe.csv", "/dev/zero": "/dev/zero",
              "directory": tmp_path}[special]
    if special == "fifo":
        os.mkfifo(target)
    why = ("cannot read the file: Is a directory" if special == "directory" else
           "not a regular file; expected a launch record")
    problem = calibration_file(tmp_path, {str(target): {"uav.mass": 175.0}})
    refused(capsys, ["calibrate", problem], [f"{target}: {why}"], seconds=5.0)
    refused(capsys, ["calibrate", problem, "--data", str(target)], [f"{target}: {why}"],
            seconds=5.0)


@pytest.mark.parametrize("bom, codec", [(codecs.BOM_UTF8, "utf-8"),
                                        (codecs.BOM_UTF16_LE, "utf-16-le")])
def test_a_launch_record_with_a_byte_order_mark_reads_as_its_twin(tmp_path, bom, codec):
    marked = tmp_path / "marked.csv"
    marked.write_bytes(bom + RECORD.read_text(encoding="utf-8").encode(codec))
    plain, twin = read_record(RECORD), read_record(marked)
    np.testing.assert_array_equal(twin.time, plain.time)
    for channel, values in plain.channels.items():
        np.testing.assert_array_equal(twin.channels[channel], values)


def test_a_sample_beyond_any_launch_is_refused_naming_line_and_column(tmp_path, capsys):
    # 1e300 m of travel made the fit's sums infinite: the catch-all message, from numpy
    lines = RECORD.read_text(encoding="utf-8").splitlines()
    row = next(i for i, line in enumerate(lines) if line[:1].isdigit()) + 50
    time_cell = lines[row].split(",")[0]
    lines[row] = f"{time_cell},1e300,0.5"
    record = tmp_path / "huge.csv"
    record.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(DataError, match=rf"line {row + 1}, column position_mm: 1e300 is beyond "
                       r"\+-1e\+07 mm"):
        read_record(record)
    refused(capsys, ["calibrate", calibration_file(tmp_path, {str(record): {"uav.mass": 175.0}})],
            [str(record), f"line {row + 1}, column position_mm"])


def test_more_record_samples_than_the_limit_are_refused_before_the_fit(tmp_path, capsys):
    # the same 271-sample record forty times under forty names: 10,840 samples
    runs = {}
    for i in range(40):
        copy = tmp_path / f"run{i}.csv"
        shutil.copyfile(RECORD, copy)
        runs[str(copy)] = {"uav.mass": 175.0}
    total = 40 * len(read_record(RECORD))
    assert total > MAX_RECORD_SAMPLES
    refused(capsys, ["calibrate", calibration_file(tmp_path, runs)],
            [f"the records hold {total:,} samples", f"more than the {MAX_RECORD_SAMPLES:,}",
             "run0.csv 271, run1.csv 271, run2.csv 271, run3.csv 271, ..."], seconds=5.0)


@pytest.mark.parametrize("case", ["fifo", "Latin-1", "over the size limit"])
def test_a_hostile_cord_table_is_refused_naming_the_key_and_the_file(tmp_path, capsys, case):
    table = tmp_path / "cord.csv"
    data = CORD.read_bytes()
    if case == "fifo":
        os.mkfifo(table)
        fragments = ["not a regular file; expected a cord table"]
    elif case == "Latin-1":
        table.write_bytes(data.replace("\u00d8".encode(), b"\xd8"))
        fragments = ["byte 0xd8 is not UTF-8", "Latin-1"]
    else:
        table.write_bytes(data + b"# padding\n" * 120_000)
        fragments = ["larger than 1,000,000 bytes, the most a cord table may hold"]
    doc = {**RELIABILITY, "cords": {**RELIABILITY["cords"], "curve": "cord.csv"}}
    problem = tmp_path / "cord_file.yaml"
    problem.write_text(yaml.safe_dump(doc, sort_keys=False))
    refused(capsys, ["simulate", str(problem)], ["cords.curve = 'cord.csv'", *fragments],
            seconds=5.0)


# -- robust design and reliability: sizes and numbers --------------------------------
def test_more_scenarios_than_the_limit_are_refused_before_the_build(tmp_path, capsys):
    # 64 scenarios of an infeasible design ran for over 3 minutes and 6 GB
    scenarios = {f"s{i}": {"cords.force_scale": 1.0 + i * 1e-4}
                 for i in range(MAX_SCENARIOS + 1)}
    path = tmp_path / "many.yaml"
    path.write_text(yaml.safe_dump({**ROBUST, "scenarios": scenarios}, sort_keys=False))
    refused(capsys, ["optimise", str(path)],
            [str(path), f"scenarios: {MAX_SCENARIOS + 1} scenarios, more than the "
             f"{MAX_SCENARIOS} a robust design may have besides the nominal one"], seconds=5.0)


@pytest.mark.parametrize("section, value, fragments", [
    ("scenarios", {"cold": {"cords.force_scale": 10**400}},
     ["scenarios.cold.cords.force_scale = <an integer of 401 digits>: expected a finite number"]),
    ("uncertainty", {"uav.mass": {"normal": [10**400, 1.0]}},
     ["uncertainty.uav.mass.normal = [<an integer of 401 digits>, 1.0]", "finite numbers"]),
    ("scenarios", {"cold": [1.0] * 20_000}, ["scenarios.cold = [1.0, 1.0", "...: expected"]),
    ("uncertainty", {"uav.mass": {"normal": [1.0] * 20_000}},
     ["uncertainty.uav.mass.normal = [1.0, 1.0", "...: expected [mean, sd]"]),
])
def test_a_huge_number_or_value_in_the_new_sections_is_named_briefly(tmp_path, capsys,
                                                                    section, value, fragments):
    # an integer beyond a float reached the catch-all OverflowError; a long list was
    # quoted back whole
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**RELIABILITY, section: value}, sort_keys=False))
    refused(capsys, ["reliability", str(path)], [str(path), *fragments])


def test_too_many_launches_are_refused_by_the_command_and_the_api(capsys):
    refused(capsys, ["reliability", "paper_reliability", "--samples", str(MAX_LAUNCHES + 1)],
            [f"--samples {MAX_LAUNCHES + 1}: expected an integer in [1, {MAX_LAUNCHES:,}]"])
    with pytest.raises(ValueError, match=rf"samples = {MAX_LAUNCHES + 1}: expected an integer "
                       rf"in \[1, {MAX_LAUNCHES}\]"):
        catapult_opt.reliability("paper_reliability", samples=MAX_LAUNCHES + 1)


@pytest.mark.parametrize("kwargs, error, fragment", [
    ({"samples": "100"}, TypeError,
     f"samples: expected an integer in [1, {MAX_LAUNCHES}], got str '100'"),
    ({"samples": 1.5}, ValueError, "samples = 1.5: expected an integer in [1, "),
    ({"samples": True}, TypeError, "samples: expected an integer in [1, "),
    ({"samples": 0}, ValueError, f"samples = 0: expected an integer in [1, {MAX_LAUNCHES}]"),
    ({"seed": -1}, ValueError, "seed = -1: expected an integer >= 0"),
    ({"settings": {"samples": 10}}, TypeError, "settings: expected a ReliabilitySettings"),
    ({"progress": "no"}, TypeError, "progress: expected True or False, got str 'no'"),
])
def test_a_misused_reliability_argument_is_named(kwargs, error, fragment):
    # a string or a float of samples was converted silently; a dict of settings reached
    # a bare AttributeError
    with pytest.raises(error) as caught:
        catapult_opt.reliability("paper_reliability", **{"progress": False, **kwargs})
    assert fragment in str(caught.value)


def test_numpy_integers_are_samples_and_seeds():
    result = catapult_opt.reliability("paper_reliability", samples=np.int64(40),
                                      seed=np.uint32(3), progress=False)
    again = catapult_opt.reliability("paper_reliability", samples=40, seed=3, progress=False)
    assert result.samples == 40
    assert result.count() == again.count()


def test_a_scatter_no_sample_survives_is_reported_as_such(tmp_path, capsys):
    # sd 1e300 kg: P(0 < mass <= 10000 kg) is about 4e-297, so every sample is invalid;
    # the report claimed a batch engine ("no C compiler") and a step of nan ms
    doc = {**RELIABILITY, "uncertainty": {"uav.mass": {"normal": [175.0, 1e300]}}}
    path = tmp_path / "wide.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    assert main(["reliability", str(path), "--samples", "200"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"every requirement +0/200 +0\.00 %", out)
    assert "samples outside the inputs' valid ranges: 200" in out
    assert "Batch simulation: none (no sample was valid)" in out and "nan" not in out


@pytest.mark.parametrize("command, option, input_file", [
    ("calibrate", "--out", "calibration/run_175kg.csv"),
    ("calibrate", "--json", "calibration/run_120kg.csv"),
    ("calibrate", "--data", None),
    ("simulate", "--json", "cord.csv"),
])
def test_an_output_onto_an_input_file_is_refused_and_the_file_kept(tmp_path, capsys,
                                                                   command, option,
                                                                   input_file):
    # calibrate --out onto a record named in the problem replaced the measurements
    # with the calibrated problem file
    shutil.copytree(RECORD.parent, tmp_path / "calibration")
    (tmp_path / "cord.csv").write_bytes(CORD.read_bytes())
    doc = {**CALIBRATION, "cords": {**CALIBRATION["cords"], "curve": "cord.csv"}}
    problem = tmp_path / "calibrate.yaml"
    problem.write_text(yaml.safe_dump(doc, sort_keys=False))
    if option == "--data":  # the record given on the command line, and --out onto it
        record = tmp_path / "calibration" / "run_175kg.csv"
        args = [command, str(problem), "--data", str(record), "--out", str(record)]
        target, what = record, f"the launch record {record}"
    else:
        target = tmp_path / input_file
        args = [command, str(problem), option, str(target)]
        what = ("the cord table cord.csv" if input_file == "cord.csv"
                else f"the launch record {input_file}")
    before = target.read_bytes()
    refused(capsys, args, [f"output {target} is {what}; choose another path"])
    assert target.read_bytes() == before
