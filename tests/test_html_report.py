"""The HTML report as a reader gets it: its numbers are the JSON's, it needs nothing else.

The pages of `optimise paper_min_rail` and `simulate paper_example` are opened in
headless Chromium (Debian's, installed by .ci/run; skipped off CI when absent):
every image must load, no console error appear, the page must be non-blank and
fit a phone's width, and the figures it shows must be the JSON's.
"""

import base64
import io
import json
import os
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from types import SimpleNamespace

import numpy as np
import pytest
from chromium import Browser, find

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.comparison import Comparison, LaunchMass, Variant
from catapult_opt.html_report import Report, render, report_of
from catapult_opt.report_sections import Launch, optional_sections


class Page(HTMLParser):
    """What a page holds: its numbers with their JSON paths, its images, its scripts."""

    def __init__(self, text: str):
        super().__init__()
        self.numbers, self.images, self.tags, self.links, self._open = [], [], [], [], None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if tag == "img":
            self.images.append(attrs["src"])
        self.links += [attrs[k] for k in ("href", "src") if k in attrs]
        if "data-json" in attrs:
            self._open = [attrs["data-json"], attrs.get("data-value"), ""]

    def handle_data(self, data):
        if self._open is not None:
            self._open[2] += data

    def handle_endtag(self, tag):
        if self._open is not None and tag == "span":
            self.numbers.append(tuple(self._open))
            self._open = None


def lookup(data, path: str):
    """The value at a dotted path; a key may hold dots itself (a sweep's "uav.mass")."""
    parts = path.split(".")
    while parts:
        if isinstance(data, list):
            data, parts = data[int(parts[0])], parts[1:]
            continue
        n = next(n for n in range(len(parts), 0, -1) if ".".join(parts[:n]) in data)
        data, parts = data[".".join(parts[:n])], parts[n:]
    return data


def resolution(text: str) -> float:
    """Half a unit of the last digit shown: "9.4097" -> 5e-5, "1.4e-05" -> 5e-7."""
    mantissa, _, exponent = text.lstrip("+-").partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def check_numbers(page: Page, data: dict, required: list[str]) -> None:
    """Each number on the page is the JSON's: exactly (data-value) and as shown (rounded)."""
    seen = set()
    for path, exact, text in page.numbers:
        value = lookup(data, path)
        seen.add(path)
        if exact is None:  # not a number: shown as it is
            assert text == str(value), path
            continue
        assert float(exact) == value, path
        assert abs(float(text) - value) <= resolution(text) * (1 + 1e-9), (path, text, value)
    assert set(required) <= seen, set(required) - seen


def run(tmp_path, *command):
    out, report = tmp_path / "result.json", tmp_path / "report.html"
    main([*command, "--json", str(out), "--report", str(report)])
    return json.loads(out.read_text()), report


@pytest.fixture(scope="module")
def optimised(tmp_path_factory):
    return run(tmp_path_factory.mktemp("optimise"), "optimise", "paper_min_rail")


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    return run(tmp_path_factory.mktemp("simulate"), "simulate", "paper_example")


OPTIMUM_FIGURES = ["objective.value", "design.cord_count", "design.brake_force",
                   "design.release_position", "rail_length", "verified.rail_length",
                   "verified.release.speed", "verified.peak_acceleration_g",
                   "verified.margins.acceleration", "verified.margins.release_speed",
                   "verified.energy.cords", "verified.energy.residual", "verified.efficiency",
                   "verified.agreement.rail_length", "feasible_counts.20", "solver.iterations"]
LAUNCH_FIGURES = ["release.time", "release.speed", "release.position", "peak_acceleration_g",
                  "rail_length", "rest.time", "margins.acceleration", "energy.cords",
                  "energy.drag", "efficiency"]


def test_optimise_report_shows_the_jsons_figures(optimised):
    data, report = optimised
    page = Page(report.read_text())
    check_numbers(page, data, OPTIMUM_FIGURES)
    assert data["design"]["cord_count"] == 20  # the paper's design study, as the README says


def test_simulate_report_shows_the_jsons_figures(simulated):
    data, report = simulated
    check_numbers(Page(report.read_text()), data, LAUNCH_FIGURES)


def test_report_is_one_file_that_needs_no_network(optimised):
    _, report = optimised
    page = Page(report.read_text())
    assert "script" not in page.tags
    assert not any(re.match(r"(https?:)?//", link) for link in page.links)
    # the layout, the cord counts and the five launch figures, each an embedded SVG
    assert len(page.images) == 7
    for src in page.images:
        head, _, data = src.partition(",")
        assert head == "data:image/svg+xml;base64"
        assert ET.fromstring(base64.b64decode(data)).tag.endswith("svg")


