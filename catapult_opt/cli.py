"""The ``catapult-opt`` command line.

Exit codes: 0 success, 1 a valid problem that fails (infeasible, launch
fails, solver failure), 2 bad input.  No traceback unless ``--debug``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .errors import OutputError, ProblemError, UsageError
from .files import not_a_file
from .limits import MAX_WORKERS
from .problem import load_problem, resolve


def _check_output(out: str | None, problem_path: Path) -> None:
    """Refuse, before any work, an output that would overwrite the problem or cannot be written."""
    if not out:
        return
    target = Path(out)
    if target.resolve() == problem_path.resolve():
        raise UsageError(f"output {out} is the problem file itself; choose another path")
    reason = not_a_file(target)
    if reason:
        raise UsageError(f"output {out} {reason}")
    parent = target.resolve().parent
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent, os.W_OK):
        raise UsageError(f"output {out}: directory {parent} is not writable")


def _check_plots(directory: str | None) -> None:
    """Refuse, before any work, a figures directory that cannot be one."""
    if not directory:
        return
    target = Path(directory)
    if target.exists() and not target.is_dir():
        raise UsageError(f"--plots {directory} is a file; expected a directory for the figures")
    parent = target.resolve()
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent, os.W_OK):
        raise UsageError(f"--plots {directory}: directory {parent} is not writable")


def _problem(args, *outputs: str | None):
    """The command's problem file and the problem in it, once its outputs are checked."""
    path = resolve(args.problem)
    for option in ("json", "csv", "design", "plots"):
        if getattr(args, option, None) is not None and not getattr(args, option).strip():
            kind = "directory" if option == "plots" else "file"
            raise UsageError(f"--{option} {getattr(args, option)!r}: expected a {kind} name")
    given = [out for out in outputs if out]
    if len({Path(out).resolve() for out in given}) < len(given):
        raise UsageError(f"outputs {', '.join(given)}: two outputs name the same file")
    for out in given:
        _check_output(out, path)
    _check_plots(getattr(args, "plots", None))
    return path, load_problem(path)


def _strict_inputs(args, problem) -> None:
    """Under --strict, refuse before any work the inputs that leave the model's range."""
    if not getattr(args, "strict", False):
        return
    from .dynamics import parameter_values
    from .validity import input_warnings

    found = input_warnings(problem.fidelity, parameter_values(problem.launcher))
    if found:
        raise ProblemError(problem.source, [f"--strict: {w}" for w in found])


def _strict_result(args, warnings, code: int) -> int:
    """The exit code: 2 under --strict when the result has physics warnings."""
    if getattr(args, "strict", False) and warnings:
        print(f"error: --strict: the model is outside its range ({len(warnings)} warning(s) "
              "above)", file=sys.stderr)
        return 2
    return code


def _write_json(path: str | None, data: dict) -> None:
    from .files import write_json

    if path:
        write_json(path, data)
        print(f"\nwrote {path}")


def cmd_simulate(args) -> int:
    from .performance import simulate
    from .plots import launch_figures
    from .report import simulation_report

    _, problem = _problem(args, args.json)
    _strict_inputs(args, problem)
    trajectory, perf = simulate(problem)
    print(simulation_report(problem, perf))
    _write_json(args.json, {"problem": problem.name, "fidelity": problem.fidelity,
                            **perf.to_dict()})
    if args.plots:
        files = launch_figures(trajectory, problem.launcher.cords.model, args.plots,
                               problem.requirements.max_acceleration)
        print(f"wrote {len(files)} figures to {args.plots}")
    return _strict_result(args, perf.warnings, 0 if perf.feasible else 1)


def cmd_optimise(args) -> int:
    from .files import write_atomic
    from .optimiser import optimise
    from .performance import simulator_for
    from .plots import count_figure, launch_figures
    from .report import optimisation_report, problem_yaml

    path, problem = _problem(args, args.json, args.design)
    if problem.optimisation is None:
        raise ProblemError(str(path), ["optimise: missing section; add optimise.objective "
                                       "and optimise.variables (see the README)"])
    _strict_inputs(args, problem)
    result = optimise(problem)
    print(optimisation_report(result))
    _write_json(args.json, result.to_dict())
    if args.design and result.feasible:
        write_atomic(args.design, problem_yaml(
            result.design_problem(),
            f"{problem.name}: the verified optimum of '{problem.optimisation.objective.text}'\n"
            f"from {path.name}; re-check it with: catapult-opt simulate {args.design}"))
        print(f"wrote {args.design}")
    if args.plots and result.solution is not None:
        o = problem.optimisation
        # the verification stops at the farthest point; the figures go on to rest
        trajectory = simulator_for(problem).run(result.solution.figures["parameters"])
        files = launch_figures(trajectory, problem.launcher.cords.model,
                               args.plots, problem.requirements.max_acceleration)
        if "cords.count" in o.variables:
            files.append(count_figure(result.feasible_counts, o.variables["cords.count"],
                                      o.objective, Path(args.plots) / "cord_counts.png"))
        print(f"wrote {len(files)} figures to {args.plots}")
    return _strict_result(args, result.warnings, 0 if result.feasible else 1)


