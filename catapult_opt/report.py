"""Text reports and JSON output."""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np

from .performance import Performance
from .problem import Problem
from .vocabulary import DESIGN_VARIABLES, REQUIREMENTS

ENERGY_ROWS = (
    ("cords", "A_C", "cords (rope pull)"),
    ("thrust", "A_T", "thrust"),
    ("kinetic", "E_KF", "kinetic at release"),
    ("kinetic_machine", "E_KM", "kinetic, cords/slider/rope"),
    ("gravity", "A_g", "gravity"),
    ("friction_rail", "A_mu1", "rail friction"),
    ("friction_lift", "A_mu2", "lift relief of friction"),
    ("friction_rope", "A_mu3", "rope-normal friction"),
    ("drag", "A_Rx", "drag"),
)


def _fmt(value: float, spec: str) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) \
        else format(value, spec)


def requirement_lines(perf: Performance, problem: Problem, tolerance: float = 0.0
                      ) -> list[str]:
    """One line per requirement: the figure, the limit, the margin, and OK/FAILS.

    A shortfall no larger than ``tolerance`` of the limit (the optimiser's
    verification tolerance) is marked as within it rather than as failing.
    """
    failing = perf.failing(tolerance)
    settings, figures = asdict(problem.requirements), perf.figures()
    lines = []
    for name, margin in perf.margins.items():
        r, limit = REQUIREMENTS[name], perf.limits[name]
        verdict = ("FAILS" if name in failing else "OK" if margin >= 0
                   else f"OK within {tolerance * 100:g} %")
        lines.append(f"  {r.condition(settings, figures, limit):<36} "
                     f"{r.reading(figures, limit):<28} margin {_fmt(margin, '+.4g')} "
                     f"{r.unit:<4} {verdict}")
    return lines


def loads_lines(loads: dict) -> list[str]:
    """The loads the structure must carry; with scenarios, the largest and where."""
    from .loads import LOAD_FIGURES

    cases = {k: v for k, v in loads.items() if v is not None}
    lines = []
    for key, (unit, label) in LOAD_FIGURES.items():
        values = {name: getattr(v, key) for name, v in cases.items()}
        where = max(values, key=lambda n: values[n] if values[n] == values[n] else -np.inf)
        text = f"  {label:<46} {_fmt(values[where], '12.1f')} {unit}"
        lines.append(text + (f"  ({where})" if len(cases) > 1 else ""))
    return lines


def cord_fit_lines(model) -> list[str]:
    """The cord curves' fit: coefficients, correlation and residuals against the data."""
    if not (model.loading.points or model.unloading.points):
        return []
    lines = [f"Cord '{model.name}' (measured on a {model.reference_length:g} m cord), "
             "F1 = a1 x1 + a2 x1^2 + a3 x1^3"]
    for branch in ("loading", "unloading"):
        c = getattr(model, branch)
        if not c.points:
            continue
        res = c.residuals
        lines.append(f"  {branch:<10} a1 {c.a1:10.4f} N/m  a2 {c.a2:10.4f} N/m^2  a3 "
                     f"{c.a3:9.4f} N/m^3  r = {c.correlation:.4f}; residuals rms "
                     f"{np.sqrt(np.mean(res**2)):.4g} N, max {np.max(np.abs(res)):.4g} N "
                     f"({len(res)} points)")
    return lines


