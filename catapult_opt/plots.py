"""Figures of a launch and of its cord-count search, in one style, as PNG and SVG.

Each figure is drawn by a ``*_plot`` function that returns the matplotlib
`Figure` (the HTML report embeds it; the tests read its titles, labels and
lines), and written by `save`, as PNG and SVG.

The launch figures read along the launch, so a launch's quantities are
positive: the trolley's travel from its start position (0), its speed and
its acceleration along the launch.  (The model's x runs the other way, from
position (1) toward the start; travel = x0 - x, speed = -v.)

`STYLE`, `new_figure`, `titled`, `legend_below` and `save` give every figure
of the project the same look; `sweep_plots` and `schematic` use them, and
so should a new figure.
"""

from __future__ import annotations

import functools
import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from .cords import CordModel  # noqa: E402
from .phases import PHASES  # noqa: E402
from .simulation import Trajectory  # noqa: E402

#: the look of every figure (matplotlib rcParams, applied while a figure is drawn)
STYLE = {
    "font.size": 9.0, "axes.titlesize": 9.0, "axes.labelsize": 9.0,
    "xtick.labelsize": 8.5, "ytick.labelsize": 8.5, "legend.fontsize": 8.0,
    "figure.titlesize": 11.5, "figure.titleweight": "bold",
    "axes.grid": True, "grid.alpha": 0.35, "grid.linewidth": 0.6,
    "axes.spines.top": False, "axes.spines.right": False, "axes.xmargin": 0.02,
    "lines.linewidth": 1.4, "legend.framealpha": 0.9, "legend.edgecolor": "0.8",
    "svg.fonttype": "path", "savefig.dpi": 130,
}
#: file formats `save` writes
FORMATS = ("png", "svg")
INK = "#1f1f1f"      # the data
LIMIT = "#c0392b"    # limits and the optimum
MUTED = "0.35"       # reference lines and subtitles
PHASE_COLOURS = dict(zip(PHASES, ("#fde0c5", "#d6eaf8", "#d5f5e3", "#ececec")))


def styled(draw):
    """Run a figure-drawing function under `STYLE` (text takes its size when created)."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)
    return wrapper


def new_figure(nrows: int = 1, ncols: int = 1, size=(8.0, 4.4), **subplots):
    """A figure and its axes in the house style, laid out by matplotlib's constrained layout.

    Call it from a function wrapped by `styled`.
    """
    return plt.subplots(nrows, ncols, figsize=size, layout="constrained", **subplots)


def titled(fig, title: str, subtitle: str = "") -> None:
    """A human title over the figure and, under it, the problem and its key figures.

    The subtitle is the first axes' left title, smaller and grey, so that the
    layout makes room for both.
    """
    fig.suptitle(title, x=0.01, ha="left")
    if subtitle:
        fig.axes[0].set_title(subtitle, loc="left", color=MUTED, fontsize=8.0)


def title_of(fig) -> tuple[str, str]:
    """(title, subtitle) of a figure drawn here."""
    return fig.get_suptitle(), fig.axes[0].get_title(loc="left") if fig.axes else ""


def legend_below(fig, handles, labels, ncols: int | None = None):
    """A figure legend under the axes (outside the data), for what is drawn only."""
    if not handles:
        return None
    return fig.legend(handles, labels, loc="outside lower center",
                      ncols=ncols or min(len(handles), 4))


def save(fig, path: str | Path, formats=FORMATS) -> Path:
    """Write ``fig`` as ``path`` in each format (same stem); return the PNG's path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with matplotlib.rc_context(STYLE):
        for fmt in formats:
            fig.savefig(path.with_suffix(f".{fmt}"), format=fmt)
    plt.close(fig)
    return path.with_suffix(f".{formats[0]}")


def svg_text(fig, close: bool = True) -> str:
    """The figure as SVG text (for embedding in a report)."""
    buffer = io.StringIO()
    with matplotlib.rc_context(STYLE):
        fig.savefig(buffer, format="svg")
    if close:
        plt.close(fig)
    return buffer.getvalue()


# -- a launch --------------------------------------------------------------------------
#: what the figures call the events they mark: the paper's positions (1)-(3)
EVENT_LABELS = {"position (1)": "(1) passes pulley (9)", "release": "(2) release",
                "farthest": "(3) farthest point", "rest": "rest"}
TRAVEL = "trolley travel from the start (m)"
SPEED = "speed along the launch (m/s)"
ACCELERATION = "acceleration along the launch (g)"


