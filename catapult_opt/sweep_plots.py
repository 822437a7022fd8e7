"""Figures of a sweep: a study's curve (one per series value) and the solver's effort.

Drawn in the style of `plots` and written as PNG and SVG.  Points with no
verified design are marked on a strip of their own under the data axes, so
they never read as data; along a curve whose optimum changes its cord count,
each change is marked with the new count.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from .plots import INK, MUTED, legend_below, new_figure, objective_axis, save, styled, titled
from .sweep_grid import sweepable_paths
from .sweep_table import COLUMN_LABELS, SweepResult
from .vocabulary import DESIGN_VARIABLES


def _unit(result: SweepResult, column: str) -> str:
    unit = result.unit(column)
    return "" if unit == "-" else f" ({unit})"


def quantity(result: SweepResult, column: str) -> str:
    """A column's name in words, without its unit: ``"launch mass m_UAV"``."""
    if column in DESIGN_VARIABLES:
        return DESIGN_VARIABLES[column].label
    if column == "required_release_speed":
        return (f"required release speed, "
                f"{result.problem.requirements.stall_margin:g} x v_stall")
    paths = sweepable_paths()
    if column in paths:
        doc = paths[column].doc.split(";")[0].split(" (")[0].split(", in ")[0].rstrip(".")
        return doc[0].lower() + doc[1:]
    if column == "objective" and result.objective:
        return result.problem.optimisation.objective.label
    return COLUMN_LABELS.get(column, column).split(", ")[0]


def label(result: SweepResult, column: str) -> str:
    """An axis label with its unit: ``"uav.mass: launch mass m_UAV (kg)"``."""
    if column in sweepable_paths():
        return f"{column}: {quantity(result, column)}{_unit(result, column)}"
    if column == "required_release_speed":
        return f"{quantity(result, column)}{_unit(result, column)}"
    if column == "objective" and result.objective:
        objective = result.problem.optimisation.objective
        return f"{objective.label}: {objective_axis(objective)}"
    return f"{COLUMN_LABELS.get(column, column)}{_unit(result, column)}"


def defaults(result: SweepResult) -> tuple[str, str, str | None]:
    """(x, y, series) of a study: from its ``sweep.plot`` section, else the swept paths."""
    plot = result.problem.sweep.plot if result.problem.sweep is not None else {}
    paths = [a.path for a in result.axes]
    x = plot.get("x") or paths[0]
    y = plot.get("y") or ("objective" if result.objective else "rail_length")
    series = plot.get("series") or (paths[1] if len(paths) > 1 else None)
    return x, y, series


def series_name(result: SweepResult, series: str | None, value) -> str:
    """A curve's legend entry: ``"12 cords"``, ``"catapult.elevation = 15 deg"``."""
    if series is None:
        return "verified optimum" if result.objective else "simulated"
    if series == "cords.count":
        return f"{value:g} cords"
    unit = result.unit(series)
    return f"{quantity(result, series)} = {value:g}" + ("" if unit == "-" else f" {unit}")


def count_switches(rows: list[dict], x: str, y: str) -> list[tuple[float, float, int]]:
    """Where the cord count of consecutive verified points (in x) changes along a curve.

    Returns ``(x between the two points, y there, the new count)`` for each change.
    """
    good = sorted((r[x], r[y], r.get("design.cord_count")) for r in rows
                  if r["verified"] and r[x] is not None and r[y] is not None)
    return [((x0 + x1) / 2, (y0 + y1) / 2, n1)
            for (x0, y0, n0), (x1, y1, n1) in zip(good, good[1:])
            if n0 is not None and n1 is not None and n1 != n0]


