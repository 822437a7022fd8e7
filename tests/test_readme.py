"""The README's problem-file reference is the schema's."""

from pathlib import Path

from catapult_opt.schema import reference_table

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_reference_table_matches_schema():
    text = README.read_text(encoding="utf-8")
    start, end = "<!-- schema-table -->\n", "\n<!-- /schema-table -->"
    table = text[text.index(start) + len(start):text.index(end)]
    assert table == reference_table(), "run: python -m catapult_opt.schema --readme"