def launch_caption(problem, performance) -> str:
    """The subtitle of a launch's figures: the problem, its design and what it achieves."""
    u, c, k = problem.launcher.uav, problem.launcher.catapult, problem.launcher.cords
    design = (f"{problem.name} (fidelity {problem.fidelity}): {k.count} cords, brake "
              f"{c.brake_force:g} N, release at x = {c.release_position:.3f} m, UAV "
              f"{u.mass:g} kg")
    if performance is None:
        return design
    p = performance
    return (f"{design}\nrelease speed {p.release_speed:.2f} m/s, peak acceleration "
            f"{p.peak_acceleration_g:.2f} g, rail length {p.rail_length:.3f} m")


def along(tr: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Travel from the start (m), speed (m/s) and acceleration (g), all along the launch."""
    return tr.start_position - tr.x, -tr.v, -tr.a / tr.gravity


def _phase_bands(ax, t: np.ndarray, phases: list[str]) -> list[str]:
    """Shade each phase over ``t``; return the phases shaded, in order.

    Each band runs from its phase's start to the end of the axes, drawn over
    the bands before it: two bands that merely touched would leave an
    antialiasing seam (a white line) between them.
    """
    starts = [0] + [j for j in range(1, len(t)) if phases[j] != phases[j - 1]]
    for j in starts:
        ax.axvspan(t[j], t[-1], color=PHASE_COLOURS[phases[j]], lw=0, zorder=0,
                   gid=f"phase:{phases[j]}")
        if j:
            ax.axvline(t[j], color=MUTED, lw=0.6, ls="--", zorder=1)
    ax.set_xlim(t[0], t[-1])
    return list(dict.fromkeys(phases[j] for j in starts))


def _phase_handles(shown) -> list:
    return [Patch(color=PHASE_COLOURS[p], label=p) for p in PHASES if p in shown]


def _mark_events(ax, tr: Trajectory, y: np.ndarray, kinds, last: bool = True) -> None:
    """Mark the events of ``kinds`` on the curve ``y`` (the sample after the event if
    ``last``, else the one before: they differ where the acceleration jumps)."""
    for e in tr.events:
        if e["kind"] not in kinds:
            continue
        at = np.nonzero(tr.t == e["t"])[0]
        j = int(at[-1] if last else at[0])
        ax.plot(e["t"], y[j], "o", ms=4, color=LIMIT, zorder=4, clip_on=False,
                gid=f"event:{e['kind']}")
        end = e["t"] >= tr.t[-1]  # the last event: its label to the left, inside the axes
        ax.annotate(EVENT_LABELS[e["kind"]], (e["t"], y[j]), textcoords="offset points",
                    xytext=(-5 if end else 5, 4), ha="right" if end else "left",
                    fontsize=7.5, color=INK)


def _acceleration_limit(ax, limit_g: float | None, accel: np.ndarray) -> list:
    """The limit on |a| while the UAV is aboard, on the side(s) the data comes near."""
    if limit_g is None:
        return []
    line = ax.axhline(limit_g, color=LIMIT, ls=":", lw=1.3, gid="limit",
                      label=f"limit {limit_g:g} g while the UAV is aboard")
    if accel.size and accel.min() < -0.5 * limit_g:
        ax.axhline(-limit_g, color=LIMIT, ls=":", lw=1.3, gid="limit")
    return [line]


def _peak(ax, t: np.ndarray, accel: np.ndarray, peak_g: float) -> list:
    """The peak |a| aboard (refined between samples by the simulation), marked."""
    if not accel.size or not np.isfinite(peak_g):
        return []
    j = int(np.argmax(np.abs(accel)))
    value = np.sign(accel[j]) * peak_g
    (marker,) = ax.plot(t[j], value, "v" if value > 0 else "^", ms=6, color=LIMIT, zorder=4,
                        ls="none", clip_on=False, gid="peak", label=f"peak {peak_g:.2f} g")
    return [marker]


@styled
def until_release_plot(tr: Trajectory, limit_g: float | None = None, subtitle: str = ""):
    """Travel, speed and acceleration from the start to release (the paper's Fig. 6)."""
    keep = np.nonzero(tr.aboard)[0] if tr.aboard.any() else np.arange(len(tr.t))
    t, phases = tr.t[keep], [tr.phase[j] for j in keep]
    travel, speed, accel = (q[keep] for q in along(tr))
    fig, axes = new_figure(3, 1, size=(8.0, 7.6), sharex=True)
    for ax, y, label in zip(axes, (travel, speed, accel), (TRAVEL, SPEED, ACCELERATION)):
        shown = _phase_bands(ax, t, phases)
        ax.plot(t, y, color=INK, gid="data")
        ax.set_ylabel(label)
    axes[0].axhline(tr.start_position, color=MUTED, lw=0.8, ls="-.")
    axes[0].annotate("position (1): the trolley passes pulley (9)", (t[0], tr.start_position),
                     textcoords="offset points", xytext=(4, -11), fontsize=7.5, color=MUTED)
    extra = (_acceleration_limit(axes[2], limit_g, accel)
             + _peak(axes[2], t, accel, tr.peak_aboard / tr.gravity))
    axes[-1].set_xlabel("time t (s)")
    titled(fig, "Launch until release: travel, speed and acceleration of trolley and UAV",
           subtitle)
    handles = _phase_handles(shown) + extra
    legend_below(fig, handles, [h.get_label() for h in handles])
    return fig


def _until_rest(tr: Trajectory, y: np.ndarray, label: str, title: str, subtitle: str):
    fig, ax = new_figure(size=(8.0, 4.4))
    shown = _phase_bands(ax, tr.t, tr.phase)
    ax.plot(tr.t, y, color=INK, gid="data")
    _mark_events(ax, tr, y, ("release", "farthest", "rest"))
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(label)
    titled(fig, title, subtitle)
    handles = _phase_handles(shown)
    legend_below(fig, handles, [h.get_label() for h in handles])
    return fig, ax


@styled
def travel_plot(tr: Trajectory, subtitle: str = ""):
    """The trolley's travel from the start until rest (the paper's Fig. 7)."""
    travel = along(tr)[0]
    fig, ax = _until_rest(tr, travel, TRAVEL, "Trolley travel from the start until rest",
                          subtitle)
    ax.axhline(tr.start_position, color=MUTED, lw=0.8, ls="-.")
    ax.annotate("position (1), pulley (9)", (tr.t[-1], tr.start_position),
                textcoords="offset points", xytext=(-4, -11), ha="right", fontsize=7.5,
                color=MUTED)
    far = float(travel.max())
    ax.axhline(far, color=MUTED, lw=0.8, ls="-.")
    ax.annotate(f"rail length {far:.3f} m: start to farthest point (3)", (tr.t[-1], far),
                textcoords="offset points", xytext=(-4, 4), ha="right", fontsize=7.5,
                color=MUTED)
    return fig


@styled
def speed_plot(tr: Trajectory, subtitle: str = ""):
    """The trolley's speed along the launch until rest (the paper's Fig. 8)."""
    fig, ax = _until_rest(tr, along(tr)[1], SPEED, "Trolley speed along the launch until rest",
                          subtitle)
    ax.axhline(0.0, color=MUTED, lw=0.8)
    return fig


@styled
def acceleration_plot(tr: Trajectory, limit_g: float | None = None, subtitle: str = ""):
    """Acceleration along the launch (the paper's Fig. 9), on two panels.

    The first holds the UAV aboard, with the limit that applies to it; the
    second the trolley alone after release (braking and oscillation), whose
    much larger decelerations the UAV, gone, never feels.
    """
    accel = along(tr)[2]
    aboard = np.nonzero(tr.aboard)[0]
    after = np.nonzero(~tr.aboard)[0]
    panels = [p for p in (aboard, after) if p.size]
    fig, axes = new_figure(len(panels), 1, size=(8.0, 3.0 + 2.6 * len(panels)), squeeze=False)
    axes = axes[:, 0]
    labels = {0: "UAV aboard:\n" + ACCELERATION,
              1: "trolley alone, after release:\n" + ACCELERATION}
    shown, extra = [], []
    for ax, idx in zip(axes, panels):
        part = 0 if idx is aboard else 1
        t, y = tr.t[idx], accel[idx]
        shown += _phase_bands(ax, t, [tr.phase[j] for j in idx])
        ax.plot(t, y, color=INK, gid="data")
        ax.set_ylabel(labels[part])
        if part == 0:
            extra = (_acceleration_limit(ax, limit_g, y)
                     + _peak(ax, t, y, tr.peak_aboard / tr.gravity))
        else:
            ax.axhline(0.0, color=MUTED, lw=0.8)
            _mark_events(ax, tr, accel, ("farthest", "rest"))
    axes[-1].set_xlabel("time t (s)")
    titled(fig, "Acceleration: with the UAV aboard, then of the trolley alone", subtitle)
    handles = _phase_handles(shown) + extra
    legend_below(fig, handles, [h.get_label() for h in handles])
    return fig


@styled
def cord_plot(model: CordModel, subtitle: str = ""):
    """One cord's data and the fitted loading and unloading curves (the paper's Fig. 5)."""
    fig, ax = new_figure(size=(7.5, 4.6))
    xs = np.linspace(0, model.max_elongation, 200)
    for curve, label, colour in ((model.loading, "loading (upper)", "C3"),
                                 (model.unloading, "unloading (lower)", "C0")):
        if curve.points:
            px, py = np.array(curve.points).T
            ax.plot(px, py, "o", color=colour, ms=4, label=f"{label}: data")
        c = curve
        fit = f"{c.a3:.3f} x³ {c.a2:+.3f} x² {c.a1:+.1f} x"
        corr = f", r = {c.correlation:.3f}" if c.correlation is not None else ""
        ax.plot(xs, curve.force(xs), "-", color=colour, label=f"{label}: {fit}{corr}")
    ax.set_xlabel(f"elongation x1 of one cord (m), free length {model.reference_length:g} m")
    ax.set_ylabel("force of one cord F1 (N)")
    titled(fig, f"Cord force against elongation: '{model.name}', data and fitted curves",
           subtitle)
    ax.legend(loc="upper left")
    return fig


def launch_plots(tr: Trajectory, model: CordModel, limit_g: float | None = None,
                 subtitle: str = "") -> dict:
    """The figures of one launch by file stem: Figs. 5-9 of the paper, redrawn."""
    return {"fig5_cord_curves": cord_plot(model, subtitle),
            "fig6_until_release": until_release_plot(tr, limit_g, subtitle),
            "fig7_distance": travel_plot(tr, subtitle),
            "fig8_speed": speed_plot(tr, subtitle),
            "fig9_acceleration": acceleration_plot(tr, limit_g, subtitle)}


def launch_figures(tr: Trajectory, model: CordModel, directory: str | Path,
                   limit_g: float | None = None, subtitle: str = "") -> list[Path]:
    """Write the figures of one launch as PNG and SVG; return the PNG files."""
    d = Path(directory)
    return [save(fig, d / stem) for stem, fig in launch_plots(tr, model, limit_g,
                                                               subtitle).items()]


# -- the cord-count search ------------------------------------------------------------
def objective_axis(objective) -> str:
    """An objective's axis label with its unit: ``"rail length needed (m)"``."""
    from .vocabulary import BY_PARAMETER, FIGURES

    if objective.figure in FIGURES:
        name = FIGURES[objective.figure][1]
    elif objective.figure in BY_PARAMETER:
        name = BY_PARAMETER[objective.figure].label
    elif objective.figure == "efficiency":
        name = "efficiency E_KF / (A_C + A_T)"
    else:
        name = objective.quantity
    return name + ("" if objective.unit in ("-", "cords") else f" ({objective.unit})")


def _runs(values: list[int]) -> list[tuple[int, int]]:
    """Consecutive integers as (first, last) runs: [1, 2, 3, 7] -> [(1, 3), (7, 7)]."""
    runs: list[tuple[int, int]] = []
    for n in sorted(values):
        if runs and n == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], n)
        else:
            runs.append((n, n))
    return runs


