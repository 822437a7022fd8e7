"""The catapult's layout, drawn to a problem's dimensions along the rail.

Side view, the launch running to the right: the rail, the trolley with the
UAV at its start position (0) and, dashed, where it passes pulley (9) at
position (1), releases the UAV at (2) and stops at its farthest point (3);
the rope from the trolley over pulley (9), round the travelling pulley (7)
on the slider and over pulley (8) to the blocked winch; the elastic cords
from the slider to the frame; the pulley offset d; the model's x axis
(x = 0 at position (1), + toward the start).  Lengths along the rail are to
scale; heights are not (d would be a hairline).
"""

from __future__ import annotations

from matplotlib.patches import Arc, Circle, FancyArrowPatch, Polygon, Rectangle

from .dynamics import Params, parameter_values, start_position
from .plots import INK, LIMIT, MUTED, new_figure, styled, titled

ROPE = "#7f5f2a"
CORDS = "#2e86c1"
STEEL = "#909497"
TROLLEY = "#5d6d7e"
# heights in the drawing (not to scale): pulley (9)'s centre, radii, the trolley
D_DRAWN, R9, R7, R8 = 0.95, 0.17, 0.24, 0.14
TROLLEY_W, TROLLEY_H = 0.9, 0.3


def _trolley(ax, u: float, ghost: bool, gid: str) -> None:
    style = dict(fill=False, ls="--", ec=MUTED, lw=0.9) if ghost else dict(fc=TROLLEY, ec=INK)
    ax.add_patch(Rectangle((u - TROLLEY_W / 2, 0.0), TROLLEY_W, TROLLEY_H, gid=gid, **style))


def _uav(ax, u: float) -> None:
    """A small aircraft on the trolley: fuselage, wing and tail in side view."""
    y = TROLLEY_H
    body = Polygon([(u - 0.55, y + 0.1), (u + 0.5, y + 0.08), (u + 0.6, y + 0.14),
                    (u + 0.5, y + 0.2), (u - 0.5, y + 0.2), (u - 0.62, y + 0.42),
                    (u - 0.7, y + 0.42), (u - 0.66, y + 0.12)], closed=True, fc="#d4ac0d",
                   ec=INK, lw=0.8, gid="uav")
    ax.add_patch(body)
    ax.plot([u - 0.05, u + 0.15], [y + 0.17, y + 0.17], color=INK, lw=2.2)


def _dimension(ax, a, b, text: str, offset=(0, 4), **kw) -> None:
    ax.add_patch(FancyArrowPatch(a, b, arrowstyle="<|-|>", mutation_scale=8, color=INK,
                                 lw=0.8, shrinkA=0, shrinkB=0))
    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    ax.annotate(text, mid, textcoords="offset points", xytext=offset, fontsize=7.5,
                color=INK, **kw)


