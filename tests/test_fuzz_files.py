# derandomized: CI runs the very examples seen here; widen max_examples to explore
"""Fuzzing problem files: bytes and YAML structures never reach a bare exception.

Two strategies feed ``catapult-opt simulate``: file bytes (encodings, byte-order marks,
stray bytes, cuts, binary) and YAML structures (nesting, aliases, duplicate keys, huge
and non-finite numbers inside nested keys, cord curves, scenarios, uncertainty and
calibration sections included).  Whatever the file, the command ends with 0, 1 or 2,
never with the catch-all message, and a refusal names the file in a message of bounded
length.  A third strategy feeds the launch-record reader mutated records: each is read
(finite, increasing in time) or refused with a `DataError` naming the file.
"""

import copy
import math
import time
from pathlib import PurePath

import numpy as np
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from catapult_opt.cli import main
from catapult_opt.errors import DataError
from catapult_opt.problem import resolve
from catapult_opt.records import read_record

EXAMPLE = resolve("paper_example").read_text(encoding="utf-8")
BASE = yaml.safe_load(EXAMPLE)
# the same launch with a cord curve of its own, so that fuzzing reaches its nested numbers
CUSTOM = copy.deepcopy(BASE)
CUSTOM["cords"]["curve"] = {
    "reference_length": 5.0,
    "loading": {"points": [[0.5, 1090.0], [1.0, 1320.0], [2.0, 1690.0], [4.0, 2600.0],
                           [5.5, 3300.0]]},
    "unloading": {"coefficients": {"a1": 1609.0, "a2": -617.95, "a3": 81.032}},
}
# robust design, reliability and calibration: their sections are checked as the file loads
ROBUST = yaml.safe_load(resolve("robust_min_rail").read_text(encoding="utf-8"))
RELIABILITY = yaml.safe_load(resolve("paper_reliability").read_text(encoding="utf-8"))
CALIBRATION = yaml.safe_load(resolve("paper_calibration").read_text(encoding="utf-8"))
RECORDS = resolve("paper_calibration").parent / "calibration"
CALIBRATION["calibrate"]["runs"] = {str(RECORDS / PurePath(name).name): values
                                    for name, values in CALIBRATION["calibrate"]["runs"].items()}
DOCUMENTS = [BASE, CUSTOM, ROBUST, RELIABILITY, CALIBRATION]
FUZZ = settings(max_examples=100, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])


def run(tmp_path, capsys, data: bytes) -> None:
    path = tmp_path / "fuzzed.yaml"
    path.write_bytes(data)
    t0 = time.perf_counter()
    code = main(["simulate", str(path)])
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert code in (0, 1, 2)
    # an unexpected exception prints the catch-all message that points to --debug
    assert "--debug" not in err and "Traceback" not in err, err[:3000]
    if code == 2:
        assert str(path) in err
        assert len(err) < 8000, f"a message of {len(err)} characters"
    assert elapsed < 30.0


# -- bytes ------------------------------------------------------------------------------
CODECS = ["utf-8", "utf-8-sig", "utf-16", "utf-16-le", "utf-16-be", "utf-32", "latin-1",
          "cp1252", "ascii"]


@st.composite
def file_bytes(draw):
    text = EXAMPLE.replace("paper example", draw(st.text(max_size=10)))
    data = text.encode(draw(st.sampled_from(CODECS)), errors="replace")
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["splice", "cut", "double", "binary"]))
        i = draw(st.integers(0, len(data)))
        if kind == "splice":
            data = data[:i] + draw(st.binary(min_size=1, max_size=6)) + data[i:]
        elif kind == "cut":
            data = data[:i]
        elif kind == "double":
            j = data.rfind(b"\n", 0, i) + 1
            k = data.find(b"\n", i)
            line = data[j:k + 1 if k >= 0 else len(data)]
            data = data[:j] + line + data[j:]
        else:
            data = draw(st.binary(max_size=200))
    return data


@FUZZ
@given(data=file_bytes())
def test_fuzzed_file_bytes_never_reach_a_bare_exception(tmp_path, capsys, data):
    run(tmp_path, capsys, data)