def model_notes(problem: Problem, farthest_position: float | None = None) -> list[str]:
    """Warnings about the model as the problem uses it, one line each.

    The loader's warnings; under fidelity full, the masses left unset (zero);
    and, where the cord polynomial is evaluated at negative elongations (the
    paper's model for x < 0), how much stiffer than measured it makes the cords.
    """
    from .dynamics import Mode, corrections_of
    from .problem import FULL_MASSES

    notes = list(problem.warnings)
    on = corrections_of(problem.fidelity)
    doc = problem.document
    if "effective_mass" in on:
        unset = [path for path in FULL_MASSES
                 if not doc[path.split(".")[0]][path.split(".")[1]]]
        if "cords.mass" in unset and doc["cords"]["mass_per_cord"]:
            unset.remove("cords.mass")
        if unset:
            notes.append("fidelity full: unset, so taken as zero: " + ", ".join(unset))
    if "thrust_decay" in on and doc["uav"]["thrust_zero_speed"] is None:
        notes.append("fidelity full: uav.thrust_zero_speed unset, so the thrust is constant")
    if "mirror" not in on and farthest_position is not None and farthest_position < 0:
        k = problem.launcher.cords
        branch = Mode(True, -1, -1).branch(problem.fidelity)
        c = getattr(k.model, branch)
        e = -farthest_position / 2 * k.model.reference_length / k.free_length
        printed = c.a1 - c.a2 * e + c.a3 * e**2
        mirror = c.a1 + c.a2 * e + c.a3 * e**2
        notes.append(f"the paper's cord polynomial is evaluated beyond its data for x < 0 "
                     f"(elongation down to {farthest_position / 2:.3f} m at the farthest point "
                     f"x = {farthest_position:.3f} m; the data start at 0): there the cords "
                     f"come out {printed / mirror:.2f} times as stiff as the mirror of the "
                     f"measured {branch} curve, and the overrun and the rail short; fidelity "
                     "full (correction mirror) uses the measured curve")
    return notes


def _nlp_source(solver: dict) -> str:
    """How the NLP came: built in CasADi, or loaded compiled (`catapult-opt compile`)."""
    return "loaded compiled" if solver.get("compiled") else "build"


def _notes_block(problem: Problem, farthest_position: float | None) -> list[str]:
    import textwrap

    notes = model_notes(problem, farthest_position)
    return ["", "Warnings"] + [textwrap.fill(n, 96, initial_indent="  ",
                                             subsequent_indent="    ") for n in notes] \
        if notes else []


def simulation_report(problem: Problem, perf: Performance) -> str:
    """The short report of `catapult-opt simulate`."""
    lines = [f"{problem.name}  (fidelity: {problem.fidelity})", "", "Launch"]
    if perf.failure:
        lines.append(f"  LAUNCH FAILS: {perf.failure}")
    lines += [
        f"  release            t_F = {_fmt(perf.release_time, '.4f')} s, "
        f"v_F = {perf.release_speed:.3f} m/s at x = {_fmt(perf.release_position, '.4f')} m",
        f"  peak acceleration  {_fmt(perf.peak_acceleration_g, '.3f')} g (UAV aboard)",
        f"  farthest point     x = {perf.farthest_position:.4f} m; "
        f"rail length needed {perf.rail_length:.4f} m",
        f"  rest               t_k = {_fmt(perf.rest_time, '.4f')} s at "
        f"x = {_fmt(perf.rest_position, '.4f')} m" if perf.unrested is None else
        f"  rest               not reached: {perf.unrested}",
    ]
    if perf.energy is not None:
        e = perf.energy.to_dict()
        lines += ["", "Energy from start to release (paper eq. 43-59), J"]
        lines += [f"  {symbol:<6} {label:<26} {e[key]:>12.1f}" for key, symbol, label in
                  ENERGY_ROWS if key != "kinetic_machine" or e[key] != 0.0]
        lines += [f"  {'A_mu':<6} {'friction, total':<26} {e['friction']:>12.1f}",
                  f"  {'':<6} {'residual of the balance':<26} {e['residual']:>12.3g}"
                  f"  ({e['residual_relative']:.2e} of A_C + A_T)",
                  f"  efficiency eta = E_KF / (A_C + A_T) = {perf.energy.efficiency:.4f}"]
    if perf.loads is not None:
        lines += ["", f"Loads on the structure (to {perf.loads.until})"]
        lines += loads_lines({"nominal": perf.loads})
    lines += ["", "Requirements"] + requirement_lines(perf, problem) + warning_lines(perf)
    fit = cord_fit_lines(problem.launcher.cords.model)
    lines += ([""] + fit if fit else []) + _notes_block(problem, perf.farthest_position)
    verdict = "all requirements hold" if perf.feasible else "REQUIREMENTS NOT MET"
    if perf.warnings:
        verdict += " - but the model is outside its range: see the warnings above"
    return "\n".join(lines + ["", verdict])


