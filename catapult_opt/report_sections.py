"""What the HTML report of each result holds: one builder per result type.

- `Launch` (``catapult-opt simulate``): the launch's figures, requirements,
  energy audit and figures;
- `OptimisationResult` (``optimise``): the design, what binds, the cord
  counts, the verification, and the verified launch as above;
- `SweepResult` (``sweep``): the grid, every point, the study's figures;
- `Comparison` (``compare``): the paper's model beside the full one.

Every report ends with the problem's inputs and their units.  Sections
whose data a result does not carry yet appear when it does (`OPTIONAL`): a
result, or its verified performance, with ``binding``, ``sensitivities``,
``repairs`` or ``loads`` gets that section (the optimisation's builder also
takes them as keyword arguments), its data turned into blocks by
`data_blocks`.

Each `Cell` names its path in the command's JSON, so the page can be checked
against it (``tests/test_html_report.py`` does, in a browser too).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from .comparison import Comparison
from .html_report import Figure, KeyValues, Note, Report, Section, Table, builder, cell
from .optimiser import OptimisationResult
from .performance import Performance
from .plots import count_plot, launch_caption, launch_plots
from .problem import Problem
from .report import ENERGY_ROWS
from .schema import walk
from .schematic import layout_plot
from .simulation import Trajectory
from .sweep_table import SweepResult
from .vocabulary import DESIGN_VARIABLES, FIGURES, REQUIREMENTS

#: a requirement whose margin is within this fraction of its limit binds (is active)
BINDS = 1e-3
#: how a table shows a number of each unit
FORMATS = {"m": ".4f", "m/s": ".3f", "g": ".3f", "kg": ".2f", "N": ".1f", "deg": ".3f"}
#: where each launch figure is in a `Performance.to_dict` (the JSON of simulate)
PERFORMANCE_JSON = {"release_speed": "release.speed", "peak_acceleration_g":
                    "peak_acceleration_g", "rail_length": "rail_length"}


@dataclass
class Launch:
    """A simulated launch: what ``catapult-opt simulate`` reports."""

    problem: Problem
    trajectory: Trajectory
    performance: Performance


def _json(prefix: str, path: str) -> str:
    return f"{prefix}{path}"


# -- sections every report may hold ----------------------------------------------------
def inputs_section(problem: Problem) -> Section:
    """Every input the problem sets (given or by default), with its unit."""
    from pathlib import Path

    rows = []
    for path, spec in walk():
        node = problem.document
        for key in path.split("."):
            node = node.get(key) if isinstance(node, dict) else None
        if node is None or (isinstance(node, dict) and not node):
            continue
        value = node if isinstance(node, (int, float, str, bool)) else _compact(node)
        source = "default" if spec.default is not None and node == spec.default else "given"
        rows.append([cell(path), cell(value, "g" if isinstance(value, float) else ""),
                     cell(spec.unit), cell(source), cell(spec.doc.split(". ")[0].rstrip("."))])
    return Section("Inputs", [Table(["key", "value", "unit", "", "meaning"],
                                    ["", "", "", "", ""], rows)],
                   f"From {Path(problem.source).name}, in a problem file's units (SI, "
                   "elevation in degrees, accelerations in g); 'default': not in the file.")


def _compact(value) -> str:
    """A mapping or list in one line, YAML flow style."""
    import yaml

    return yaml.safe_dump(value, default_flow_style=True, sort_keys=False).strip()


def launch_block(perf: Performance, prefix: str = "") -> KeyValues:
    """The launch's figures: release, peak, farthest point, rail, rest."""
    j = prefix
    rows = [
        ("release time t_F", cell(perf.release_time, ".4f", "s", j + "release.time"), ""),
        ("release speed v_F", cell(perf.release_speed, ".3f", "m/s", j + "release.speed"),
         "ground speed along the launch"),
        ("release position x_F", cell(perf.release_position, ".4f", "m",
                                      j + "release.position"), "past position (1)"),
        ("peak acceleration, UAV aboard", cell(perf.peak_acceleration_g, ".3f", "g",
                                               j + "peak_acceleration_g"), ""),
        ("farthest point (3), x", cell(perf.farthest_position, ".4f", "m",
                                       j + "farthest_position"), ""),
        ("rail length needed", cell(perf.rail_length, ".4f", "m", j + "rail_length"),
         "start (0) to farthest point (3); trolley and buffers not included"),
        ("rest time t_k", cell(perf.rest_time, ".4f", "s", j + "rest.time"),
         "n/a: the simulation stopped at the farthest point" if perf.rest_time != perf.rest_time
         else ""),
        ("stall speed v_stall", cell(perf.stall_speed, ".3f", "m/s", j + "stall_speed"), ""),
    ]
    return KeyValues(rows)


