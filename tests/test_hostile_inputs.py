"""Hostile problem files and arguments: each refused quickly, exit 2, the file and key named.

Every case here reached the catch-all message, ran for minutes, or was accepted
with a wrong value before the file reader and the number checks were guarded.
"""

import codecs
import copy
import time

import pytest
import yaml

from catapult_opt.cli import main
from catapult_opt.limits import MAX_CORDS, MAX_RK4_STEPS, MAX_SWEEP_POINTS, MAX_WORKERS
from catapult_opt.problem import load_problem, resolve

EXAMPLE = resolve("paper_example").read_text(encoding="utf-8")
MIN_RAIL = yaml.safe_load(resolve("paper_min_rail").read_text())


def changed(doc: dict, path: str, value) -> dict:
    doc = copy.deepcopy(doc)
    *parents, leaf = path.split(".")
    node = doc
    for key in parents:
        node = node.setdefault(key, {})
    node[leaf] = value
    return doc


def curve(**branches) -> dict:
    """A paper_example document with a user cord curve."""
    return changed(yaml.safe_load(EXAMPLE), "cords.curve", {"reference_length": 5.0,
                                                            **branches})


PAPER = {"points": [[0.5, 1090.0], [1.0, 1320.0], [2.0, 1690.0], [4.0, 2600.0],
                    [5.5, 3300.0]]}
BILLION_LAUGHS = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 10)}]\n"
    for i in range(9))
BIG = "1234567890" * 40  # a 400-digit integer

# (case, file bytes, fragments the message must contain)
FILES = [
    ("Latin-1 text", EXAMPLE.encode("latin-1"),  # its first line has a \u00d8
     ["line 1, column 46: byte 0xd8 is not UTF-8", "Latin-1", "save the file as UTF-8"]),
    ("UTF-16 without a byte-order mark", EXAMPLE.encode("utf-16-le"),
     ["NUL bytes", "UTF-16 without a byte-order mark"]),
    ("binary", bytes(range(256)) * 4, ["NUL bytes", "not a text file"]),
    ("a broken UTF-16 file", codecs.BOM_UTF16_LE + b"n\x00a\x00\x00\xdc",
     ["UTF-16 byte-order mark", "is not UTF-16"]),
    ("deep nesting", b"uav: " + b"[" * 100 + b"]" * 100 + b"\n",
     ["line 1, column 37", "nested deeper than 32 levels"]),
    ("very deep nesting", b"uav: " + b"[" * 50_000 + b"]" * 50_000 + b"\n",
     ["line 1, column", "maximum nesting depth"]),
    ("an alias bomb", BILLION_LAUGHS.encode(), ["alias bomb", "more than 200,000 values"]),
    ("a recursive alias", b"uav: &u [1, *u]\n", ["*u refers to the collection it is inside"]),
    ("a duplicate key", EXAMPLE.replace("  mass: 175.0", "  mass: 175.0\n  mass: 60.0"
                                        ).encode(),
     ["line 7, column 3: uav.mass: the key is given twice", "first on line 6"]),
    ("a 10 MB list in a number key", b"uav:\n  mass: [" + b"1.0, " * 2_000_000 + b"]\n",
     ["larger than 1,000,000 bytes"]),
    ("a 900 kB list in a number key",
     EXAMPLE.replace("mass: 175.0", "mass: [" + "1.0, " * 180_000 + "1.0]").encode(),
     ["uav.mass = [1.0, 1.0, 1.0", "...: expected a number in (0, 10000] (kg)"]),
    ("a 400-digit integer", EXAMPLE.replace("mass: 175.0", f"mass: {BIG}").encode(),
     ["uav.mass = <an integer of 400 digits>: expected a number in (0, 10000]"]),
    ("an integer of 5000 digits", EXAMPLE.replace("mass: 175.0", "mass: " + "9" * 5000
                                                  ).encode(),
     ["line 6, column 9", "an integer of 5000 digits"]),
    ("1.0e308 read as text", EXAMPLE.replace("mass: 175.0", "mass: 1.0e308").encode(),
     ["uav.mass = '1.0e308'", "needs a decimal point and a sign after the e", "1.0e+308"]),
    ("two documents", (EXAMPLE + "---\n" + EXAMPLE).encode(), ["YAML syntax error"]),
]


