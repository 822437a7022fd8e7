"""Figures of a sweep: a study's curve (one per series value) and the solver's effort."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .sweep_grid import sweepable_paths  # noqa: E402
from .sweep_table import COLUMN_LABELS, SweepResult  # noqa: E402


def label(result: SweepResult, column: str) -> str:
    """An axis label with its unit: ``"uav.mass: launch mass m_UAV (kg)"``."""
    unit = result.unit(column)
    unit = "" if unit == "-" else f" ({unit})"
    paths = sweepable_paths()
    if column in paths:
        doc = paths[column].doc.split(";")[0].split(" (")[0].split(", in ")[0].rstrip(".")
        return f"{column}: {doc[0].lower() + doc[1:]}{unit}"
    if column == "objective" and result.objective:
        objective = result.problem.optimisation.objective
        return f"{objective.label}, {objective.text.split(' ', 1)[1]}{unit}"
    return f"{COLUMN_LABELS.get(column, column)}{unit}"


def defaults(result: SweepResult) -> tuple[str, str, str | None]:
    """(x, y, series) of a study: from its ``sweep.plot`` section, else the swept paths."""
    plot = result.problem.sweep.plot if result.problem.sweep is not None else {}
    paths = [a.path for a in result.axes]
    x = plot.get("x") or paths[0]
    y = plot.get("y") or ("objective" if result.objective else "rail_length")
    series = plot.get("series") or (paths[1] if len(paths) > 1 else None)
    return x, y, series


def study_figure(result: SweepResult, path: str | Path, x: str | None = None,
                 y: str | None = None, series: str | None = None,
                 title: str | None = None) -> Path:
    """``y`` against ``x``, one curve per value of ``series``; verified points only.

    Points with no verified answer (infeasible, failed) are ticked along the
    bottom of the axes, so a gap in a curve is visibly a gap in the envelope.
    """
    dx, dy, ds = defaults(result)
    x, y, series = x or dx, y or dy, series if series is not None else ds
    for column in (x, y, series):
        if column is not None and column not in result.columns:
            raise ValueError(f"plot column {column!r} is not a column of the sweep "
                             f"(columns: {', '.join(result.columns)})")
    fig, ax = plt.subplots(figsize=(8, 5))
    groups = sorted({row[series] for row in result.rows}) if series else [None]
    for k, value in enumerate(groups):
        rows = [r for r in result.rows if series is None or r[series] == value]
        good = sorted((r[x], r[y]) for r in rows if r["verified"] and r[x] is not None
                      and r[y] is not None)
        colour = f"C{k % 10}"
        unit = result.unit(series) if series else ""
        name = (f"{series} = {value:g}" + ("" if unit == "-" else f" {unit}")) if series \
            else "verified"
        if series == "cords.count":
            name = f"{value:g} cords"
        if good:
            ax.plot(*zip(*good), "o-", ms=3.5, color=colour, label=name)
        bad = [r[x] for r in rows if not r["verified"] and r[x] is not None]
        if bad:
            ax.plot(bad, [0.02 + 0.025 * k] * len(bad), "x", ms=5, color=colour,
                    transform=ax.get_xaxis_transform(), clip_on=False)
    if any(not r["verified"] for r in result.rows):
        ax.plot([], [], "x", color="0.4", label="no verified design (x, in the curve's colour)")
    ax.set_xlabel(label(result, x))
    ax.set_ylabel(label(result, y))
    ax.set_title(title or f"{result.problem.name}: {label(result, y).split(' (')[0]}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return _save(fig, Path(path))


def solver_figure(result: SweepResult, path: str | Path) -> Path:
    """IPOPT iterations and wall time of each point, in the order solved."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    points = [r["point"] for r in result.rows]
    starts = {"warm": "C0", "cold": "C1", "cold after warm": "C3", "-": "C7"}
    for start, colour in starts.items():
        rows = [r for r in result.rows if r["start"] == start]
        if rows:
            top.plot([r["point"] for r in rows], [r["iterations"] for r in rows], "o",
                     ms=4, color=colour, label=f"started {start}")
    top.set_ylabel("IPOPT iterations (-)")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.plot(points, [r["time"] for r in result.rows], "k.-", lw=0.8)
    bottom.set_ylabel("wall time per point (s)")
    bottom.set_xlabel("point, in the serpentine order solved (-)")
    bottom.grid(alpha=0.3)
    fig.suptitle(f"{result.problem.name}: solver effort per point "
                 f"({result.settings.workers} worker(s))")
    fig.tight_layout()
    return _save(fig, Path(path))


def sweep_figures(result: SweepResult, directory: str | Path) -> list[Path]:
    """The study's figure and the solver-effort figure, written to ``directory``."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    return [study_figure(result, d / "sweep.png"), solver_figure(result, d / "sweep_solver.png")]


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