def requirements_table(perf: Performance, problem: Problem, prefix: str = "",
                       tolerance: float = 0.0) -> Table:
    """Each requirement: its figure, limit, margin and whether it holds or binds."""
    settings, figures = asdict(problem.requirements), perf.figures()
    failing = perf.failing(tolerance)
    rows = []
    for name, margin in perf.margins.items():
        r, limit = REQUIREMENTS[name], perf.limits[name]
        binds = margin >= -tolerance * abs(limit) and abs(margin) <= BINDS * abs(limit)
        verdict = ("fails" if name in failing else "binds" if binds else "ok")
        words = {"fails": "FAILS", "binds": "holds, at its limit (binds)", "ok": "holds"}
        rows.append([cell(r.condition(settings, figures, limit)),
                     cell(figures[r.figure], ".4g", "", prefix + PERFORMANCE_JSON[r.figure]),
                     cell(limit, ".4g", "", prefix + "required_release_speed"
                          if name == "release_speed" else None),
                     cell(margin, "+.4g", "", prefix + f"margins.{name}"),
                     cell(r.unit), cell(words[verdict], status=verdict)])
    return Table(["requirement", "figure", "limit", "margin", "unit", "verdict"],
                 ["", "", "", "", "", ""], rows)


def energy_section(perf: Performance, prefix: str = "") -> Section | None:
    """The energy audit from the start to release, the paper's eq. (43)-(59)."""
    if perf.energy is None:
        return None
    e = perf.energy.to_dict()
    supplied = perf.energy.supplied
    rows = [[cell(symbol), cell(label), cell(e[key], ".1f", "", prefix + f"energy.{key}"),
             cell(100 * e[key] / supplied, ".2f")]
            for key, symbol, label in ENERGY_ROWS if key != "kinetic_machine" or e[key] != 0]
    rows += [[cell("A_mu"), cell("friction, total"),
              cell(e["friction"], ".1f", "", prefix + "energy.friction"),
              cell(100 * e["friction"] / supplied, ".2f")],
             [cell(""), cell("residual of the balance"),
              cell(e["residual"], ".3g", "", prefix + "energy.residual"),
              cell(100 * e["residual_relative"], ".2g")]]
    table = Table(["symbol", "term", "work or energy", "of A_C + A_T"], ["", "", "J", "%"],
                  rows)
    efficiency = KeyValues([("efficiency eta = E_KF / (A_C + A_T)",
                             cell(perf.energy.efficiency, ".4f", "", prefix + "efficiency"),
                             "eq. (59)")])
    return Section("Energy audit", [table, efficiency],
                   "Work of every force on the trolley along the simulated path, from the "
                   "start to release; losses positive. The balance closes to the residual.")


def data_blocks(data, caption: str = "") -> list:
    """Blocks for data another part of the project attaches to a result.

    A list of blocks is kept; an object with ``to_dict()`` is read through it;
    a mapping of name -> number, ``(number, unit)`` or ``{"value":, "unit":,
    "note":}`` becomes key-value rows; a list of mappings (or of objects with
    ``to_dict()``) becomes a table (pass ``{"rows": [...], "units": {...}}`` to
    give the columns' units).
    """
    if isinstance(data, (list, tuple)) and data and hasattr(data[0], "kind"):
        return list(data)
    if hasattr(data, "to_dict"):
        return data_blocks(data.to_dict(), caption)
    if isinstance(data, dict) and "rows" in data and isinstance(data["rows"], list):
        units = data.get("units", {})
        rows = [r.to_dict() if hasattr(r, "to_dict") else r for r in data["rows"]]
        columns = list(dict.fromkeys(k for row in rows for k in row))
        return [Table(columns, [units.get(c, "") for c in columns],
                      [[cell(row.get(c), ".4g" if isinstance(row.get(c), float) else "")
                        for c in columns] for row in rows], caption)]
    if isinstance(data, (list, tuple)):
        return data_blocks({"rows": list(data)}, caption)
    if isinstance(data, dict):
        rows = []
        for name, item in data.items():
            if isinstance(item, dict):
                value, unit, note = item.get("value"), item.get("unit", ""), item.get("note", "")
            elif isinstance(item, (list, tuple)):
                value, unit, note = item[0], item[1] if len(item) > 1 else "", ""
            else:
                value, unit, note = item, "", ""
            rows.append((str(name), cell(value, ".4g" if isinstance(value, float) else "",
                                         unit), note))
        return [KeyValues(rows)]
    return [Note(str(data))]