def cmd_compare(args) -> int:
    from .comparison import compare, comparison_report

    _, problem = _problem(args, args.json)
    result = compare(problem, breakdown=not args.no_breakdown)
    print(comparison_report(result))
    _write_json(args.json, result.to_dict())
    return 0


def cmd_sweep(args) -> int:
    from .errors import GridError, SweepError
    from .report import sweep_report
    from .sweep_grid import parse_vary
    from .sweep_plots import sweep_figures
    from .sweeps import sweep

    if args.resume and not args.csv:
        raise UsageError("--resume needs --csv OUT, the CSV of the sweep to continue")
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise UsageError(f"--workers {args.workers}: expected an integer in [1, {MAX_WORKERS}]")
    try:
        axes = [parse_vary(text) for text in args.vary] if args.vary else None
    except GridError as err:
        raise UsageError(f"--vary {err}") from None
    if axes and len({a.path for a in axes}) < len(axes):
        raise UsageError("--vary: the same key is given twice")
    _, problem = _problem(args, args.csv, args.json)
    _strict_inputs(args, problem)
    finished = []
    try:
        result = sweep(problem, axes, args.task, args.workers, csv_path=args.csv,
                       resume=args.resume, on_row=lambda row, done, total: finished.append(
                           done))
    except (GridError, SweepError) as err:
        raise UsageError(str(err)) from None
    except KeyboardInterrupt:
        if args.csv and finished:
            print(f"\n{finished[-1]} finished points are in {args.csv}; continue with "
                  "--resume", file=sys.stderr)
        raise
    print(sweep_report(result))
    if args.csv:
        print(f"\nwrote {args.csv}")
    if args.json:
        result.write_json(args.json)
        print(f"wrote {args.json}")
    if args.plots:
        files = sweep_figures(result, args.plots)
        print(f"wrote {len(files)} figures to {args.plots}")
    warned = [row for row in result.rows if "warning: " in (row.get("message") or "")]
    return _strict_result(args, warned, 0 if result.ok else 1)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="catapult-opt",
        description="Design optimiser for reeved UAV bungee catapults.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="simulate one launch from release of the pin to rest")
    sim.add_argument("problem", help="problem file, or the name of a shipped problem")
    sim.add_argument("--json", metavar="OUT", help="write the figures as JSON")
    sim.add_argument("--plots", metavar="DIR", help="write the paper's Figs. 5-9 as PNG")
    sim.add_argument("--strict", action="store_true", help="physics warnings (the model "
                     "outside its range) are errors, exit code 2")
    sim.set_defaults(run=cmd_simulate)
    opt = sub.add_parser("optimise", help="optimise the design (the problem's optimise section)")
    opt.add_argument("problem", help="problem file, or the name of a shipped problem")
    opt.add_argument("--json", metavar="OUT", help="write the result as JSON")
    opt.add_argument("--plots", metavar="DIR", help="write figures of the verified optimum")
    opt.add_argument("--design", metavar="OUT", help="write the optimum as a problem file, "
                     "to re-check with simulate")
    opt.add_argument("--strict", action="store_true", help="physics warnings (the model "
                     "outside its range) are errors, exit code 2")
    opt.set_defaults(run=cmd_optimise)
    cmp = sub.add_parser("compare", help="the paper's model beside the full one, with what "
                         "each correction contributes")
    cmp.add_argument("problem", help="problem file of fidelity full (e.g. paper_vs_full)")
    cmp.add_argument("--json", metavar="OUT", help="write the figures as JSON")
    cmp.add_argument("--no-breakdown", action="store_true",
                     help="only paper and full, not each correction")
    cmp.set_defaults(run=cmd_compare)
    swp = sub.add_parser("sweep", help="solve the problem over a grid of parameter values")
    swp.add_argument("problem", help="problem file, or the name of a shipped problem")
    swp.add_argument("--vary", action="append", metavar="PATH=START:STOP:COUNT",
                     help="a swept key and its values (or PATH=V1,V2,...), in the key's own "
                     "unit; repeat for a full-factorial grid; default: the file's sweep section")
    swp.add_argument("--task", choices=("optimise", "simulate"),
                     help="default: sweep.task, else optimise if the file has an optimise "
                     "section")
    swp.add_argument("--workers", type=int, metavar="N", help="processes (default 1)")
    swp.add_argument("--csv", metavar="OUT", help="the table as CSV, updated as points finish")
    swp.add_argument("--json", metavar="OUT", help="the table as JSON")
    swp.add_argument("--plots", metavar="DIR", help="write the study's figures as PNG")
    swp.add_argument("--resume", action="store_true",
                     help="continue the sweep in --csv, skipping its finished points")
    swp.add_argument("--strict", action="store_true", help="physics warnings (the model "
                     "outside its range) are errors, exit code 2")
    swp.set_defaults(run=cmd_sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (ProblemError, UsageError, OutputError) as err:
        if args.debug:
            raise
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # the last line of defence: no traceback for users
        if args.debug:
            raise
        print(f"error: {type(err).__name__}: {err}\n(run with --debug for the traceback)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