@pytest.mark.parametrize("case, data, fragments", FILES, ids=[c[0] for c in FILES])
def test_hostile_file_is_refused_quickly_naming_the_file(tmp_path, capsys, case, data,
                                                         fragments):
    path = tmp_path / "hostile.yaml"
    path.write_bytes(data)
    t0 = time.perf_counter()
    assert main(["simulate", str(path)]) == 2, case
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert str(path) in err
    for fragment in fragments:
        assert fragment in err, (case, fragment, err[:2000])
    assert "--debug" not in err and "Traceback" not in err
    assert len(err) < 1500, f"{case}: a message of {len(err)} characters"
    assert elapsed < 8.0, f"{case}: {elapsed:.1f} s"


@pytest.mark.parametrize("bom, codec", [(codecs.BOM_UTF8, "utf-8"),
                                        (codecs.BOM_UTF16_LE, "utf-16-le"),
                                        (codecs.BOM_UTF16_BE, "utf-16-be"),
                                        (codecs.BOM_UTF32_LE, "utf-32-le")])
def test_a_file_with_a_byte_order_mark_reads_as_its_utf8_twin(tmp_path, bom, codec):
    path = tmp_path / "marked.yaml"
    path.write_bytes(bom + EXAMPLE.replace("paper example", "caf\u00e9").encode(codec))
    twin = tmp_path / "plain.yaml"
    twin.write_text(EXAMPLE.replace("paper example", "caf\u00e9"), encoding="utf-8")
    assert load_problem(path).document == load_problem(twin).document
    assert load_problem(path).name == "caf\u00e9"


def test_a_device_is_not_a_problem_file(capsys):
    assert main(["simulate", "/dev/zero"]) == 2
    err = capsys.readouterr().err
    assert "/dev/zero" in err and "not a regular file" in err


# (case, document, fragments): values that were accepted, or blamed on another key
DOCUMENTS = [
    ("NaN in cord points", curve(loading={"points": [[0.5, 1090.0], [float("nan"), 1320.0],
                                                     [2.0, 1690.0]]}, unloading=PAPER),
     ["cords.curve.loading.points[1][0] = nan", "finite"]),
    ("inf in cord coefficients", curve(loading=PAPER, unloading={"coefficients": {
        "a1": float("inf"), "a2": -617.95, "a3": 81.032}}),
     ["cords.curve.unloading.coefficients.a1 = inf", "finite"]),
    ("max_elongation NaN", curve(loading={"coefficients": {"a1": 1609.0, "a2": -617.95,
                                                           "a3": 81.032}},
                                 unloading={"coefficients": {"a1": 1609.0, "a2": -617.95,
                                                             "a3": 81.032}},
                                 max_elongation=float("nan")),
     ["cords.curve.max_elongation = nan", "finite"]),
    ("infinite reference_length", changed(curve(loading=PAPER, unloading=PAPER),
                                          "cords.curve.reference_length", float("inf")),
     ["cords.curve.reference_length = inf", "finite"]),
    ("cords that push under paper (negative force)", curve(
        loading={"coefficients": {"a1": 1000.0, "a2": -3000.0, "a3": 10.0}},
        unloading={"coefficients": {"a1": 1000.0, "a2": -3000.0, "a3": 10.0}},
        max_elongation=5.5), ["cords.curve.loading", "a cord cannot push"]),
    ("cords that push past position (1) under paper", curve(
        loading={"coefficients": {"a1": 1000.0, "a2": 3000.0, "a3": 10.0}},
        unloading=PAPER, max_elongation=5.5),
     ["cords.curve.loading", "past position (1)", "corrections.mirror"]),
    ("a section given as null", changed(MIN_RAIL, "uav", None), ["uav: missing section"]),
    ("cord count of 1e9 as a bound", changed(MIN_RAIL, "optimise.variables", {
        **MIN_RAIL["optimise"]["variables"], "cords.count": {"min": 1, "max": 10**9}}),
     ["optimise.variables.cords.count.max = 1000000000", f"[1, {MAX_CORDS}]"]),
    ("more cords than the limit", changed(MIN_RAIL, "cords.count", MAX_CORDS + 1),
     [f"cords.count = {MAX_CORDS + 1}", f"[1, {MAX_CORDS}]"]),
    ("the largest grid", changed(changed(MIN_RAIL, "optimise.intervals", {
        "power_stroke": 2000, "inertial_run": 2000, "braking": 2000}), "optimise.substeps", 50),
     ["optimise.intervals = [2000, 2000, 2000], substeps = 50, refinements = 3",
      "2400000 RK4 steps", f"more than the {MAX_RK4_STEPS} allowed"]),
    ("a simulation of 60 million samples", changed(changed(MIN_RAIL, "simulation.step", 1e-5),
                                                   "simulation.max_time", 600.0),
     ["simulation.max_time = 600.0, simulation.step = 1e-05: 6e+07 samples",
      "more than the 1,000,000 allowed"]),
    ("a sweep count of 1e20", changed(MIN_RAIL, "sweep", {"vary": {"uav.mass": "150:170:1e20"}}),
     ["sweep.vary.uav.mass: count '1e20'", f"[1, {MAX_SWEEP_POINTS}]"]),
    ("a sweep grid too large", changed(MIN_RAIL, "sweep", {"vary": {
        "uav.mass": "150:170:200", "uav.thrust": "0:500:200"}}),
     ["sweep.vary.uav.mass, uav.thrust: the grid has 200 (uav.mass) x 200 (uav.thrust) = "
      "40000 points", f"more than the {MAX_SWEEP_POINTS}"]),
    ("sweep workers above the limit", changed(MIN_RAIL, "sweep", {
        "vary": {"uav.mass": [150.0]}, "workers": MAX_WORKERS + 1}),
     [f"sweep.workers = {MAX_WORKERS + 1}", f"[1, {MAX_WORKERS}]"]),
]