def loads_blocks(loads, prefix: str = "") -> list:
    """The structural loads with their labels and units, where `loads` describes them."""
    try:
        from .loads import LOAD_FIGURES
    except ImportError:  # loads that carry no such table are shown as they come
        return data_blocks(loads)
    if isinstance(loads, dict) and loads and all(hasattr(v, "to_dict")
                                                 for v in loads.values()):
        # an optimum's loads by scenario (JSON: loads.<scenario>.<figure>): the largest
        cases = {name: v.to_dict() for name, v in loads.items()}
        rows = []
        for key, (unit, label) in LOAD_FIGURES.items():
            name = max(cases, key=lambda n: cases[n][key] if cases[n][key] == cases[n][key]
                       else float("-inf"))
            rows.append((label, cell(cases[name][key], ".4g", unit, f"loads.{name}.{key}"),
                         name if len(cases) > 1 else ""))
        return [KeyValues(rows)]
    values = loads.to_dict() if hasattr(loads, "to_dict") else dict(loads)
    return [KeyValues([(label, cell(values[key], ".4g", unit, f"{prefix}loads.{key}"), "")
                       for key, (unit, label) in LOAD_FIGURES.items() if key in values])]


#: optional data -> (section title, lead)
OPTIONAL = {
    "binding": ("What binds, in detail", "The requirements and bounds the optimum sits on, "
                "and what relaxing each is worth."),
    "sensitivities": ("Sensitivities", "How much the optimum moves per unit of each input."),
    "repairs": ("What to change", "Each knob alone: the smallest change that gives a "
                "verified optimum."),
    "loads": ("Structural loads", "Loads on the catapult's parts over the launch."),
}


def optional_sections(*sources, prefix: str = "", **given) -> list[Section]:
    """The sections of `OPTIONAL` whose data is ``given`` or carried by a source."""
    sections = []
    for attr, (title, lead) in OPTIONAL.items():
        data = given.get(attr)
        for source in sources:
            if data is None and source is not None:
                data = getattr(source, attr, None)
                if callable(data):  # an optimum's loads are simulated when asked for
                    data = data()
        if data is not None and (not hasattr(data, "__len__") or len(data)):
            blocks = loads_blocks(data, prefix) if attr == "loads" else data_blocks(data)
            sections.append(Section(title, blocks, lead))
    return sections


def figures_section(problem: Problem, trajectory: Trajectory, perf: Performance,
                    extra: list | None = None) -> Section:
    """The layout and the launch's figures, embedded."""
    caption = launch_caption(problem, perf)
    blocks = [Figure.of(layout_plot(problem, perf, caption),
                        "The catapult drawn to this problem's lengths along the rail.")]
    blocks += list(extra or [])
    plots = launch_plots(trajectory, problem.launcher.cords.model,
                         problem.requirements.max_acceleration, caption)
    blocks += [Figure.of(fig) for fig in plots.values()]
    return Section("Figures", blocks, "Travel, speed and acceleration read along the launch "
                   "(positive in the launch direction).")


def _verdict_of(perf: Performance) -> Note:
    if perf.failure:
        return Note(f"The launch fails: {perf.failure}.", "warning")
    if perf.feasible:
        return Note("The launch meets every requirement.", "ok")
    return Note("The launch does not meet every requirement: "
                + ", ".join(REQUIREMENTS[n].label for n in perf.failing()) + ".", "warning")