def warning_lines(perf: Performance) -> list[str]:
    """The physics warnings of a launch (`validity`), as a report section."""
    if not perf.warnings:
        return []
    return ["", "Warnings: the model is outside its range"] + [f"  {w}" for w in perf.warnings]


def _ranges(counts: list[int]) -> str:
    """[1, 2, 3, 7] -> '1-3, 7'."""
    out, run = [], []
    for n in sorted(counts):
        if run and n != run[-1] + 1:
            out.append(f"{run[0]}-{run[-1]}" if len(run) > 1 else f"{run[0]}")
            run = []
        run.append(n)
    if run:
        out.append(f"{run[0]}-{run[-1]}" if len(run) > 1 else f"{run[0]}")
    return ", ".join(out)


def optimisation_report(result) -> str:
    """The report of `catapult-opt optimise`."""
    problem, o = result.problem, result.problem.optimisation
    unit, objective = o.objective.unit, o.objective.text
    lines = [f"{problem.name}  (fidelity: {problem.fidelity})", ""]
    warned = result.verified is not None and result.verified.performance.warnings
    if result.feasible:
        lines.append(f"{objective}: {result.objective:.6g} {unit}   "
                     "OPTIMUM (verified by simulation)"
                     + (" - but the model is outside its range: see the warnings below"
                        if warned else ""))
    elif result.feasible_counts:
        lines.append(f"{objective}: NO VERIFIED OPTIMUM (the simulation does not confirm "
                     "the NLP; see below)")
    else:
        lines.append(f"{objective}: INFEASIBLE, no design meets every requirement; "
                     "the best design found:")
    lines += ["", "Design"]
    for v in DESIGN_VARIABLES.values():
        value, path, spec = result.design[v.parameter], v.path, v.fmt
        u = "" if v.unit == "-" and v.integer else v.unit
        bounds = o.variables.get(path)
        where = "fixed"
        if bounds:
            at = [side for side, b in zip(("min", "max"), bounds) if abs(value - b) <= 1e-6 *
                  max(1.0, abs(b))]
            where = f"free in [{bounds[0]:g}, {bounds[1]:g}]" + (f", at its {at[0]}"
                                                                  if at else "")
        lines.append(f"  {path:<27} {format(value, spec):>10} {u:<4} {where}")
    lines.append(f"  rail length needed          {result.rail_length:>10.4f} m")
    if "cords.count" in o.variables:
        lo, hi = o.variables["cords.count"]
        feasible = result.feasible_counts
        lines += ["", "Cord counts that meet the requirements, with the objective:"]
        lines += [f"  {n:>3} cords: {v:.6g} {unit}" for n, v in sorted(feasible.items())]
        failed = result.failed_counts
        others = [n for n in range(int(lo), int(hi) + 1) if n not in feasible and n not in failed]
        if others:
            lines.append(f"  cannot meet them: {_ranges(others)} cords")
        for n, status in sorted(failed.items()):
            lines.append(f"  {n:>3} cords: the solver failed ({status})")
    check = result.verified
    if check is not None:
        tol = o.verify_tolerance
        lines += ["", f"Re-simulation (event-driven, tolerance {problem.simulation.tolerance:g};"
                      f" agreement demanded {tol:g}): "
                      f"{'OK' if check.ok else 'requirements or agreement not met'}"]
        perf = check.performance
        sol = result.solution.figures if result.solution is not None else {}
        lines.append(f"  {'figure':<24} {'NLP':>12} {'simulation':>12} {'rel. diff':>10}")
        for key, label in (("rail_length", "rail length (m)"),
                           ("release_speed", "release speed (m/s)"),
                           ("peak_acceleration_g", "peak acceleration (g)")):
            lines.append(f"  {label:<24} {sol.get(key, float('nan')):>12.6g} "
                         f"{getattr(perf, key):>12.6g} {check.agreement[key]:>10.1e}")
        if check.scenarios:
            lines += ["", "Scenarios, each re-simulated (the nominal one is the problem as "
                          "given)"] + scenario_lines(result, tol)
        else:
            lines += ["", "Requirements, from the simulation"] + requirement_lines(
                perf, problem, tol)
        lines += warning_lines(perf)
    if result.feasible:
        lines += ["", "Loads on the structure (the optimum simulated to rest"
                      + (", the largest over the scenarios)" if problem.scenarios else ")")]
        lines += loads_lines(result.loads())
    if result.diagnosis:
        lines += ["", "Diagnosis"] + [f"  {line}" for line in result.diagnosis]
    lines += _notes_block(problem, check.performance.farthest_position if check else None)
    s = result.solver
    lines += ["", f"Solver: {s['solves']} IPOPT solves, {s['iterations']} iterations, "
                  f"{s['time']:.3f} s (NLP {_nlp_source(s)} {s['build_time']:.3f} s); grid "
                  f"{'/'.join(map(str, s['grid']['intervals']))} intervals x "
                  f"{s['grid']['substeps']} RK4 steps, {s['refinements']} refinement(s)"]
    return "\n".join(lines)