@styled
def layout_plot(problem, performance=None, subtitle: str = ""):
    """The layout of ``problem``'s catapult; the farthest point (3) from ``performance``."""
    launcher = problem.launcher
    c, k = launcher.catapult, launcher.cords
    x0 = float(start_position(Params(parameter_values(launcher)), problem.fidelity))
    x_release = c.release_position
    x_far = performance.farthest_position if performance is not None else None
    stroke = x0 / 2  # the slider moves half as far as the trolley (2:1 reeving)
    # drawing coordinate u = -x: the launch runs to the right, position (1) at u = 0
    u0, u_release = -x0, -x_release
    u_far = -x_far if x_far is not None else u_release + 0.5
    u_slider = -1.2 - R7                           # the slider at the start
    u_slider_1 = u_slider - stroke                 # at position (1)
    u_anchor = u_slider_1 - 0.25 - k.free_length   # the cords' free length behind it
    y_top, y_bottom = -D_DRAWN - R9, -D_DRAWN - R9 - 2 * R7   # the rope's two strands
    y7 = (y_top + y_bottom) / 2

    fig, ax = new_figure(size=(10.0, 4.9))
    ax.set_aspect("equal")
    ax.axis("off")
    left, right = min(u_anchor, u0 - 1.0) - 0.3, u_far + 2.2
    # rail and frame
    ax.add_patch(Rectangle((u0 - 0.9, -0.14), u_far + 0.9 - (u0 - 0.9), 0.14, fc=STEEL,
                           ec=INK, lw=0.8, gid="rail"))
    ax.plot([u_anchor, u_anchor], [y_bottom - 0.35, 0.0], color=INK, lw=2.0)
    ax.plot([u_anchor, u0 - 0.9], [-0.07, -0.07], color=INK, lw=2.0)
    ax.annotate("rail", (u0 - 0.6, -0.14), textcoords="offset points", xytext=(0, -10),
                fontsize=8, color=INK)
    # trolley, UAV and the positions (0)-(3)
    _trolley(ax, u0, False, "trolley")
    _uav(ax, u0)
    marks = [(0.0, "(1) passes pulley (9)", "position-1", (-4, 16), "right"),
             (u_release, "(2) release", "position-2", (0, 30), "center")]
    if x_far is not None:
        marks.append((u_far, "(3) farthest point", "position-3", (4, 16), "left"))
    for u, name, gid, offset, ha in marks:
        ax.plot([u, u], [0.0, TROLLEY_H + 0.1 + 0.35 * (gid == "position-2")], color=MUTED,
                lw=0.9, ls="--", gid=gid)
        ax.plot(u, 0.02, "v", ms=5, color=INK)
        ax.annotate(name, (u, TROLLEY_H), textcoords="offset points", xytext=offset, ha=ha,
                    fontsize=7.5)
    ax.annotate("(0) start: trolley with the UAV", (u0, TROLLEY_H + 0.45),
                textcoords="offset points", xytext=(0, 3), ha="center", fontsize=7.5)
    # pulleys (9), (7), (8), the slider and the winch
    ax.add_patch(Circle((0.0, -D_DRAWN), R9, fc="white", ec=INK, lw=1.0, gid="pulley-9"))
    ax.add_patch(Rectangle((u_slider - 0.32, y7 - 0.38), 0.64, 0.76, fc="#eaecee", ec=INK,
                           lw=0.9, gid="slider"))
    ax.add_patch(Circle((u_slider, y7), R7, fc="white", ec=INK, lw=1.0, gid="pulley-7"))
    ax.add_patch(Rectangle((u_slider_1 - 0.32, y7 - 0.38), 0.64, 0.76, fill=False, ls="--",
                           ec=MUTED, lw=0.9))
    u8 = 0.75
    ax.add_patch(Circle((u8, y_bottom - R8), R8, fc="white", ec=INK, lw=1.0, gid="pulley-8"))
    ax.add_patch(Rectangle((u8 + 0.55, y_bottom - 0.75), 0.45, 0.4, fc="#eaecee", ec=INK,
                           lw=0.9, gid="winch"))
    # the rope: trolley -> over (9) -> round (7) -> over (8) -> winch
    hook = (u0 + TROLLEY_W / 2, 0.06)
    ax.plot([hook[0], 0.0], [hook[1], -D_DRAWN + R9], color=ROPE, lw=1.3, gid="rope")
    ax.add_patch(Arc((0.0, -D_DRAWN), 2 * R9, 2 * R9, theta1=-90, theta2=90, color=ROPE,
                     lw=1.3))
    ax.plot([0.0, u_slider], [y_top, y_top], color=ROPE, lw=1.3)
    ax.add_patch(Arc((u_slider, y7), 2 * R7, 2 * R7, theta1=90, theta2=270, color=ROPE,
                     lw=1.3))
    ax.plot([u_slider, u8], [y_bottom, y_bottom], color=ROPE, lw=1.3)
    ax.add_patch(Arc((u8, y_bottom - R8), 2 * R8, 2 * R8, theta1=0, theta2=90, color=ROPE,
                     lw=1.3))
    ax.plot([u8 + R8, u8 + R8, u8 + 0.55], [y_bottom - R8, y_bottom - 0.55, y_bottom - 0.55],
            color=ROPE, lw=1.3)
    # the cords, slider to frame
    for dy in (-0.2, -0.07, 0.07, 0.2):
        ax.plot([u_anchor, u_slider - 0.32], [y7 + dy, y7 + dy], color=CORDS, lw=1.2,
                gid="cords")
    labels = [
        ((u_anchor + 0.15, y7 - 0.2),
         f"elastic cords: {k.count} x b0 = {k.free_length:g} m, stretched "
         f"{k.stretch * 100:g} % at the start", (0, -12), "left"),
        ((u_slider, y7 - 0.38), "slider with the\ntravelling pulley (7)", (0, -20), "center"),
        ((u_slider_1, y7 - 0.38), "slider at (1)", (0, -10), "center"),
        ((0.0, -D_DRAWN + R9), "pulley (9)", (16, 2), "left"),
        ((u8 - R8, y_bottom - R8), "pulley (8)", (-4, -12), "right"),
        ((u8 + 0.78, y_bottom - 0.75), "winch\n(blocked)", (0, -20), "center"),
        (((hook[0] + 0.0) / 2, (hook[1] - D_DRAWN + R9) / 2), "rope (2:1 reeving)", (0, -12),
         "center"),
    ]
    for xy, text, offset, ha in labels:
        ax.annotate(text, xy, textcoords="offset points", xytext=offset, ha=ha, fontsize=7.5,
                    color=INK)
    # the pulley offset d, at position (1)
    _dimension(ax, (-0.35, 0.0), (-0.35, -D_DRAWN), f"d = {c.pulley_offset:g} m", (-44, -2))
    # the rail length the launch needs, and the launch direction
    y_dim = TROLLEY_H + 1.25
    if x_far is not None:
        _dimension(ax, (u0, y_dim), (u_far, y_dim),
                   f"rail length needed: {x0 - x_far:.3f} m, start (0) to farthest point (3)"
                   " (trolley and buffers not included)", (0, 4), ha="center")
        for u in (u0, u_far):
            ax.plot([u, u], [TROLLEY_H + 0.05, y_dim + 0.1], color=MUTED, lw=0.6, ls=":")
    ax.add_patch(FancyArrowPatch((u0 + 2.0, y_dim + 0.75), (u0 + 4.5, y_dim + 0.75),
                                 arrowstyle="-|>", mutation_scale=12, color=LIMIT, lw=1.4))
    ax.annotate("launch", (u0 + 4.6, y_dim + 0.75), va="center", fontsize=8.5, color=LIMIT)
    # the model's x axis: 0 at position (1), + toward the start
    y_axis = y_bottom - 1.2
    ax.add_patch(FancyArrowPatch((u_far + 0.8, y_axis), (left + 0.2, y_axis),
                                 arrowstyle="-|>", mutation_scale=10, color=INK, lw=0.9,
                                 gid="x-axis"))
    ax.annotate("x (m), + toward the start", (left + 0.2, y_axis), textcoords="offset points",
                xytext=(2, 5), fontsize=7.5)
    ticks = [(0.0, "0", -11), (u0, f"x0 = {x0:.3g}", -11), (u_release, f"{x_release:.3g}", -21)]
    if x_far is not None:
        ticks.append((u_far, f"{x_far:.3g}", -11))
    for u, text, below in ticks:  # the release's label lower: it sits between two others
        ax.plot([u, u], [y_axis - 0.06, y_axis + 0.06], color=INK, lw=0.9)
        ax.annotate(text, (u, y_axis), textcoords="offset points", xytext=(0, below),
                    ha="center", fontsize=7.5)
    ax.set_xlim(left, right)
    ax.set_ylim(y_axis - 0.6, y_dim + 1.1)
    ax.annotate(f"lengths along the rail to scale, heights not; rail elevation "
                f"{c.elevation:g} deg not drawn", (left, y_axis - 0.6), ha="left",
                va="bottom", fontsize=7, color=MUTED)
    titled(fig, "Layout of the catapult: side view along the rail", subtitle)
    return fig