# -- simulate ----------------------------------------------------------------------------
@builder(Launch)
def launch_report(launch: Launch, command: str = "") -> Report:
    """The report of ``catapult-opt simulate``."""
    problem, perf = launch.problem, launch.performance
    headline = [("release speed", cell(perf.release_speed, ".2f", "m/s", "release.speed")),
                ("peak acceleration", cell(perf.peak_acceleration_g, ".2f", "g",
                                           "peak_acceleration_g")),
                ("rail length needed", cell(perf.rail_length, ".3f", "m", "rail_length")),
                ("cords", cell(problem.launcher.cords.count))]
    sections = [Section("Launch", [launch_block(perf)], "From the event-driven simulation "
                        f"(CVODES, tolerance {problem.simulation.tolerance:g})."),
                Section("Requirements", [requirements_table(perf, problem)])]
    sections += [s for s in (energy_section(perf),) if s is not None]
    sections += optional_sections(launch, perf)
    sections += [figures_section(problem, launch.trajectory, perf), inputs_section(problem)]
    return Report(f"Launch: {problem.name}", f"fidelity {problem.fidelity}; simulated from "
                  "the safety pin to rest", headline, _verdict_of(perf), sections, command)


# -- optimise ----------------------------------------------------------------------------
def design_table(result: OptimisationResult) -> Table:
    """Each design variable: its value, unit, bounds and whether it sits at one."""
    o = result.problem.optimisation
    rows = []
    for v in DESIGN_VARIABLES.values():
        value, bounds = result.design[v.parameter], o.variables.get(v.path)
        where, status = "fixed", None
        if bounds:
            at = [side for side, b in zip(("min", "max"), bounds)
                  if abs(value - b) <= 1e-6 * max(1.0, abs(b))]
            where = f"free in [{bounds[0]:g}, {bounds[1]:g}]" + (f", at its {at[0]} (binds)"
                                                                  if at else "")
            status = "binds" if at else None
        rows.append([cell(v.path), cell(v.label), cell(value, v.fmt, "", f"design.{v.parameter}"),
                     cell("" if v.integer else v.unit), cell(where, status=status)])
    return Table(["key", "design variable", "value", "unit", ""], ["", "", "", "", ""], rows)


def binding_note(result: OptimisationResult) -> Note:
    """What holds the design where it is: the requirements at their limits, bounds reached."""
    o, perf = result.problem.optimisation, result.verified.performance
    bounds = []
    for v in DESIGN_VARIABLES.values():
        b = o.variables.get(v.path)
        value = result.design[v.parameter]
        if b:
            bounds += [f"{v.path} at its {side} {limit:g}{'' if v.integer else ' ' + v.unit}"
                       for side, limit in zip(("min", "max"), b)
                       if abs(value - limit) <= 1e-6 * max(1.0, abs(limit))]
    limits = [REQUIREMENTS[n].label for n, m in perf.margins.items()
              if abs(m) <= BINDS * abs(perf.limits[n])]
    parts = ([f"requirements at their limits: {', '.join(limits)}"] if limits else
             ["no requirement is at its limit"])
    parts.append(f"bounds reached: {'; '.join(bounds)}" if bounds else "no bound is reached")
    return Note("What binds: " + "; ".join(parts) + ".", "info")


def counts_table(result: OptimisationResult) -> Table | None:
    """Every cord count in the bounds: meets the requirements (with its objective) or not."""
    o = result.problem.optimisation
    if "cords.count" not in o.variables:
        return None
    lo, hi = (int(b) for b in o.variables["cords.count"])
    designs, failed = result.count_designs, result.failed_counts
    best = result.design["cord_count"] if result.feasible else None
    rows, blank = [], [cell(""), cell(""), cell("")]
    for first, last in _runs(list(range(lo, hi + 1)), result.feasible_counts, failed):
        n = first
        if n in result.feasible_counts:
            d = designs.get(n, {})
            rows.append([cell(n), cell("optimum" if n == best else "meets every requirement",
                                       status="ok" if n == best else None),
                         cell(result.feasible_counts[n], ".6g", "", f"feasible_counts.{n}"),
                         cell(d.get("brake_force"), ".1f"),
                         cell(d.get("release_position"), ".4f")])
        else:
            status = (f"the solver failed ({failed[n]})" if n in failed
                      else "cannot meet the requirements")
            rows.append([cell(str(n) if first == last else f"{first}-{last}"),
                         cell(status, status="fails"), *blank])
    return Table(["cords", "status", o.objective.quantity, "brake force", "release position"],
                 ["", "", o.objective.unit, "N", "m"], rows)


