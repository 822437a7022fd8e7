"""Resuming from an edited or corrupted sweep CSV: refused naming the file, row and column,
or (a row deleted) only the missing point solved; the fuzzer's edits never reach a bare
exception."""

import csv
import io

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from catapult_opt.cli import main
from catapult_opt.sweep_grid import parse_vary
from catapult_opt.sweep_table import columns_of, read_csv
from catapult_opt.sweeps import sweep

VARY = "uav.mass=165,170,175"
AXES = [parse_vary(VARY)]
ARGS = ["sweep", "paper_example", "--task", "simulate", "--vary", VARY]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The CSV of a finished three-point sweep, as text."""
    out = tmp_path_factory.mktemp("sweep") / "s.csv"
    sweep("paper_example", {"uav.mass": [165.0, 170.0, 175.0]}, task="simulate",
          csv_path=out)
    return out.read_text()


def edited(text: str, row: int, column: str, value: str) -> str:
    """The CSV with one cell of data row ``row`` (1 = the first) replaced."""
    rows = list(csv.reader(io.StringIO(text)))
    rows[row][rows[0].index(column)] = value
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue()


def lines(text: str) -> list[str]:
    return text.splitlines(keepends=True)


# (case, edit of the CSV text, fragments of the message)
EDITS = [
    ("a status of banana", lambda t: edited(t, 2, "status", "banana"),
     ["row 2 (line 3), column status: 'banana' is not one of ok, requirements not met"]),
    ("a cord count of 19.7", lambda t: edited(t, 1, "design.cord_count", "19.7"),
     ["row 1 (line 2), column design.cord_count: '19.7' is not an integer"]),
    ("a corrupted value", lambda t: edited(t, 3, "rail_length", "9.4.1"),
     ["row 3 (line 4), column rail_length: '9.4.1' is not a number"]),
    ("an infinite value", lambda t: edited(t, 1, "release_speed", "inf"),
     ["column release_speed: 'inf' is not a finite number"]),
    ("a flag that is no flag", lambda t: edited(t, 1, "verified", "yes"),
     ["column verified: 'yes' is not True or False"]),
    ("verified beside a failing status", lambda t: edited(edited(t, 1, "verified", "True"),
                                                          1, "status", "launch fails"),
     ["row 1 (line 2), column verified: True does not go with status 'launch fails'"]),
    ("negative iterations", lambda t: edited(t, 2, "iterations", "-3"),
     ["column iterations: '-3' is negative"]),
    ("an empty status", lambda t: edited(t, 2, "status", ""), ["column status: '' is not one of"]),
    ("an empty swept value", lambda t: edited(t, 2, "uav.mass", ""),
     ["column uav.mass: '' is empty"]),
    ("a point off the grid", lambda t: edited(t, 2, "uav.mass", "171.0"),
     ["row 2 (line 3): the point uav.mass = 171.0 is not on this sweep's grid"]),
    ("another problem's digest", lambda t: edited(t, 3, "problem_digest", "0123456789ab"),
     ["row 3 (line 4): written for another problem or task"]),
    ("a row cut short", lambda t: t[:-20],
     ["row 3 (line 4):", f"cells, the header has {len(columns_of(AXES))}; "
      "the CSV was edited or cut short"]),
    ("a row given twice", lambda t: t + lines(t)[1], ["row 4 (line 5): the point 165.0 is "
                                                      "there twice"]),
    ("a renamed column", lambda t: t.replace("rail_length", "rail", 1),
     ["not the CSV of this sweep (no column rail_length)"]),
    ("a byte that is not UTF-8", lambda t: t.replace("ok", "\udcff", 1).encode(
        "utf-8", "surrogateescape").decode("latin-1"), ["is not UTF-8"]),
    ("nothing at all", lambda t: "", ["empty; expected the CSV of a sweep"]),
]


@pytest.mark.parametrize("case, edit, fragments", EDITS, ids=[e[0] for e in EDITS])
def test_an_edited_csv_is_refused_naming_file_row_and_column(tmp_path, capsys, finished, case,
                                                             edit, fragments):
    out = tmp_path / "s.csv"
    text = edit(finished)
    out.write_bytes(text.encode("latin-1") if case == "a byte that is not UTF-8" else
                    text.encode())
    before = out.read_bytes()
    assert main([*ARGS, "--csv", str(out), "--resume"]) == 2, case
    err = capsys.readouterr().err
    assert f"error: {out}" in err
    for fragment in fragments:
        assert fragment in err, (case, fragment, err)
    assert "--debug" not in err
    assert out.read_bytes() == before  # nothing written over the refused CSV


def test_a_deleted_row_is_solved_again_and_the_rest_kept(tmp_path, capsys, finished):
    out = tmp_path / "s.csv"
    kept = lines(finished)
    out.write_text("".join(kept[:2] + kept[3:]))  # the second point's row removed
    assert main([*ARGS, "--csv", str(out), "--resume"]) in (0, 1)
    assert "2 read back from the CSV" in capsys.readouterr().out
    back = read_csv(out, AXES)
    original = list(csv.DictReader(io.StringIO(finished)))
    assert [r["uav.mass"] for r in back] == [float(r["uav.mass"]) for r in original]
    assert [r["rail_length"] for r in back] == pytest.approx(
        [float(r["rail_length"]) for r in original], rel=1e-9)


cell = st.one_of(st.text(max_size=12), st.sampled_from(["", "True", "False", "nan", "-1",
                                                          "19.7", "1e999", "ok", "optimal"]),
                 st.floats().map(repr), st.integers(-10**30, 10**30).map(str))


@st.composite
def csv_edits(draw, text):
    """Cells replaced, then perhaps a line deleted or doubled, a cut, or stray bytes."""
    header = lines(text)[0].strip().split(",")
    for _ in range(draw(st.integers(0, 2))):
        text = edited(text, draw(st.integers(1, 3)), draw(st.sampled_from(header)), draw(cell))
    kind = draw(st.sampled_from(["none", "delete", "double", "cut", "bytes"]))
    rows = lines(text)
    if kind in ("delete", "double"):
        i = draw(st.integers(0, len(rows) - 1))
        rows[i:i + 1] = [] if kind == "delete" else [rows[i], rows[i]]
        text = "".join(rows)
    elif kind == "cut":
        text = text[:draw(st.integers(0, len(text)))]
    elif kind == "bytes":
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.binary(min_size=1, max_size=4)).decode("latin-1") + text[i:]
    return text


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzzed_csv_edits_never_reach_a_bare_exception(tmp_path, capsys, finished, data):
    text = data.draw(csv_edits(finished))
    out = tmp_path / "fuzzed.csv"
    out.write_bytes(text.encode("latin-1", "replace") if any(ord(c) > 127 for c in text)
                    else text.encode())
    code = main([*ARGS, "--csv", str(out), "--resume"])
    err = capsys.readouterr().err
    assert code in (0, 1, 2)
    assert "--debug" not in err and "Traceback" not in err, err
    if code == 2:
        assert str(out) in err
    else:  # accepted: the CSV now holds every point of the grid, once
        assert sorted(r["uav.mass"] for r in read_csv(out, AXES)) == [165.0, 170.0, 175.0]