@styled
def study_plot(result: SweepResult, x: str | None = None, y: str | None = None,
               series: str | None = None, title: str | None = None):
    """``y`` against ``x``, one curve per value of ``series``; verified points only.

    Points with no verified answer (infeasible, failed) are crosses on a strip
    under the axes, one row per curve, so a gap in a curve is visibly a gap in
    the envelope.  Where the optimum's cord count changes along a curve, a
    dotted line marks the change and the new count.
    """
    dx, dy, ds = defaults(result)
    x, y, series = x or dx, y or dy, series if series is not None else ds
    for column in (x, y, series):
        if column is not None and column not in result.columns:
            raise ValueError(f"plot column {column!r} is not a column of the sweep "
                             f"(columns: {', '.join(result.columns)})")
    groups = sorted({row[series] for row in result.rows}) if series else [None]
    bad_rows = [[r for r in result.rows if (series is None or r[series] == value)
                 and not r["verified"] and r[x] is not None] for value in groups]
    strip_rows = [k for k, bad in enumerate(bad_rows) if bad]
    if strip_rows:
        fig, (ax, strip) = new_figure(2, 1, size=(8.0, 5.4 + 0.14 * len(strip_rows)),
                                      sharex=True, height_ratios=[1, 0.1 + 0.07 * len(groups)])
    else:
        fig, ax = new_figure(size=(8.0, 5.2))
        strip = None
    handles = []
    switches = result.objective is not None and series != "cords.count" \
        and "design.cord_count" in result.columns
    for k, value in enumerate(groups):
        rows = [r for r in result.rows if series is None or r[series] == value]
        good = sorted((r[x], r[y]) for r in rows if r["verified"] and r[x] is not None
                      and r[y] is not None)
        colour = f"C{k % 10}"
        if good:
            (line,) = ax.plot(*zip(*good), "o-", ms=3.5, color=colour, gid="data",
                              label=series_name(result, series, value))
            handles.append(line)
        if switches:
            for xm, _, n in count_switches(rows, x, y):
                ax.axvline(xm, color=colour, ls=(0, (1, 2)), lw=0.9, gid="count-switch")
                ax.annotate(f"{n}", (xm, 1.0), xycoords=("data", "axes fraction"),
                            textcoords="offset points", xytext=(0, -2), ha="center",
                            va="top", fontsize=7, color=colour, gid="count-switch-label")
        if strip is not None and bad_rows[k]:
            xs = [r[x] for r in bad_rows[k]]
            strip.plot(xs, [k] * len(xs), "x", ms=5, color=colour, ls="none", gid="no-design")
    if switches and any(a.get_gid() == "count-switch" for a in ax.lines):
        handles.append(Line2D([], [], color=MUTED, ls=(0, (1, 2)), lw=0.9,
                              label="cord count changes (new count on top)"))
    if strip is not None:
        strip.set_ylim(len(groups) - 0.5, -0.5)
        strip.set_yticks(range(len(groups)),
                         [series_name(result, series, v) if series else "" for v in groups],
                         fontsize=7)
        strip.grid(axis="y", visible=False)
        strip.set_ylabel("no verified\ndesign", rotation=0, ha="right", va="center",
                         fontsize=7.5)
        strip.set_xlabel(label(result, x))
        handles.append(Line2D([], [], marker="x", color=INK, ls="none",
                              label="no verified design (strip below)"))
    else:
        ax.set_xlabel(label(result, x))
    ax.set_ylabel(label(result, y))
    n, verified = len(result.rows), sum(bool(r["verified"]) for r in result.rows)
    y_name, x_name = quantity(result, y), quantity(result, x)
    titled(fig, title or f"{y_name[0].upper()}{y_name[1:]} against {x_name}",
           f"{result.problem.name} (fidelity {result.problem.fidelity}): {n} points, "
           f"{verified} with a verified {'optimum' if result.objective else 'launch'}"
           + (f", one curve per {quantity(result, series)}" if series else ""))
    legend_below(fig, handles, [h.get_label() for h in handles], ncols=3)
    return fig


def study_figure(result: SweepResult, path: str | Path, x: str | None = None,
                 y: str | None = None, series: str | None = None,
                 title: str | None = None) -> Path:
    """Write `study_plot` as PNG and SVG (same stem); return the PNG's path."""
    return save(study_plot(result, x, y, series, title), Path(path))


@styled
def solver_plot(result: SweepResult):
    """IPOPT iterations and wall time of each point, in the order solved."""
    fig, (top, bottom) = new_figure(2, 1, size=(8.0, 5.6), sharex=True)
    points = [r["point"] for r in result.rows]
    starts = {"warm": "C0", "cold": "C1", "cold after warm": "C3", "-": "C7"}
    for start, colour in starts.items():
        rows = [r for r in result.rows if r["start"] == start]
        if rows:
            top.plot([r["point"] for r in rows], [r["iterations"] for r in rows], "o",
                     ms=4, color=colour, label=f"started {start}")
    top.set_ylabel("IPOPT iterations (-)")
    top.legend(loc="upper right")
    bottom.plot(points, [r["time"] for r in result.rows], ".-", color=INK, lw=0.8)
    bottom.set_ylabel("wall time per point (s)")
    bottom.set_xlabel("point, in the serpentine order solved (-)")
    times = np.array([r["time"] for r in result.rows], float)
    titled(fig, "Solver effort per point of the sweep",
           f"{result.problem.name}: {len(points)} points, {result.settings.workers} "
           f"worker(s), median {np.median(times) if times.size else float('nan'):.3f} s "
           "per point")
    return fig


def sweep_figures(result: SweepResult, directory: str | Path) -> list[Path]:
    """The study's figure and the solver-effort figure, as PNG and SVG; the PNGs returned."""
    d = Path(directory)
    return [study_figure(result, d / "sweep.png"), save(solver_plot(result), d / "sweep_solver")]