def _runs(counts: list[int], feasible: dict, failed: dict) -> list[tuple[int, int]]:
    """Counts as (first, last): each feasible count alone, runs of the others together."""
    def kind(n):
        return "feasible" if n in feasible else f"failed {failed[n]}" if n in failed else "no"

    runs: list[tuple[int, int]] = []
    for n in counts:
        if runs and kind(n) != "feasible" and kind(n) == kind(runs[-1][1]) \
                and n == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], n)
        else:
            runs.append((n, n))
    return runs


def verification_table(result: OptimisationResult) -> Table:
    """The NLP's figures beside the re-simulation's, and how far apart they are."""
    check, tol = result.verified, result.problem.optimisation.verify_tolerance
    nlp = result.solution.figures if result.solution is not None else {}
    rows = []
    for key, name, unit, fmt in (("rail_length", "rail length needed", "m", ".6g"),
                                 ("release_speed", "release speed", "m/s", ".6g"),
                                 ("peak_acceleration_g", "peak acceleration", "g", ".6g")):
        agreement = check.agreement[key]
        nlp_value = float(nlp[key]) if key in nlp else None
        rows.append([cell(name), cell(unit), cell(nlp_value, fmt),
                     cell(getattr(check.performance, key), fmt, "",
                          "verified." + PERFORMANCE_JSON[key]),
                     cell(agreement, ".1e", "", f"verified.agreement.{key}",
                          "ok" if agreement <= tol else "fails"),
                     cell(tol, "g")])
    return Table(["figure", "unit", "NLP", "simulation", "relative difference", "demanded"],
                 ["", "", "", "", "", ""], rows)


