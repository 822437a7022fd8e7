"""The figures as a reader sees them: titles, labels, units, legends and what is drawn.

Each test reads the matplotlib objects (or the rendered pixels) and checks them
against an independent source: the paper's printed example (x0 = 2 x 0.8 x 5 m
= 8 m, release at x = -0.6737 m, 10 g limit, 20 cords), the simulation's own
events, or a count made here from the sweep's rows.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from catapult_opt.plots import (
    acceleration_plot,
    count_plot,
    launch_caption,
    launch_figures,
    speed_plot,
    title_of,
    travel_plot,
    until_release_plot,
)
from catapult_opt.schematic import layout_plot
from catapult_opt.sweep_plots import study_plot
from catapult_opt.vocabulary import OBJECTIVES

X0, X_RELEASE, LIMIT = 8.0, -0.6737, 10.0  # the paper's example, as printed


@pytest.fixture(scope="module")
def launch(paper_problem, paper_run):
    trajectory, perf = paper_run
    return paper_problem, trajectory, perf, launch_caption(paper_problem, perf)


def data_lines(ax):
    return [line for line in ax.lines if line.get_gid() == "data"]


def legend_texts(fig):
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def check_titles(fig, *words):
    title, subtitle = title_of(fig)
    assert "paper Fig" not in title and "_" not in title, title
    for word in ("paper example", *words):
        assert word in subtitle, (word, subtitle)
    return title


def test_until_release_reads_along_the_launch_with_its_limit(launch):
    problem, tr, perf, caption = launch
    fig = until_release_plot(tr, LIMIT, caption)
    check_titles(fig, "20 cords", f"release speed {perf.release_speed:.2f} m/s",
                 f"peak acceleration {perf.peak_acceleration_g:.2f} g")
    travel, speed, accel = fig.axes
    assert [ax.get_ylabel() for ax in fig.axes] == [
        "trolley travel from the start (m)", "speed along the launch (m/s)",
        "acceleration along the launch (g)"]
    assert fig.axes[-1].get_xlabel() == "time t (s)"
    t, s = data_lines(travel)[0].get_data()
    # travel from 0 at the start to x0 - x_release at release: 8.6737 m in the paper's example
    assert s[0] == 0.0 and s[-1] == pytest.approx(X0 - X_RELEASE, abs=1e-9)
    # the launch direction positive: the speed climbs from 0 and never goes negative
    _, v = data_lines(speed)[0].get_data()
    assert v.min() >= 0.0 and v.max() == pytest.approx(30.6, abs=0.3)  # paper Fig. 6
    # the limit is drawn on the acceleration panel at +10 g, in the launch direction
    limits = [line for line in accel.lines if line.get_gid() == "limit"]
    assert [line.get_ydata()[0] for line in limits] == [LIMIT]
    _, a = data_lines(accel)[0].get_data()
    assert a[0] == pytest.approx(9.0, rel=0.03)  # "about 9 g" at the start, the paper says
    # the legend lists what is drawn: the two phases before release, the limit, the peak
    assert legend_texts(fig) == ["power stroke", "inertial run",
                                 "limit 10 g while the UAV is aboard",
                                 f"peak {perf.peak_acceleration_g:.2f} g"]
    assert {p.get_gid() for ax in fig.axes for p in ax.patches} == {
        "phase:power stroke", "phase:inertial run"}


def test_acceleration_aboard_and_after_release_on_separate_panels(launch):
    problem, tr, perf, caption = launch
    fig = acceleration_plot(tr, LIMIT, caption)
    check_titles(fig, "rail length")
    aboard, after = fig.axes
    release = tr.event("release")["t"]
    ta, ya = data_lines(aboard)[0].get_data()
    tb, yb = data_lines(after)[0].get_data()
    assert ta.max() == pytest.approx(release) and tb.min() == pytest.approx(release)
    assert aboard.get_ylabel().startswith("UAV aboard")
    assert after.get_ylabel().startswith("trolley alone, after release")
    # the limit only where it applies, and the first panel's scale is the UAV's
    assert [line.get_ydata()[0] for line in aboard.lines if line.get_gid() == "limit"] \
        == [LIMIT]
    assert not any(line.get_gid() == "limit" for line in after.lines)
    assert np.abs(ya).max() < LIMIT < np.abs(yb).max()  # the braking spike of tens of g
    assert aboard.get_ylim()[1] < 2 * LIMIT
    peak = next(line for line in aboard.lines if line.get_gid() == "peak")
    assert peak.get_ydata()[0] == pytest.approx(perf.peak_acceleration_g, rel=1e-12)
    assert set(legend_texts(fig)) == {"power stroke", "inertial run", "braking", "oscillation",
                                      "limit 10 g while the UAV is aboard",
                                      f"peak {perf.peak_acceleration_g:.2f} g"}


def test_travel_and_speed_until_rest(launch):
    problem, tr, perf, caption = launch
    fig = travel_plot(tr, caption)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "trolley travel from the start (m)"
    _, s = data_lines(ax)[0].get_data()
    # the farthest travel is the rail length, within 0.5 m of the paper's Fig. 7 (9 m)
    assert s.max() == pytest.approx(perf.rail_length, rel=1e-12)
    assert s.max() == pytest.approx(9.0, abs=0.5)
    marked = {line.get_gid() for line in ax.lines if (line.get_gid() or "").startswith("event")}
    assert marked == {"event:release", "event:farthest", "event:rest"}
    texts = [t.get_text() for t in ax.texts]
    assert "(2) release" in texts and "(3) farthest point" in texts
    fig = speed_plot(tr, caption)
    _, v = data_lines(fig.axes[0])[0].get_data()
    assert v.max() == pytest.approx(30.6, abs=0.3) and fig.axes[0].get_ylabel().endswith(
        "(m/s)")


def white_pixels(fig, x_from: float, x_to: float) -> int:
    """White pixels in a row near the top of the first axes, between two data x values."""
    ax = fig.axes[0]
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    box = ax.get_window_extent()
    row = int(image.shape[0] - (box.y0 + 0.97 * box.height))  # near the top, above the data
    left, right = (ax.transData.transform((x, 0))[0] for x in (x_from, x_to))
    return int(np.all(image[row, int(left) + 2:int(right) - 2] >= 250, axis=-1).sum())


def test_phase_shading_has_no_gaps(launch):
    """Rendered: no white pixel in the shaded part of the axes (no seam between bands)."""
    problem, tr, perf, caption = launch
    assert white_pixels(travel_plot(tr, caption), tr.t[0], tr.t[-1]) == 0
    counts = count_plot({20: 9.41}, (1, 20), OBJECTIVES["minimise rail_length"])
    assert white_pixels(counts, 0.5, 19.5) == 0


def test_count_figure_has_a_human_title_and_one_band_per_run():
    objective = OBJECTIVES["minimise rail_length"]
    fig = count_plot({20: 9.40983, 18: 9.5}, (1, 20), objective, failed={17: "Maximum_Iter"},
                     subtitle="paper example, shortest rail: 20 cords")
    title, _ = title_of(fig)
    assert title == "Shortest rail against cord count"
    ax = fig.axes[0]
    assert ax.get_ylabel() == "rail length needed (m)" and ax.get_xlabel() == "cord count n"
    bands = {p.get_gid(): [] for p in ax.patches}
    for p in ax.patches:
        bands[p.get_gid()].append((round(p.get_x(), 6), round(p.get_x() + p.get_width(), 6)))
    # counts 1-16 and 19 cannot meet the requirements: two bands; 17 failed: one band
    assert sorted(bands["infeasible"]) == [(0.5, 16.5), (18.5, 19.5)]
    assert bands["failed"] == [(16.5, 17.5)]
    assert legend_texts(fig) == ["meets every requirement", "optimum: 20 cords, 9.40983 m",
                                 "cannot meet the requirements: 1-16, 19 cords",
                                 "the solver failed: 17 cords"]


def test_sweep_figure_marks_infeasible_points_apart_and_count_changes(mass_sweep):
    rows = mass_sweep.rows
    fig = study_plot(mass_sweep)
    main, strip = fig.axes
    assert title_of(fig)[0] == "Shortest rail against UAV mass m_UAV"
    assert "rail_length" not in main.get_ylabel() and main.get_ylabel().endswith("(m)")
    assert strip.get_xlabel() == "uav.mass: UAV mass m_UAV (kg)"
    # every point without a verified design is a cross on the strip, none on the data axes
    crosses = [line for line in strip.lines if line.get_gid() == "no-design"]
    bad = sorted(r["uav.mass"] for r in rows if not r["verified"])
    assert bad == [180.0]
    assert sorted(x for line in crosses for x in line.get_xdata()) == bad
    assert not any(line.get_marker() == "x" for line in main.lines)
    xs, _ = data_lines(main)[0].get_data()
    assert sorted(xs) == sorted(r["uav.mass"] for r in rows if r["verified"])
    # the count changes, counted here from the rows: one dotted line and label for each
    good = sorted((r["uav.mass"], r["design.cord_count"]) for r in rows if r["verified"])
    changes = [(a + b) / 2 for (a, n), (b, m) in zip(good, good[1:]) if n != m]
    assert changes, "the sweep should cross a change of cord count"
    lines = [line.get_xdata()[0] for line in main.lines if line.get_gid() == "count-switch"]
    assert lines == pytest.approx(changes)
    labels = [t.get_text() for t in main.texts if t.get_gid() == "count-switch-label"]
    assert labels == [str(m) for (a, n), (b, m) in zip(good, good[1:]) if n != m]


def test_launch_figures_are_written_as_png_and_svg(launch, tmp_path):
    problem, tr, perf, caption = launch
    pngs = launch_figures(tr, problem.launcher.cords.model, tmp_path, LIMIT, caption)
    assert len(pngs) == 5
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        svg = ET.parse(png.with_suffix(".svg")).getroot()
        assert svg.tag.endswith("svg")


def test_layout_figure_draws_the_parts_to_the_problems_lengths(launch):
    problem, tr, perf, caption = launch
    fig = layout_plot(problem, perf, caption)
    ax = fig.axes[0]
    gids = {a.get_gid() for a in [*ax.patches, *ax.lines]}
    assert {"rail", "trolley", "uav", "pulley-9", "pulley-7", "pulley-8", "slider", "winch",
            "rope", "cords", "x-axis", "position-1", "position-2", "position-3"} <= gids
    texts = " | ".join(t.get_text() for t in ax.texts)
    for words in ("(0) start", "(1) passes pulley (9)", "(2) release", "(3) farthest point",
                  "pulley (8)", "travelling pulley (7)", "d = 0.25 m", "+ toward the start",
                  "elastic cords: 20 x b0 = 5 m", "trolley and buffers not included"):
        assert words in texts, words
    # along the rail to scale, the launch to the right: u = -x
    trolley = next(p for p in ax.patches if p.get_gid() == "trolley")
    assert trolley.get_x() + trolley.get_width() / 2 == pytest.approx(-X0)
    marks = {line.get_gid(): line.get_xdata()[0] for line in ax.lines
             if (line.get_gid() or "").startswith("position")}
    assert marks["position-1"] == 0.0 and marks["position-2"] == pytest.approx(-X_RELEASE)
    assert marks["position-3"] + X0 == pytest.approx(perf.rail_length)
