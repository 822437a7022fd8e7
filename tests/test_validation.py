"""Bad problem files: each gives exit code 2 and a message naming the key and the value."""

import copy

import pytest
import yaml

from catapult_opt.cli import main
from catapult_opt.problem import resolve

BASE = yaml.safe_load(resolve("paper_min_rail").read_text())


def mutated(path: str, value=None, delete: bool = False) -> dict:
    doc = copy.deepcopy(BASE)
    *parents, leaf = path.split(".")
    node = doc
    for key in parents:
        node = node[key]
    if delete:
        del node[leaf]
    else:
        node[leaf] = value
    return doc


def with_variable(path: str, bounds: dict) -> dict:
    """A copy whose optimise.variables entry ``path`` (itself dotted) is ``bounds``."""
    doc = copy.deepcopy(BASE)
    doc["optimise"]["variables"][path] = bounds
    return doc


# (case, document or raw text, fragments the message must contain)
CASES = [
    ("typo in a key", mutated("uav.masss", 175.0),
     ["uav.masss", "unknown key", "did you mean 'mass'"]),
    ("unknown section", mutated("catapul", {}), ["catapul", "did you mean 'catapult'"]),
    ("elevation in radians", mutated("catapult.elevation", 0.26),
     ["catapult.elevation = 0.26", "degrees", "radians"]),
    ("negative friction", mutated("catapult.friction", -0.1),
     ["catapult.friction = -0.1", "[0, 1)"]),
    ("friction of one", mutated("catapult.friction", 1.0), ["catapult.friction = 1.0"]),
    ("zero mass", mutated("uav.mass", 0.0), ["uav.mass = 0.0", "(0, 10000]", "kg"]),
    ("negative trolley mass", mutated("catapult.trolley_mass", -20.0),
     ["catapult.trolley_mass = -20.0", "kg"]),
    ("fractional cord count", mutated("cords.count", 2.5), ["cords.count = 2.5", "integer"]),
    ("zero cords", mutated("cords.count", 0), ["cords.count = 0", "[1, 1000]"]),
    ("cord count as text", mutated("cords.count", "twenty"), ["cords.count = 'twenty'"]),
    ("a boolean for a number", mutated("uav.thrust", True), ["uav.thrust = True"]),
    ("stretch beyond the cord data", mutated("cords.stretch", 1.2),
     ["cords.stretch = 1.2", "cord data", "1.1"]),
    ("stretch beyond the maker's limit", mutated("cords.stretch", 0.9),
     ["cords.stretch = 0.9", "cords.max_stretch"]),
    ("release before position (1)", mutated("catapult.release_position", 0.5),
     ["catapult.release_position = 0.5", "[-1000, 0)", "m"]),
    ("not a number", mutated("uav.reference_area", float("nan")),
     ["uav.reference_area = nan", "finite"]),
    ("infinite", mutated("catapult.brake_force", float("inf")),
     ["catapult.brake_force = inf", "finite"]),
    ("missing key", mutated("uav.mass", delete=True), ["uav.mass", "missing", "kg"]),
    ("missing section", mutated("cords", delete=True), ["cords", "missing"]),
    ("no stall speed", mutated("uav.stall_speed", delete=True),
     ["uav.stall_speed", "max_lift_coefficient"]),
    ("unknown cord", mutated("cords.curve", "paper-d31"),
     ["cords.curve = 'paper-d31'", "did you mean 'paper-d30'"]),
    ("malformed cord points", mutated("cords.curve", {"reference_length": 5.0,
                                                      "loading": {"points": [[0, 0], [1]]},
                                                      "unloading": {"points": "many"}}),
     ["cords.curve.loading.points", "cords.curve.unloading.points"]),
    ("unknown fidelity", mutated("fidelity", "papper"), ["fidelity = 'papper'",
                                                          "did you mean 'paper'"]),
    ("bounds upside down", with_variable("catapult.brake_force", {"min": 4000.0, "max": 0.0}),
     ["optimise.variables.catapult.brake_force", "min = 4000.0", "max = 0.0"]),
    ("bounds exclude the value",
     with_variable("catapult.release_position", {"min": -3.0, "max": -1.0}),
     ["optimise.variables.catapult.release_position", "exclude",
      "catapult.release_position = -0.6737"]),
    ("bound out of the key's range", with_variable("cords.count", {"min": 0, "max": 20}),
     ["optimise.variables.cords.count.min = 0", "[1, 1000]"]),
    ("unknown design variable", with_variable("cords.cont", {"min": 1, "max": 2}),
     ["optimise.variables.cords.cont", "did you mean 'cords.count'"]),
    ("objective misspelt", mutated("optimise.objective", "minimize rail_length"),
     ["optimise.objective = 'minimize rail_length'", "did you mean 'minimise rail_length'"]),
    ("objective names nothing free", mutated("optimise.objective", "maximise uav.mass"),
     ["optimise.objective = 'maximise uav.mass'", "uav.mass is not among"]),
    ("a section that is not a mapping", mutated("environment", [1.225]),
     ["environment", "expected a mapping"]),
    ("a number YAML reads as text", mutated("catapult.pulley_offset", "1e-3"),
     ["catapult.pulley_offset = '1e-3'", "YAML read 1e-3 as text", "1.0e-03"]),
    ("YAML syntax", "uav: {mass: 175\ncatapult: [\n", ["YAML syntax error", "line"]),
    ("empty file", "", ["empty"]),
    ("a list, not a mapping", "- 1\n- 2\n", ["expected a mapping"]),
]


@pytest.mark.parametrize("case, document, fragments", CASES, ids=[c[0] for c in CASES])
def test_bad_file_gives_exit_2_and_names_the_key(tmp_path, capsys, case, document, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(document if isinstance(document, str) else yaml.safe_dump(document))
    for command in ("simulate", "optimise"):
        assert main([command, str(path)]) == 2, case
        err = capsys.readouterr().err
        assert str(path) in err
        for fragment in fragments:
            assert fragment in err, (case, fragment, err)
        assert "Traceback" not in err and "--debug" not in err


def test_several_errors_are_reported_together(tmp_path, capsys):
    doc = mutated("uav.mass", -1.0)
    doc["catapult"]["friction"] = 2.0
    doc["cords"]["count"] = 0
    path = tmp_path / "three.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["simulate", str(path)]) == 2
    err = capsys.readouterr().err
    for key in ("uav.mass = -1.0", "catapult.friction = 2.0", "cords.count = 0"):
        assert key in err


def test_debug_shows_the_traceback(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(mutated("uav.mass", -1.0)))
    with pytest.raises(Exception, match="uav.mass"):
        main(["--debug", "simulate", str(path)])
