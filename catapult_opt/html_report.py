"""A self-contained HTML report: a small model of sections, rendered by one Jinja2 template.

A `Report` is a title, a subtitle, headline figures and a list of `Section`
objects; a section holds blocks, each one of:

- `KeyValues`: rows of (label, value, note), the value a `Cell`;
- `Table`: columns with their units, rows of cells;
- `Figure`: a matplotlib figure, embedded as SVG (no file beside the page);
- `Note`: a sentence, ``info``, ``ok`` or ``warning``.

A `Cell` is a value with its format and unit and, where the command's JSON
holds the same number, its dotted path there: the page carries the exact
value and the path (``data-json``, ``data-value``) so that a test, or a
reader's script, can check the page against the JSON.

Each result type has one builder that turns it into a `Report`; builders
register with `builder` (those of this package are in `report_sections`),
and `report_of` finds the one for a result.  A result may also carry
``report_sections()``, returning more sections for its report.  `render`
fills `templates/report.html`: images inline, no script, no network, a
layout for narrow screens and a print style.
"""

from __future__ import annotations

import base64
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from .files import write_atomic


@dataclass(frozen=True)
class Cell:
    """One value as the page shows it.

    Attributes
    ----------
    value : object
        A number, text, bool or None (shown as "n/a").
    fmt : str
        Format of a number, e.g. ``".4f"``; ``""``: `str`.
    unit : str
        Shown after the number ("" or "-": none).
    json : str or None
        The value's dotted path in the command's JSON (``"verified.rail_length"``).
    status : str or None
        ``ok``, ``fails``, ``binds``: how the page colours it.
    """

    value: object
    fmt: str = ""
    unit: str = ""
    json: str | None = None
    status: str | None = None

    @property
    def number(self) -> bool:
        return isinstance(self.value, (int, float)) and not isinstance(self.value, bool)

    @property
    def text(self) -> str:
        v = self.value
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return "n/a"
        if isinstance(v, bool):
            return "yes" if v else "no"
        return format(v, self.fmt) if self.number and self.fmt else str(v)

    @property
    def shown_unit(self) -> str:
        return "" if self.unit in ("", "-") or self.text == "n/a" else self.unit

    @property
    def exact(self) -> str | None:
        """The value as ``repr`` (it reads back exactly), for ``data-value``."""
        return repr(float(self.value)) if self.number else None


def cell(value, fmt: str = "", unit: str = "", json: str | None = None,
         status: str | None = None) -> Cell:
    """A `Cell`; a value that is already one is returned as it is."""
    return value if isinstance(value, Cell) else Cell(value, fmt, unit, json, status)


@dataclass
class KeyValues:
    """Rows of (label, value, note)."""

    rows: list[tuple[str, Cell, str]]
    kind: str = "keyvalues"


@dataclass
class Table:
    """A table: column names, their units ("" for none), rows of cells."""

    columns: list[str]
    units: list[str]
    rows: list[list[Cell]]
    caption: str = ""
    kind: str = "table"

    def __post_init__(self):
        self.rows = [[cell(c) for c in row] for row in self.rows]


@dataclass
class Figure:
    """A figure, embedded as an SVG data URI; ``alt`` is its title and subtitle."""

    src: str
    alt: str
    caption: str = ""
    kind: str = "figure"

    @classmethod
    def of(cls, fig, caption: str = "") -> Figure:
        """From a matplotlib figure drawn in the house style (closed once embedded)."""
        from .plots import svg_text, title_of

        title, subtitle = title_of(fig)
        data = base64.b64encode(svg_text(fig).encode("utf-8")).decode("ascii")
        return cls(f"data:image/svg+xml;base64,{data}",
                   f"{title}. {subtitle}".replace("\n", "; ").strip(" ."), caption)


@dataclass
class Note:
    """A sentence in a box: ``info``, ``ok`` or ``warning``."""

    text: str
    tone: str = "info"
    kind: str = "note"


@dataclass
class Section:
    """A titled part of the report; ``lead`` is a sentence under the title."""

    title: str
    blocks: list = field(default_factory=list)
    lead: str = ""

    @property
    def anchor(self) -> str:
        return re.sub(r"[^a-z0-9]+", "-", self.title.lower()).strip("-")


@dataclass
class Report:
    """A whole report.

    Attributes
    ----------
    title, subtitle : str
        The page's heading.
    headline : list of (label, Cell)
        The key figures, shown first.
    verdict : Note or None
        The answer in one sentence (meets every requirement, infeasible, ...).
    sections : list of Section
    command : str
        The command that made it, e.g. ``catapult-opt optimise paper_min_rail``.
    """

    title: str
    subtitle: str
    headline: list[tuple[str, Cell]]
    verdict: Note | None
    sections: list[Section]
    command: str = ""


#: result type -> function(result, **context) -> Report
BUILDERS: dict[type, Callable[..., Report]] = {}


def builder(result_type: type):
    """Register the function that builds the report of ``result_type``."""
    def register(build):
        BUILDERS[result_type] = build
        return build
    return register


def report_of(result, **context) -> Report:
    """The report of a result, by the builder registered for its type (or a base's)."""
    from . import report_sections  # noqa: F401  (registers this package's builders)

    for kind in type(result).__mro__:
        if kind in BUILDERS:
            report = BUILDERS[kind](result, **context)
            extra = getattr(result, "report_sections", None)
            if callable(extra):
                report.sections += list(extra())
            return report
    raise TypeError(f"no HTML report for a {type(result).__name__}; register one with "
                    "html_report.builder")


def _package_version() -> str:
    try:
        return version("catapult-opt")
    except PackageNotFoundError:
        return "unknown"


def render(report: Report) -> str:
    """The report as one self-contained HTML page."""
    from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

    env = Environment(loader=PackageLoader("catapult_opt", "templates"),
                      autoescape=select_autoescape(["html"]), undefined=StrictUndefined,
                      trim_blocks=True, lstrip_blocks=True)
    return env.get_template("report.html").render(report=report,
                                                   version=_package_version())


def write_report(result, path: str | Path, **context) -> Path:
    """Write the HTML report of ``result`` (or of a `Report`) to ``path``, atomically."""
    report = result if isinstance(result, Report) else report_of(result, **context)
    write_atomic(path, render(report))
    return Path(path)
