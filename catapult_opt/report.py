"""Text reports and JSON output."""

from __future__ import annotations

import math
from dataclasses import asdict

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
    lines += ["", "Requirements"] + requirement_lines(perf, problem) + warning_lines(perf)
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
        lines += ["", "Requirements, from the simulation"] + requirement_lines(perf, problem,
                                                                              tol)
        lines += warning_lines(perf)
    if result.diagnosis:
        lines += ["", "Diagnosis"] + [f"  {line}" for line in result.diagnosis]
    s = result.solver
    lines += ["", f"Solver: {s['solves']} IPOPT solves, {s['iterations']} iterations, "
                  f"{s['time']:.3f} s (NLP build {s['build_time']:.3f} s); grid "
                  f"{'/'.join(map(str, s['grid']['intervals']))} intervals x "
                  f"{s['grid']['substeps']} RK4 steps, {s['refinements']} refinement(s)"]
    return "\n".join(lines)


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
              f"worker(s); per point {sum(r['time'] for r in result.rows) / n:.3f} s, "
              f"{iterations / n:.1f} IPOPT iterations"]
    return "\n".join(lines)


def problem_yaml(problem: Problem, header: str) -> str:
    """A problem as a YAML problem file, keys left at their defaults omitted."""
    import yaml

    from .schema import walk

    defaults = {path: spec.default for path, spec in walk()}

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
    return comment + yaml.safe_dump(present(problem.document), sort_keys=False)
