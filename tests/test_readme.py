"""The README and docs/: tables generated from the schema, links and images that exist."""

import re
from pathlib import Path

import yaml

from catapult_opt.problem import resolve
from catapult_opt.schema import GENERATED, generated_part, leaf_spec

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def test_generated_tables_match_the_schema():
    for name, marker, table in GENERATED:
        text = (ROOT / name).read_text(encoding="utf-8")
        assert generated_part(text, marker) == table(), \
            f"{name}: run python -m catapult_opt.schema --readme"


def test_readme_table_shows_the_paper_examples_values():
    """The typical values are the shipped example's, read here from the file itself."""
    example = yaml.safe_load(resolve("paper_example").read_text())
    table = generated_part(README.read_text(encoding="utf-8"), "key-table")
    rows = {line.split("|")[1].strip(" `"): line.split("|")[3].strip()
            for line in table.splitlines()[2:]}
    for path in ("uav.lift_coefficient", "catapult.trolley_mass", "catapult.pulley_offset",
                 "uav.mass", "cords.count"):
        group, key = path.split(".")
        assert float(rows[path]) == example[group][key], path
        leaf_spec(path)  # a real key


def test_readme_is_short_and_its_links_and_images_exist():
    text = README.read_text(encoding="utf-8")
    assert len(text.encode("utf-8")) < 15_000
    targets = re.findall(r"\]\(([^)#]+)\)", text)
    assert {"docs/layout.png", "docs/report.png"} <= set(targets)
    for target in targets:
        assert (ROOT / target).is_file(), target
    for doc in (ROOT / "docs").glob("*.md"):
        for target in re.findall(r"\]\(([^)#:]+)\)", doc.read_text(encoding="utf-8")):
            assert (doc.parent / target).is_file(), (doc.name, target)