def scenario_lines(result, tolerance: float) -> list[str]:
    """Per scenario its overrides, figures and margins; then what binds, and where."""
    check, problem = result.verified, result.problem
    overrides = {c.name: c.overrides for c in problem.scenarios}
    lines = [f"  {'scenario':<14} {'release m/s':>11} {'need m/s':>9} {'peak g':>7} "
             f"{'rail m':>8}  margins"]
    for name, v in check.scenarios.items():
        perf = v.performance
        margins = ", ".join(f"{REQUIREMENTS[k].label} {_fmt(m, '+.4g')} {REQUIREMENTS[k].unit}"
                            for k, m in perf.margins.items())
        verdict = "OK" if not perf.failing(tolerance) and v.ok else "FAILS"
        lines.append(f"  {name:<14} {perf.release_speed:>11.3f} "
                     f"{perf.required_release_speed:>9.3f} "
                     f"{_fmt(perf.peak_acceleration_g, '.3f'):>7} {perf.rail_length:>8.4f}  "
                     f"{margins}  {verdict}")
        if name in overrides:
            given = ", ".join(f"{k} = {x:g}" for k, x in overrides[name].items())
            lines.append(f"  {'':<14} ({given})")
    binding = check.binding(tolerance)
    if binding:
        lines.append("  binds: " + "; ".join(
            f"{REQUIREMENTS[req].label} in {case!r} (margin {margin:+.3g} "
            f"{REQUIREMENTS[req].unit})" for case, req, margin in binding))
    lines.append(f"  rail needed by the longest launch: {check.rail_length:.4f} m")
    return lines


def advice_lines(binding: list, sensitivities: list | None, objective) -> list[str]:
    """What binds and what each input is worth, for the optimisation report."""
    lines = ["", "What binds (the multiplier's estimate; the NLP re-solved with the limit "
                 "moved)"]
    lines += [f"  {b.text}" for b in binding] or ["  nothing: no requirement or bound is "
                                                  "active at the optimum"]
    if sensitivities is not None:
        lines += ["", f"Sensitivities of the optimum ({objective.label}, {objective.unit}): "
                      "envelope theorem on the NLP's Lagrangian, at the optimum's cord count",
                  f"  {'input':<34} {'value':>11} {'unit':<7} {'d objective/d input':>20} "
                  f"{'elasticity':>10}"]
        for s in sensitivities:
            lines.append(f"  {s.path:<34} {s.value:>11.5g} {s.unit:<7} {s.derivative:>+20.4e} "
                         f"{_fmt(s.elasticity, '>+10.4f')}")
            if s.switch:
                lines.append(f"  {'':<34} {s.switch}")
    return lines