@builder(OptimisationResult)
def optimisation_report(result: OptimisationResult, trajectory: Trajectory | None = None,
                        command: str = "", **advice) -> Report:
    """The report of ``catapult-opt optimise``; ``trajectory``: the optimum to rest.

    ``advice``: ``binding``, ``sensitivities``, ``repairs`` where the command has
    them (see `OPTIONAL`).
    """
    problem, o = result.problem, result.problem.optimisation
    check = result.verified
    perf = check.performance if check is not None else None
    headline = [(f"{o.objective.label} (NLP)", cell(result.objective, ".6g",
                                                    o.objective.unit, "objective.value")),
                ("cords", cell(result.design["cord_count"], "", "", "design.cord_count"))]
    if perf is not None:
        headline += [
            ("rail length needed (re-simulated)", cell(perf.rail_length, ".4f", "m",
                                                       "verified.rail_length")),
            ("release speed", cell(perf.release_speed, ".2f", "m/s", "verified.release.speed")),
            ("peak acceleration", cell(perf.peak_acceleration_g, ".2f", "g",
                                       "verified.peak_acceleration_g"))]
    if result.feasible:
        verdict = Note(f"Optimum, verified by re-simulation: {o.objective.label} "
                       f"{result.objective:.6g} {o.objective.unit} with "
                       f"{result.design['cord_count']} cords.", "ok")
    elif result.feasible_counts:
        verdict = Note("No verified optimum: the simulation does not confirm the NLP "
                       "(see the verification).", "warning")
    else:
        verdict = Note("Infeasible: no design meets every requirement. "
                       + " ".join(result.diagnosis), "warning")
    sections = [Section("Design", [design_table(result),
                KeyValues([("rail length needed (NLP)",
                            cell(result.rail_length, ".4f", "m", "rail_length"), "")])])]
    if perf is not None:
        sections.append(Section("Requirements and what binds", [
            requirements_table(perf, problem, "verified.", o.verify_tolerance),
            binding_note(result)], "From the re-simulation of the design."))
        energy = energy_section(perf, "verified.")
        if energy is not None:
            sections.append(energy)
    sections += optional_sections(result, perf, prefix="verified.", **advice)
    counts = counts_table(result)
    if counts is not None:
        sections.append(Section("Cord counts", [counts], "Every count in the bounds, each "
                                "solved as an integer; the best feasible one is the optimum."))
    if check is not None:
        blocks = [verification_table(result)]
        blocks += [Note(p, "warning") for p in check.problems]
        sections.append(Section("Verification", blocks,
                                f"The design re-simulated (event-driven, tolerance "
                                f"{problem.simulation.tolerance:g}) up to the farthest point."))
        sections.append(Section("Launch", [launch_block(perf, "verified.")]))
    if result.diagnosis:
        sections.append(Section("Diagnosis", [Note(line, "warning")
                                              for line in result.diagnosis]))
    if trajectory is not None and perf is not None:
        design = result.design_problem()
        extra = []
        if counts is not None:
            extra.append(Figure.of(count_plot(result.feasible_counts,
                                              o.variables["cords.count"], o.objective,
                                              result.failed_counts,
                                              launch_caption(design, perf))))
        sections.append(figures_section(design, trajectory, perf, extra))
    sections.append(inputs_section(problem))
    s = result.solver
    sections.append(Section("Solver", [KeyValues([
        ("IPOPT solves", cell(s["solves"], "", "", "solver.solves"), ""),
        ("IPOPT iterations", cell(s["iterations"], "", "", "solver.iterations"), ""),
        ("solve time", cell(s["time"], ".3f", "s", "solver.time"), "this run"),
        ("NLP build time", cell(s["build_time"], ".3f", "s", "solver.build_time"),
         "loaded compiled (catapult-opt compile)" if s.get("compiled") else "built in CasADi"),
        ("shooting grid", cell("/".join(map(str, s["grid"]["intervals"]))
                               + f" intervals x {s['grid']['substeps']} RK4 steps"), ""),
        ("refinements", cell(s["refinements"], "", "", "solver.refinements"), "")])]))
    return Report(f"{o.objective.label[0].upper()}{o.objective.label[1:]}: {problem.name}",
                  f"fidelity {problem.fidelity}; {o.objective.text} over "
                  f"{', '.join(o.variables)}", headline, verdict, sections, command)


# -- sweep -------------------------------------------------------------------------------
@builder(SweepResult)
def sweep_report(result: SweepResult, command: str = "") -> Report:
    """The report of ``catapult-opt sweep``."""
    from .sweep_plots import solver_plot, study_plot

    paths = [a.path for a in result.axes]
    y = "objective" if result.objective else "rail_length"
    verified = sum(bool(r["verified"]) for r in result.rows)
    headline = [("points", cell(len(result.rows))),
                ("with a verified answer", cell(verified, status="ok" if verified else "fails")),
                ("time in this run", cell(result.wall_time, ".2f", "s", "wall_time"))]
    axes = Table(["key", "unit", "values", "from", "to"], ["", "", "", "", ""],
                 [[cell(a.path), cell(a.unit), cell(len(a.values)),
                   cell(float(min(a.values)), "g"), cell(float(max(a.values)), "g")]
                  for a in result.axes])
    columns = ["point", *paths, "status", y, "design.cord_count", "release_speed",
               "peak_acceleration_g", "iterations"]
    columns = [c for c in dict.fromkeys(columns) if c in result.columns]
    formats = {c: FORMATS.get(result.unit(c), ".6g") for c in columns}
    rows = [[cell(row.get(c), formats[c] if isinstance(row.get(c), float) else "", "",
                  f"rows.{i}.{c}" if isinstance(row.get(c), float) else None,
                  ("ok" if row["verified"] else "fails") if c == "status" else None)
             for c in columns] for i, row in enumerate(result.rows)]
    objective = result.problem.optimisation.objective.label if result.objective else None
    names = {"objective": objective or "objective", "design.cord_count": "cords"}
    table = Table([names.get(c, FIGURES.get(c, (None, c))[1]) for c in columns],
                  [result.unit(c) for c in columns], rows)
    statuses = ", ".join(f"{s} {result.count(s)}" for s in
                         dict.fromkeys(r["status"] for r in result.rows))
    sections = [Section("Grid", [axes], "The swept keys, in their own units; the grid is "
                        "their full factorial, solved in serpentine order."),
                Section("Points", [Note(f"Points: {statuses}."), table],
                        "Figures from the re-simulation of each point; the objective from the "
                        "verified NLP."),
                Section("Figures", [Figure.of(study_plot(result)),
                                    Figure.of(solver_plot(result))])]
    sections += optional_sections(result)
    sections.append(inputs_section(result.problem))
    ok = result.ok
    verdict = Note(f"{verified} of {len(result.rows)} points have a verified answer.",
                   "ok" if ok else "warning")
    return Report(f"Sweep: {result.problem.name}",
                  f"fidelity {result.problem.fidelity}; task {result.settings.task}; "
                  f"{' x '.join(paths)}", headline, verdict, sections, command)