@pytest.mark.parametrize("case, document, fragments", DOCUMENTS, ids=[c[0] for c in DOCUMENTS])
def test_bad_number_anywhere_is_refused_naming_its_key(tmp_path, capsys, case, document,
                                                       fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(document))
    assert main(["simulate", str(path)]) == 2, case
    err = capsys.readouterr().err
    assert str(path) in err
    for fragment in fragments:
        assert fragment in err, (case, fragment, err)
    assert "--debug" not in err


def test_a_curve_whose_polynomial_pushes_past_position_1_is_fine_with_the_mirror(tmp_path):
    doc = curve(loading={"coefficients": {"a1": 1000.0, "a2": 3000.0, "a3": 10.0}},
                unloading=PAPER, max_elongation=5.5)
    path = tmp_path / "mirrored.yaml"
    path.write_text(yaml.safe_dump({**doc, "fidelity": "full"}))
    assert load_problem(path).fidelity == "full"


@pytest.mark.parametrize("args, fragments", [
    (["--vary", "uav.mass"], ["--vary 'uav.mass': expected PATH=START:STOP:COUNT"]),
    (["--vary", "uav.mass=150:170:1e20"], ["--vary uav.mass: count '1e20'",
                                           f"[1, {MAX_SWEEP_POINTS}]"]),
    (["--vary", "uav.mass=150:170:200", "--vary", "uav.thrust=0:500:200"],
     ["the grid has 200 (uav.mass) x 200 (uav.thrust) = 40000 points"]),
    (["--vary", "uav.mass=150,160", "--workers", "100000"],
     [f"--workers 100000: expected an integer in [1, {MAX_WORKERS}]"]),
])
def test_bad_sweep_argument_is_exit_2_without_repeating_the_option(capsys, args, fragments):
    t0 = time.perf_counter()
    assert main(["sweep", "paper_min_rail", *args]) == 2
    err = capsys.readouterr().err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert "--vary --vary" not in err and "--debug" not in err
    assert time.perf_counter() - t0 < 5.0