@styled
def count_plot(feasible_counts: dict, bounds: tuple[float, float], objective,
               failed: dict | None = None, subtitle: str = ""):
    """The objective of every cord count that meets the requirements, the optimum marked.

    Counts that cannot meet them are shaded, one band per run of counts (so no
    seam shows inside a run); counts whose solve failed are shaded apart.
    """
    failed = failed or {}
    fig, ax = new_figure(size=(7.5, 4.4))
    counts = sorted(feasible_counts)
    handles = []
    if counts:
        (line,) = ax.plot(counts, [feasible_counts[n] for n in counts], "o-", color="C0",
                          gid="feasible", label="meets every requirement")
        best = min(counts, key=lambda n: objective.sense * feasible_counts[n])
        (star,) = ax.plot([best], [feasible_counts[best]], "*", ms=14, color=LIMIT,
                          ls="none", gid="optimum",
                          label=f"optimum: {best} cords, {feasible_counts[best]:.6g} "
                                f"{objective.unit}")
        handles += [line, star]
    lo, hi = int(bounds[0]), int(bounds[1])
    for group, colour, gid, text in (
            ([n for n in range(lo, hi + 1) if n not in feasible_counts and n not in failed],
             "#f2d7d5", "infeasible", "cannot meet the requirements"),
            (sorted(failed), "#d5d8dc", "failed", "the solver failed")):
        for first, last in _runs(group):
            ax.axvspan(first - 0.5, last + 0.5, color=colour, lw=0, zorder=0, gid=gid)
        if group:
            handles.append(Patch(color=colour, label=f"{text}: {_count_text(group)}"))
    ax.set_xlim(lo - 0.5, hi + 0.5)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("cord count n")
    ax.set_ylabel(objective_axis(objective))
    titled(fig, f"{objective.label[0].upper()}{objective.label[1:]} against cord count",
           subtitle)
    legend_below(fig, handles, [h.get_label() for h in handles], ncols=2)
    return fig


def _count_text(counts: list[int]) -> str:
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in _runs(counts)) + " cords"
