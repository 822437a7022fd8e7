"""Figures in the style of the paper's Figs. 5-9, as PNG files."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from .cords import CordModel  # noqa: E402
from .phases import PHASES  # noqa: E402
from .simulation import Trajectory  # noqa: E402

PHASE_COLOURS = dict(zip(PHASES, ("#fde0c5", "#d6eaf8", "#d5f5e3", "#eeeeee")))


def cord_figure(model: CordModel, path: Path) -> Path:
    """Fig. 5: one cord's data and the fitted loading and unloading curves."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    top = model.max_elongation
    xs = np.linspace(0, top, 200)
    for curve, label, colour in ((model.loading, "loading (upper)", "C3"),
                                 (model.unloading, "unloading (lower)", "C0")):
        if curve.points:
            px, py = np.array(curve.points).T
            ax.plot(px, py, "o", color=colour, ms=4, label=f"{label}: data")
        c = curve
        fit = f"{c.a3:.3f} x^3 {c.a2:+.3f} x^2 {c.a1:+.1f} x"
        corr = f", r = {c.correlation:.3f}" if c.correlation is not None else ""
        ax.plot(xs, curve.force(xs), "-", color=colour, label=f"{label}: {fit}{corr}")
    ax.set_xlabel(f"elongation x1 of one cord (m), free length {model.reference_length:g} m")
    ax.set_ylabel("force of one cord F1 (N)")
    ax.set_title(f"Cord '{model.name}': force-elongation curves and fit (paper Fig. 5)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _phase_bands(ax, tr: Trajectory, t_end: float) -> None:
    """Shade each phase and label the boundaries."""
    starts = [0] + [j for j in range(1, len(tr.t)) if tr.phase[j] != tr.phase[j - 1]]
    for i, j in enumerate(starts):
        t0 = tr.t[j]
        if t0 >= t_end:
            break
        t1 = tr.t[starts[i + 1]] if i + 1 < len(starts) else tr.t[-1]
        ax.axvspan(t0, min(t1, t_end), color=PHASE_COLOURS[tr.phase[j]], lw=0)
        if j:
            ax.axvline(t0, color="k", lw=0.6, ls="--")


def _panels(tr: Trajectory, keep: np.ndarray, title: str, limit_g: float | None):
    t = tr.t[keep]
    series = ((tr.x[keep], "position x (m) from position (1)"),
              (tr.v[keep], "velocity v (m/s), + toward start"),
              (tr.a[keep] / tr.gravity, "acceleration a (g)"))
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for ax, (y, label) in zip(axes, series):
        _phase_bands(ax, tr, t[-1])
        ax.plot(t, y, "k-", lw=1.2)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if limit_g is not None:
        axes[2].axhline(-limit_g, color="C3", lw=1, ls=":", label=f"limit {limit_g:g} g")
        axes[2].legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("time t (s)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in PHASE_COLOURS.values()]
    fig.legend(handles, PHASES, loc="upper center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, 0.955))
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig, axes


def _single(tr: Trajectory, y: np.ndarray, label: str, title: str, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    _phase_bands(ax, tr, tr.t[-1])
    ax.plot(tr.t, y, "k-", lw=1.2)
    for e in tr.events:
        if e["kind"] in ("release", "farthest", "rest"):
            j = int(np.nonzero(tr.t == e["t"])[0][-1])
            ax.plot(e["t"], y[j], "o", color="C3")
            ax.annotate(e["kind"], (e["t"], y[j]), textcoords="offset points",
                        xytext=(5, 5), fontsize=8)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(label)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in PHASE_COLOURS.values()]
    ax.legend(handles, PHASES, fontsize=8, loc="best")
    return _save(fig, path)


def launch_figures(tr: Trajectory, model: CordModel, directory: str | Path,
                   limit_g: float | None = None) -> list[Path]:
    """Write the paper's Figs. 5-9 for one simulation; return the files written."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    files = [cord_figure(model, d / "fig5_cord_curves.png")]
    keep = tr.aboard if tr.aboard.any() else np.ones(len(tr.t), bool)
    fig, _ = _panels(tr, keep, "Launch until release (paper Fig. 6)", limit_g)
    files.append(_save(fig, d / "fig6_until_release.png"))
    for name, y, label, title in (
            ("fig7_distance.png", tr.x, "position x (m) from position (1)",
             "Position until rest (paper Fig. 7)"),
            ("fig8_speed.png", tr.v, "velocity v (m/s), + toward start",
             "Velocity until rest (paper Fig. 8)"),
            ("fig9_acceleration.png", tr.a / tr.gravity, "acceleration a (g)",
             "Acceleration until rest (paper Fig. 9)")):
        files.append(_single(tr, y, label, title, d / name))
    return files


def count_figure(feasible_counts: dict, bounds: tuple[float, float], objective,
                 path: Path) -> Path:
    """The objective of every feasible cord count, the optimum marked."""
    fig, ax = plt.subplots(figsize=(7, 4))
    counts = sorted(feasible_counts)
    values = [feasible_counts[n] for n in counts]
    ax.plot(counts, values, "o-", color="C0", label="meets every requirement")
    if counts:
        best = min(counts, key=lambda n: objective.sense * feasible_counts[n])
        ax.plot([best], [feasible_counts[best]], "*", ms=14, color="C3", label="optimum")
    lo, hi = bounds
    infeasible = [n for n in range(int(lo), int(hi) + 1) if n not in feasible_counts]
    for n in infeasible:
        ax.axvspan(n - 0.5, n + 0.5, color="#f2d7d5", lw=0)
    if infeasible:
        ax.plot([], [], "s", color="#f2d7d5", label="cannot meet the requirements")
    ax.set_xlim(lo - 0.5, hi + 0.5)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("cord count n")
    ax.set_ylabel(f"{objective.quantity} ({objective.unit})")
    ax.set_title(f"{objective.text} for each cord count")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