def repair_lines(repairs: list) -> list[str]:
    """What to change, knob by knob: those that help first, then those that cannot."""
    lines = ["", "What to change (each knob alone, the smallest change that gives a verified "
                 "optimum; smallest relative change first)"]
    lines += [f"  {r.text}" for r in repairs if r.needed is not None] or [
        "  no single knob makes the problem feasible"]
    cannot = [r.knob for r in repairs if r.needed is None and "cannot help" in r.text]
    unknown = [r.knob for r in repairs if r.needed is None and "cannot help" not in r.text]
    if cannot:
        lines.append(f"  cannot help on its own: {', '.join(cannot)}")
    if unknown:
        lines.append(f"  not found (the solver did not converge; try by hand): "
                     f"{', '.join(unknown)}")
    return lines


def sweep_report(result) -> str:
    """The report of `catapult-opt sweep`: one line per point, then the totals."""
    paths = [a.path for a in result.axes]
    y = "objective" if result.objective else "rail_length"
    y_label = (f"{result.objective} ({result.unit('objective')})" if result.objective
               else "rail length (m)")
    lines = [f"{result.problem.name}: sweep of {' x '.join(paths)} "
             f"({len(result.rows)} points, task {result.settings.task})", ""]
    head = [f"{p} ({a.unit})" for p, a in zip(paths, result.axes)]
    widths = [max(14, len(h)) for h in head]
    lines.append("  ".join(h.rjust(w) for h, w in zip(head, widths))
                 + f"  {'status':<15} {y_label:>28} {'cords':>5} {'iter':>5} {'time s':>7}")
    for row in result.rows:
        value = row.get(y)
        cords = row.get("design.cord_count")
        lines.append("  ".join(f"{row[p]:>{w}g}" for p, w in zip(paths, widths))
                     + f"  {row['status']:<15} {_fmt(value, '28.6g'):>28} "
                     f"{'' if cords is None else cords:>5} {row['iterations']:>5} "
                     f"{row['time']:>7.3f}")
    n = len(result.rows) or 1
    counts = {s: result.count(s) for s in dict.fromkeys(r["status"] for r in result.rows)}
    iterations = sum(r["iterations"] for r in result.rows)
    warned = sum("warning: " in (r.get("message") or "") for r in result.rows)
    lines += ["", "Points: " + ", ".join(f"{k} {v}" for k, v in counts.items())
              + (f" ({result.resumed} read back from the CSV)" if result.resumed else ""),
              *[f"Warnings: {warned} point(s) outside the model's range (the message column "
                "says why)"] * bool(warned),
              f"Time: {result.wall_time:.2f} s in this run with {result.settings.workers} "
              f"worker(s)"
              + (f" of the Dask cluster at {result.settings.scheduler}"
                 if result.settings.scheduler else "")
              + f"; per point {sum(r['time'] for r in result.rows) / n:.3f} s, "
              f"{iterations / n:.1f} IPOPT iterations"]
    return "\n".join(lines)


def problem_yaml(problem: Problem, header: str, directory=None) -> str:
    """A problem as a YAML problem file, keys left at their defaults omitted.

    A cord file (``cords.curve: my_cord.csv``) is named relative to
    ``directory``, where the file is to be written (default: as given).
    """
    import os
    from pathlib import Path

    import yaml

    from .schema import walk

    defaults = {path: spec.default for path, spec in walk()}
    document = problem.document
    curve = document["cords"]["curve"]
    if directory is not None and isinstance(curve, str) and curve.lower().endswith(".csv"):
        here = Path(problem.source).parent / curve
        moved = os.path.relpath(here.resolve(), Path(directory).resolve())
        document = {**document, "cords": {**document["cords"],
                                          "curve": Path(moved).as_posix()}}

    def present(node, prefix=""):
        out = {}
        for key, value in node.items():
            path = f"{prefix}{key}"
            if value is None or (path in defaults and value == defaults[path]):
                continue
            if isinstance(value, dict) and path not in defaults:  # a section
                inner = present(value, path + ".")
                if inner:
                    out[key] = inner
            else:
                out[key] = value
        return out

    comment = "".join(f"# {line}\n" for line in header.splitlines())
    return comment + yaml.safe_dump(present(document), sort_keys=False)