@pytest.fixture(scope="module")
def browser():
    executable = find()
    if executable is None:
        if os.environ.get("CI"):
            pytest.fail("no Chromium: .ci/run installs Debian's chromium")
        pytest.skip("no Chromium on this machine (.ci/run installs it)")
    with Browser(executable) as b:
        yield b


def is_blank(png: bytes) -> bool:
    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return pixels.std() < 10 or (pixels < 200).mean() < 0.02


@pytest.mark.parametrize("which, images, required", [
    ("optimised", 7, OPTIMUM_FIGURES), ("simulated", 6, LAUNCH_FIGURES)])
def test_report_in_headless_chromium(browser, request, tmp_path, which, images, required):
    data, report = request.getfixturevalue(which)
    browser.open(report, width=1200, height=900)
    state = browser.evaluate("""({
        images: [...document.images].map(i => [i.complete, i.naturalWidth, i.naturalHeight]),
        numbers: [...document.querySelectorAll('[data-json]')].map(
            e => [e.dataset.json, e.dataset.value ?? null, e.textContent]),
        text: document.body.innerText,
        title: document.title})""")
    assert browser.errors() == []
    assert len(state["images"]) == images
    assert all(done and w > 300 and h > 100 for done, w, h in state["images"]), state["images"]
    check_numbers(SimpleNamespace(numbers=[tuple(n) for n in state["numbers"]]), data, required)
    text = state["text"].replace("\u00a0", " ")
    if which == "optimised":
        assert state["title"] == "Shortest rail: paper example, shortest rail"
        assert f"{data['verified']['rail_length']:.4f} m" in text
        assert "Optimum, verified by re-simulation" in text
    else:
        assert f"{data['release']['speed']:.2f} m/s" in text
    png = browser.screenshot()
    (tmp_path / f"{which}.png").write_bytes(png)
    assert not is_blank(png)
    # on a phone's width the page itself does not scroll sideways (wide tables do, inside)
    browser.open(report, width=390, height=844)
    assert browser.evaluate("document.documentElement.scrollWidth <= innerWidth")
    # printed, the navigation goes
    browser.send("Emulation.setEmulatedMedia", {"media": "print"}, session=True)
    assert browser.evaluate("getComputedStyle(document.querySelector('nav')).display") == "none"
    browser.send("Emulation.setEmulatedMedia", {"media": ""}, session=True)


def test_sweep_report_shows_every_point(mass_sweep, tmp_path):
    path = catapult_opt.write_report(mass_sweep, tmp_path / "sweep.html")
    mass_sweep.write_json(tmp_path / "sweep.json")
    data = json.loads((tmp_path / "sweep.json").read_text())
    page = Page(path.read_text())
    check_numbers(page, data, [f"rows.{i}.uav.mass" for i in range(4)]
                  + [f"rows.{i}.objective" for i in range(3)])
    assert len(page.images) == 2


def test_compare_report_shows_the_comparisons_figures(paper_problem, paper_run):
    _, paper = paper_run
    full_problem = paper_problem.with_values({"fidelity": "full"})
    _, full = catapult_opt.simulate(full_problem)
    c = Comparison(full_problem, 30.0,
                   Variant("paper", "paper", paper, LaunchMass(176.4, True, 8.8),
                           LaunchMass(176.4, True, 8.8)),
                   Variant("full", "full", full, LaunchMass(None, False, 10.2, "too fast"),
                           LaunchMass(153.2, True, 19.7)))
    page = Page(render(report_of(c)))
    check_numbers(page, json.loads(json.dumps(c.to_dict())),
                  ["paper.release_speed", "full.release_speed", "full.rail_length",
                   "paper.launch_mass.mass", "full.launch_mass_no_acceleration_limit.mass"])


def test_sections_appear_when_a_result_carries_their_data(paper_problem, paper_run):
    trajectory, perf = paper_run
    launch = Launch(paper_problem, trajectory, perf)
    launch.report_sections = lambda: optional_sections(SimpleNamespace(
        binding={"rows": [{"limit": "release speed", "margin": 0.0}], "units": {"margin":
                                                                               "m/s"}}))
    # advice as objects with to_dict(), one table row each
    launch.sensitivities = [SimpleNamespace(to_dict=lambda: {"input": "uav.mass",
                                                             "elasticity": -0.31})]
    report = report_of(launch)
    assert isinstance(report, Report)
    titles = [s.title for s in report.sections]
    assert {"Structural loads", "What binds, in detail", "Sensitivities"} <= set(titles)
    text = render(report)
    # the simulation's own loads, labelled and in their units (17335.3 N at the start)
    assert "peak rope tension S" in text and "1.734e+04" in text and "release speed" in text
    assert "elasticity" in text and "-0.31" in text
    titles = [s.title for s in report_of(Launch(paper_problem, trajectory, perf)).sections]
    assert "Sensitivities" not in titles and "Structural loads" in titles