# -- YAML structures ----------------------------------------------------------------------
numbers = st.one_of(
    st.integers(0, 420).map(lambda k: 10**k), st.integers(0, 420).map(lambda k: -(10**k)),
    st.sampled_from([math.inf, -math.inf, math.nan, 1e308, -1e308, 5e-324, 0.0, -0.0]),
    st.floats(), st.integers())
leaves = st.one_of(numbers, st.text(max_size=12), st.none(), st.booleans(),
                   st.binary(max_size=6), st.dates())
structures = st.recursive(leaves, lambda inner: st.lists(inner, max_size=4)
                          | st.dictionaries(st.text(max_size=6), inner, max_size=4),
                          max_leaves=20)


def nested(depth: int, value):
    for _ in range(depth):
        value = [value]
    return value


values = st.one_of(numbers, structures,
                   st.tuples(st.integers(1, 60), numbers).map(lambda t: nested(*t)))


def paths(node, prefix=()):
    """Every place in a document a value can go: keys of mappings, items of lists."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*prefix, key)
            yield from paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield (*prefix, i)
            yield from paths(value, (*prefix, i))


def fits(node, key) -> bool:
    """``node[key]`` is there to read or replace."""
    if isinstance(node, dict):
        return key in node
    return isinstance(node, list) and isinstance(key, int) and key < len(node)


@st.composite
def yaml_files(draw):
    doc = copy.deepcopy(draw(st.sampled_from(DOCUMENTS)))
    places = sorted(paths(doc), key=repr)
    shared = draw(values)  # put twice, the same object: YAML writes an anchor and an alias
    for _ in range(draw(st.integers(1, 3))):
        *parents, leaf = draw(st.sampled_from(places))
        node = doc
        for key in parents:  # an earlier change may have replaced a part of the path
            node = fits(node, key) and node[key]
        if fits(node, leaf):
            node[leaf] = shared if draw(st.booleans()) else draw(values)
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=draw(st.booleans()))
    if draw(st.booleans()):  # a key given twice: repeat one line of the file
        lines = text.splitlines(keepends=True)
        i = draw(st.integers(0, len(lines) - 1))
        lines.insert(i, lines[i])
        text = "".join(lines)
    return text.encode("utf-8")


@settings(FUZZ, max_examples=200)
@given(data=yaml_files())
def test_fuzzed_yaml_structures_never_reach_a_bare_exception(tmp_path, capsys, data):
    run(tmp_path, capsys, data)


# -- launch records -----------------------------------------------------------------------
RECORD = (RECORDS / "run_175kg.csv").read_bytes()


@st.composite
def record_bytes(draw):
    """A launch record with cells replaced by numbers of any size, cut, spliced, re-encoded."""
    lines = RECORD.decode("utf-8").splitlines(keepends=True)
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        cells = lines[i].rstrip("\n").split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = repr(draw(numbers)) if draw(st.booleans()) else draw(st.text(max_size=8))
        lines[i] = ",".join(cells) + "\n"
    data = "".join(lines).encode(draw(st.sampled_from(CODECS)), errors="replace")
    if draw(st.booleans()):
        i = draw(st.integers(0, len(data)))
        data = data[:i] + draw(st.binary(max_size=6)) + data[i + draw(st.integers(0, 40)):]
    return data


@FUZZ
@given(data=record_bytes())
def test_fuzzed_launch_records_are_read_or_refused_naming_the_file(tmp_path, data):
    path = tmp_path / "record.csv"
    path.write_bytes(data)
    t0 = time.perf_counter()
    try:
        record = read_record(path)
    except DataError as err:  # nothing else: a DataError is exit 2 naming the file
        assert str(err).startswith(f"{path}: ") and len(str(err)) < 8000
    else:
        assert len(record) > 0 and np.all(np.diff(record.time) > 0)
        assert all(np.all(np.isfinite(v)) for v in record.channels.values())
    assert time.perf_counter() - t0 < 5.0