# -- compare -----------------------------------------------------------------------------
@builder(Comparison)
def comparison_report(c: Comparison, command: str = "") -> Report:
    """The report of ``catapult-opt compare``."""
    p, f = c.paper.row(), c.full.row()
    figures = (("release speed", "release_speed", "m/s", ".3f"),
               ("release time", "release_time", "s", ".4f"),
               ("peak acceleration", "peak_acceleration_g", "g", ".2f"),
               ("rail length needed", "rail_length", "m", ".3f"),
               ("rest time", "rest_time", "s", ".3f"),
               ("efficiency E_KF / (A_C + A_T)", "efficiency", "-", ".4f"))
    given = Table(["figure", "unit", "paper", c.full.fidelity, "change"], ["", "", "", "", ""],
                  [[cell(name), cell(unit), cell(p[key], fmt, "", f"paper.{key}"),
                    cell(f[key], fmt, "", f"full.{key}"), cell(f[key] - p[key], "+" + fmt)]
                   for name, key, unit, fmt in figures])
    limit = c.problem.requirements.max_acceleration
    masses = Table(["model", f"under {limit:g} g", "verified", "no acceleration limit",
                    "its peak"], ["", "kg", "", "kg", "g"],
                   [[cell(label), cell(v.launch_mass.mass, ".1f", "",
                                       f"{label}.launch_mass.mass"),
                     cell(v.launch_mass.verified),
                     cell(v.free_launch_mass.mass, ".1f", "",
                          f"{label}.launch_mass_no_acceleration_limit.mass"),
                     cell(v.free_launch_mass.peak_acceleration_g, ".2f")]
                    for label, v in (("paper", c.paper), ("full", c.full))])
    sections = [Section("The launch as given", [given]),
                Section("Heaviest UAV", [masses], f"maximise uav.mass at "
                        f"{c.required_speed:.2f} m/s, verified by re-simulation, with and "
                        "without the acceleration limit.")]
    if c.alone:
        rows = []
        for name in c.alone:
            a, o = c.alone[name].row(), c.left_out[name].row()
            rows.append([cell(name)] + [
                cell(f"{a[k] - p[k]:+{fmt}} / {o[k] - f[k]:+{fmt}}")
                for k, fmt in (("release_speed", ".3f"), ("peak_acceleration_g", ".2f"),
                               ("rail_length", ".3f"), ("efficiency", ".4f"))] + [
                cell(" / ".join("none" if m.mass is None else f"{m.mass:.1f}"
                                for m in (c.alone[name].launch_mass,
                                          c.left_out[name].launch_mass)))])
        sections.append(Section("Each correction", [Table(
            ["correction", "release speed", "peak acceleration", "rail length", "efficiency",
             f"heaviest UAV under {limit:g} g"], ["", "m/s", "g", "m", "-", "kg"], rows)],
            "Alone on the paper's model / left out of the full one: change against paper / "
            "full."))
    sections += optional_sections(c) + [inputs_section(c.problem)]
    return Report(f"Paper against full model: {c.problem.name}",
                  f"fidelity {c.full.fidelity}; release speed required "
                  f"{c.required_speed:.2f} m/s",
                  [("release speed, paper", cell(p["release_speed"], ".2f", "m/s",
                                                 "paper.release_speed")),
                   ("release speed, full", cell(f["release_speed"], ".2f", "m/s",
                                                "full.release_speed"))],
                  None, sections, command)

