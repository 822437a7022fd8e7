"""``catapult-opt compile``: an NLP compiled to C gives the optimum of the NLP built in CasADi.

The reference is the same NLP evaluated in CasADi's virtual machine (built
symbolically in this process); a coarse grid keeps the compilation to a few
seconds.
"""

import pytest

from catapult_opt import nlp_cache, optimiser
from catapult_opt.cache import compiler
from catapult_opt.cli import main
from catapult_opt.optimiser import Optimiser, structure_of
from catapult_opt.problem import from_dict, load_problem

pytestmark = pytest.mark.skipif(compiler() is None, reason="needs a C compiler")

#: compiled C and CasADi's virtual machine differ by rounding only
REL = 1e-8


@pytest.fixture
def coarse(tmp_path, monkeypatch):
    """paper_min_rail on a 4/2/2 grid, with the cache in a fresh directory."""
    monkeypatch.setenv("CATAPULT_OPT_CACHE", str(tmp_path / "cache"))
    doc = dict(load_problem("paper_min_rail").document)
    doc["optimise"] = dict(doc["optimise"], intervals={"power_stroke": 4, "inertial_run": 2,
                                                       "braking": 2}, substeps=1)
    problem = from_dict(doc)
    path = tmp_path / "coarse.yaml"
    import yaml

    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    yield problem, path
    for structure in [s for s, nlp in optimiser._NLPS.items() if nlp._library]:
        del optimiser._NLPS[structure]  # its library goes with tmp_path


def test_a_compiled_nlp_gives_the_optimum_of_the_built_one(coarse, capsys):
    problem, path = coarse
    structure = structure_of(problem)
    optimiser._NLPS.pop(structure, None)
    built = Optimiser().optimise(problem)
    assert nlp_cache.load(structure) is None  # nothing compiled yet

    assert main(["compile", str(path)]) == 0
    assert "compiled in" in capsys.readouterr().out
    optimiser._NLPS.pop(structure, None)
    loaded = Optimiser().optimise(problem)
    nlp = optimiser._NLPS[structure]
    assert nlp._library is not None and nlp.build_time < 0.1  # loaded, not built

    assert loaded.verified.ok and built.verified.ok
    assert loaded.feasible_counts == built.feasible_counts
    assert [b[:2] for b in loaded.verified.binding(1e-3)] == \
        [b[:2] for b in built.verified.binding(1e-3)]
    for name, value in built.design.items():
        assert loaded.design[name] == pytest.approx(value, rel=REL), name
    assert loaded.objective == pytest.approx(built.objective, rel=REL)
    assert main(["compile", str(path)]) == 0  # a second time: found, not compiled again
    assert "compiled already" in capsys.readouterr().out


def test_a_library_of_other_code_is_not_loaded(coarse, monkeypatch):
    problem, _ = coarse
    structure = structure_of(problem)
    nlp_cache.compile_nlp(structure)
    assert nlp_cache.load(structure) is not None
    monkeypatch.setattr(nlp_cache, "LEVEL", "-O0")  # as if the code had changed
    assert nlp_cache.load(structure) is None
    library, layout = nlp_cache.paths(structure)
    assert not library.exists()


def test_a_damaged_library_or_layout_is_not_loaded(coarse):
    """A truncated shared library would crash the process in dlopen: it is never opened."""
    problem, _ = coarse
    structure = structure_of(problem)
    library, layout = nlp_cache.paths(structure)
    nlp_cache.compile_nlp(structure)
    whole, description = library.read_bytes(), layout.read_text()
    library.write_bytes(whole[:10_000])
    assert nlp_cache.load(structure) is None
    library.write_bytes(whole)
    assert nlp_cache.load(structure) is not None
    for damaged in ('{"sha256": 5', "[1]", description.replace('"size": ', '"size": 1')):
        layout.write_text(damaged)
        assert nlp_cache.load(structure) is None, damaged


def test_without_a_compiler_compile_says_so(coarse, monkeypatch, capsys):
    _, path = coarse
    monkeypatch.setenv("CC", "no-such-cc")
    assert main(["compile", str(path)]) == 2
    err = capsys.readouterr().err
    assert "no C compiler found" in err and "Traceback" not in err


def test_an_unwritable_cache_is_named_before_the_work(coarse, monkeypatch, capsys, tmp_path):
    _, path = coarse
    blocked = tmp_path / "a-file"
    blocked.write_text("not a directory")
    monkeypatch.setenv("CATAPULT_OPT_CACHE", str(blocked / "cache"))
    assert main(["compile", str(path)]) == 2
    out, err = capsys.readouterr()
    assert "cannot be written" in err and "CATAPULT_OPT_CACHE" in err and "Traceback" not in err
    assert "compiling" not in out  # refused before the work
