"""The ``catapult-opt`` command line.

Exit codes: 0 success, 1 a valid problem that fails (infeasible, launch
fails, solver failure), 2 bad input.  No traceback unless ``--debug``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shlex
import signal
import sys
from pathlib import Path

from . import __version__, interrupts
from .errors import DataError, OutputError, ProblemError, UsageError
from .files import not_a_file
from .interrupts import Interrupted
from .problem import load_problem, resolve


def _check_output(out: str | None, inputs: dict[Path, str]) -> None:
    """Refuse, before any work, an output that would overwrite an input or cannot be written.

    ``inputs``: each file the command reads (resolved) -> what it is, for the message.
    """
    if not out:
        return
    target = Path(out)
    if target.resolve() in inputs:
        raise UsageError(f"output {out} is {inputs[target.resolve()]}; choose another path")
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
    problem = load_problem(path)
    inputs = _input_files(path, problem, getattr(args, "data", None) or [])
    for out in given:
        _check_output(out, inputs)
    _check_plots(getattr(args, "plots", None))
    return path, problem


def _input_files(path: Path, problem, data: list[str]) -> dict[Path, str]:
    """The files a command reads: the problem file, its cord table, its launch records."""
    files = {Path(record).resolve(): f"the launch record {record}" for record in data}
    curve = (problem.document.get("cords") or {}).get("curve")
    if isinstance(curve, str) and curve.lower().endswith(".csv"):
        files[(path.parent / curve).resolve()] = f"the cord table {curve}"
    if problem.calibration is not None and not data:
        for run in problem.calibration.runs:
            files[(path.parent / run.data).resolve()] = f"the launch record {run.data}"
    files[path.resolve()] = "the problem file itself"
    return files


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


def _command(args) -> str:
    """The command line as typed, for a report's footer."""
    return "catapult-opt " + shlex.join(sys.argv[1:] if args.argv is None else args.argv)


def _write_report(path: str, result, args, **context) -> None:
    from .html_report import write_report

    write_report(result, path, command=_command(args), **context)
    print(f"wrote {path}")


def _write_trajectory(path: str | None, source) -> None:
    """The time history of a problem's launch, or of an optimum's, as CSV."""
    if not path:
        return
    from .time_history import time_history

    history = time_history(source)
    history.write_csv(path)
    print(f"wrote {path}: {len(history)} samples to rest, the trapezoid rule on v "
          f"reproduces x to {history.trapezoid_error:.1e} m")


def cmd_simulate(args) -> int:
    from .performance import simulate
    from .report import simulation_report

    _, problem = _problem(args, args.json, args.report, args.trajectory)
    _strict_inputs(args, problem)
    trajectory, perf = simulate(problem)
    print(simulation_report(problem, perf))
    _write_json(args.json, {"problem": problem.name, "fidelity": problem.fidelity,
                            **perf.to_dict()})
    _write_trajectory(args.trajectory, problem)
    if args.report:
        from .report_sections import Launch

        _write_report(args.report, Launch(problem, trajectory, perf), args)
    if args.plots:
        from .plots import launch_caption, launch_figures  # matplotlib: half a second

        files = launch_figures(trajectory, problem.launcher.cords.model, args.plots,
                               problem.requirements.max_acceleration,
                               launch_caption(problem, perf))
        print(f"wrote {len(files)} figures to {args.plots} (PNG and SVG)")
    return _strict_result(args, perf.warnings, 0 if perf.feasible else 1)


def cmd_optimise(args) -> int:
    from .files import write_atomic
    from .optimiser import optimise
    from .performance import simulator_for
    from .report import optimisation_report, problem_yaml

    path, problem = _problem(args, args.json, args.design, args.report, args.trajectory)
    if problem.optimisation is None:
        raise ProblemError(str(path), ["optimise: missing section; add optimise.objective "
                                       "and optimise.variables (see the README)"])
    _strict_inputs(args, problem)
    result = optimise(problem)
    print(optimisation_report(result))
    data = result.to_dict()
    binding = sensitivities = advice = None
    if result.feasible:
        from .advice import Advisor
        from .report import advice_lines

        advisor = Advisor(result)
        binding = advisor.binding_limits()
        sensitivities = advisor.sensitivities() if args.sensitivities else None
        print("\n".join(advice_lines(binding, sensitivities, problem.optimisation.objective)))
        data["binding_limits"] = [b.to_dict() for b in binding]
        if sensitivities is not None:
            data["sensitivities"] = [s.to_dict() for s in sensitivities]
    elif not result.feasible_counts:  # infeasible: what to change, knob by knob
        from .repair import repairs
        from .report import repair_lines

        advice = repairs(problem)
        print("\n".join(repair_lines(advice)))
        data["repairs"] = [r.to_dict() for r in advice]
    _write_json(args.json, data)
    if args.design and result.feasible:
        write_atomic(args.design, problem_yaml(
            result.design_problem(),
            f"{problem.name}: the verified optimum of '{problem.optimisation.objective.text}'\n"
            f"from {path.name}; re-check it with: catapult-opt simulate {args.design}",
            Path(args.design).parent))
        print(f"wrote {args.design}")
    elif args.design:
        print(f"--design {args.design}: not written, as there is no verified optimum",
              file=sys.stderr)
    trajectory = None
    if (args.plots or args.report) and result.solution is not None:
        # the verification stops at the farthest point; the figures go on to rest
        trajectory = simulator_for(problem).run(result.solution.figures["parameters"])
    if args.plots and result.solution is not None:
        from .plots import count_plot, launch_caption, launch_figures, save  # matplotlib

        o = problem.optimisation
        caption = launch_caption(result.design_problem(),
                                 result.verified.performance if result.verified else None)
        files = launch_figures(trajectory, problem.launcher.cords.model, args.plots,
                               problem.requirements.max_acceleration, caption)
        if "cords.count" in o.variables:
            files.append(save(count_plot(result.feasible_counts, o.variables["cords.count"],
                                         o.objective, result.failed_counts, caption),
                              Path(args.plots) / "cord_counts"))
        if result.feasible and args.sensitivities:
            from .advice_plots import tornado_figure

            files.append(tornado_figure(sensitivities, o.objective, problem.name,
                                        Path(args.plots) / "tornado.png"))
        print(f"wrote {len(files)} figures to {args.plots} (PNG and SVG)")
    if result.solution is not None:
        _write_trajectory(args.trajectory, result)
    elif args.trajectory:
        print(f"no design to write to {args.trajectory}", file=sys.stderr)
    if args.report:
        _write_report(args.report, result, args, trajectory=trajectory, binding=binding,
                      sensitivities=sensitivities, repairs=advice)
    return _strict_result(args, result.warnings, 0 if result.feasible else 1)


def cmd_compare(args) -> int:
    from .comparison import compare, comparison_report

    _, problem = _problem(args, args.json, args.report)
    result = compare(problem, breakdown=not args.no_breakdown)
    print(comparison_report(result))
    _write_json(args.json, result.to_dict())
    if args.report:
        _write_report(args.report, result, args)
    return 0


def cmd_compile(args) -> int:
    from . import nlp_cache
    from .optimiser import structure_of

    path, problem = _problem(args)
    if problem.optimisation is None:
        raise ProblemError(str(path), ["optimise: missing section; compile needs an "
                                       "optimisation problem"])
    structure = structure_of(problem)
    library, _ = nlp_cache.paths(structure)
    if nlp_cache.load(structure) is not None:
        print(f"{problem.name}: its NLP is compiled already ({library})")
        return 0

    def announce() -> None:
        grid = "/".join(map(str, structure.grid.intervals))
        print(f"{problem.name}: compiling its NLP (grid {grid} x {structure.grid.substeps} RK4 "
              f"steps, {structure.scenarios} scenario(s)) with {nlp_cache.LEVEL}, once: about "
              f"{nlp_cache.SECONDS[problem.fidelity] * structure.scenarios} s "
              f"({nlp_cache.SECONDS[problem.fidelity]} s a scenario) ...", flush=True)

    try:
        library, seconds = nlp_cache.compile_nlp(structure, on_start=announce)
    except RuntimeError as err:
        raise UsageError(str(err)) from None
    print(f"compiled in {seconds:.0f} s: {library}\noptimise and sweep now load it instead of "
          "building the NLP")
    return 0


def cmd_calibrate(args) -> int:
    from .calibration import calibrate
    from .calibration_plots import calibration_figures
    from .calibration_report import calibration_report
    from .files import write_atomic
    from .report import problem_yaml

    path, problem = _problem(args, args.json, args.out)
    for data in args.data or []:  # (the outputs are checked against them by _problem)
        if not Path(data).exists():  # a pipe or a directory: the reader says what it is
            raise UsageError(f"--data {data}: no such file")
    result = calibrate(problem, data=args.data)
    print(calibration_report(result))
    _write_json(args.json, result.to_dict())
    if args.out:
        fitted = "\n".join(f"  {k} = {result.values[k]:.6g} (95 %: {lo:.6g} to {hi:.6g})"
                           for k in result.keys for lo, hi in [result.intervals[k]])
        records = ", ".join(run.record.name for run in result.runs)
        write_atomic(args.out, problem_yaml(
            result.calibrated_problem(),
            f"{problem.name}: calibrated from {records} ({path.name}), fitted:\n{fitted}\n"
            f"simulate it with: catapult-opt simulate {args.out}", Path(args.out).parent))
        print(f"wrote {args.out}")
    if args.plots:
        files = calibration_figures(result, args.plots)
        print(f"wrote {len(files)} figures to {args.plots}")
    return 0 if result.ok else 1


def cmd_sweep(args) -> int:
    from . import interrupts

    with interrupts.deferred():  # a signal from here on stops the sweep cleanly
        from .errors import ClusterError, GridError, SweepError
        from .report import sweep_report
        from .sweep_grid import parse_vary
        from .sweeps import MAX_WORKERS, SweepInterrupted, sweep

        if args.resume and not args.csv:
            raise UsageError("--resume needs --csv OUT, the CSV of the sweep to continue")
        if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
            raise UsageError(f"--workers {args.workers}: expected an integer in "
                             f"[1, {MAX_WORKERS}]")
        if args.workers is not None and args.scheduler:
            raise UsageError("--workers and --scheduler: give one; on a cluster the sweep "
                             "uses the cluster's workers")
        try:
            axes = [parse_vary(text) for text in args.vary] if args.vary else None
        except GridError as err:
            raise UsageError(f"--vary {err}") from None
        if axes and len({a.path for a in axes}) < len(axes):
            raise UsageError("--vary: the same key is given twice")
        _, problem = _problem(args, args.csv, args.json, args.report)
        _strict_inputs(args, problem)
        try:
            result = sweep(problem, axes, args.task, args.workers, scheduler=args.scheduler,
                           csv_path=args.csv, resume=args.resume)
        except (GridError, SweepError) as err:
            raise UsageError(str(err)) from None
        except SweepInterrupted as err:
            name = signal.Signals(err.signum).name
            print(f"\ninterrupted by {name}: {err.finished} of {err.total} points finished",
                  file=sys.stderr)
            _how_to_resume(args, err.finished)
            return err.exit_code
        except ClusterError as err:
            print(f"error: {err}", file=sys.stderr)
            _how_to_resume(args)
            return 1
    print(sweep_report(result))
    if args.csv:
        print(f"\nwrote {args.csv}")
    if args.json:
        result.write_json(args.json)
        print(f"wrote {args.json}")
    if args.plots:
        from .sweep_plots import sweep_figures  # matplotlib: half a second

        files = sweep_figures(result, args.plots)
        print(f"wrote {len(files)} figures to {args.plots} (PNG and SVG)")
    if args.report:
        _write_report(args.report, result, args)
    warned = [row for row in result.rows if "warning: " in (row.get("message") or "")]
    return _strict_result(args, warned, 0 if result.ok else 1)


def cmd_reliability(args) -> int:
    from .limits import MAX_LAUNCHES
    from .reliability import reliability
    from .reliability_report import reliability_figure, reliability_report

    if args.samples is not None and not 1 <= args.samples <= MAX_LAUNCHES:
        raise UsageError(f"--samples {args.samples}: expected an integer in [1, "
                         f"{MAX_LAUNCHES:,}] (the most launches a reliability run simulates)")
    if args.seed is not None and args.seed < 0:
        raise UsageError(f"--seed {args.seed}: expected an integer >= 0")
    _, problem = _problem(args, args.json)
    result = reliability(problem, samples=args.samples, seed=args.seed)
    print(reliability_report(result))
    _write_json(args.json, result.to_dict())
    if args.plots:
        figure = reliability_figure(result, Path(args.plots) / "reliability.png")
        print(f"wrote {figure}")
    return 0


def _how_to_resume(args, finished: int | None = None) -> None:
    """Tell the user where the finished points are and the command that continues."""
    if not args.csv:
        if finished:
            print(f"none of the {finished} finished points were kept: give --csv OUT to keep a "
                  "sweep's points", file=sys.stderr)
        return
    words = ["catapult-opt", "sweep", args.problem]
    for text in args.vary or []:
        words += ["--vary", text]
    for flag in ("task", "workers", "scheduler", "json", "plots"):
        if getattr(args, flag):
            words += [f"--{flag}", str(getattr(args, flag))]
    words += ["--csv", args.csv, "--resume"]
    print(f"the finished points are in {args.csv}; continue with --resume:\n  "
          f"{shlex.join(words)}", file=sys.stderr)


def cmd_list(args) -> int:
    """The shipped problems and cords, one line each."""
    from .cords import SHIPPED_CURVES, shipped_cord
    from .problem import shipped_problems

    names = shipped_problems()
    width = max(map(len, [*names, *SHIPPED_CURVES]))
    print("problems (catapult-opt COMMAND NAME):")
    for name in names:
        problem = load_problem(name)
        commands = ["simulate", "sweep"]
        if problem.optimisation is not None:
            commands.append("optimise")
        if problem.fidelity != "paper":
            commands.append("compare")
        if problem.uncertainty is not None:
            commands.append("reliability")
        if problem.calibration is not None:
            commands.append("calibrate")
        study = (f"; a study of {' x '.join(a.path for a in problem.sweep.axes)}"
                 if problem.sweep is not None else "")
        print(f"  {name:<{width}}  {problem.name}{study} ({', '.join(commands)})")
    print("cords (cords.curve: NAME):")
    for name in SHIPPED_CURVES:
        cord = shipped_cord(name)
        print(f"  {name:<{width}}  loading and unloading curves of one cord measured on "
              f"{cord.reference_length:g} m, up to {cord.max_elongation:g} m elongation")
    return 0


def _add_report(command: argparse.ArgumentParser) -> None:
    command.add_argument("--report", metavar="FILE.html", help="write a self-contained HTML "
                         "report (figures embedded), for a design review")


def _add_trajectory(command: argparse.ArgumentParser) -> None:
    command.add_argument("--trajectory", metavar="FILE.csv", help="write the time history to "
                         "rest (t, x, v, a, phase, every force) as CSV, a units row under the "
                         "names")


def _add_strict(command: argparse.ArgumentParser) -> None:
    command.add_argument("--strict", action="store_true", help="physics warnings (the model "
                         "outside its range) are errors, exit code 2")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="catapult-opt",
        description="Design optimiser for reeved UAV bungee catapults.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    parser.add_argument("--version", action="version", version=f"catapult-opt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="simulate one launch from release of the pin to rest")
    sim.add_argument("problem", help="problem file, or the name of a shipped problem")
    sim.add_argument("--json", metavar="OUT", help="write the figures as JSON")
    sim.add_argument("--plots", metavar="DIR", help="write the launch's figures (the paper's "
                     "Figs. 5-9) as PNG and SVG")
    _add_report(sim)
    _add_trajectory(sim)
    _add_strict(sim)
    sim.set_defaults(run=cmd_simulate)
    opt = sub.add_parser("optimise", aliases=["optimize"],
                         help="optimise the design (the problem's optimise section)")
    opt.add_argument("problem", help="problem file, or the name of a shipped problem")
    opt.add_argument("--json", metavar="OUT", help="write the result as JSON")
    opt.add_argument("--plots", metavar="DIR", help="write figures of the verified optimum")
    opt.add_argument("--design", metavar="OUT", help="write the optimum as a problem file, "
                     "to re-check with simulate")
    opt.add_argument("--sensitivities", action="store_true",
                     help="the objective's sensitivity to every input (table, JSON, tornado "
                     "plot with --plots)")
    _add_report(opt)
    _add_trajectory(opt)
    _add_strict(opt)
    opt.set_defaults(run=cmd_optimise)
    cmp = sub.add_parser("compare", help="the paper's model beside the full one, with what "
                         "each correction contributes")
    cmp.add_argument("problem", help="problem file of fidelity full (e.g. paper_vs_full)")
    cmp.add_argument("--json", metavar="OUT", help="write the figures as JSON")
    cmp.add_argument("--no-breakdown", action="store_true",
                     help="only paper and full, not each correction")
    _add_report(cmp)
    cmp.set_defaults(run=cmd_compare)
    cal = sub.add_parser("calibrate", help="fit the problem's calibrate.parameters to launch "
                         "records")
    cal.add_argument("problem", help="problem file with a calibrate section, or the name of a "
                     "shipped one")
    cal.add_argument("--data", action="append", metavar="FILE",
                     help="a launch record (CSV); repeat for several runs; default: the "
                     "section's calibrate.runs")
    cal.add_argument("--out", metavar="OUT", help="write the calibrated problem file, for "
                     "simulate and optimise")
    cal.add_argument("--json", metavar="OUT", help="write the fit as JSON")
    cal.add_argument("--plots", metavar="DIR", help="write each record against the fit as PNG")
    cal.set_defaults(run=cmd_calibrate)
    swp = sub.add_parser("sweep", help="solve the problem over a grid of parameter values")
    swp.add_argument("problem", help="problem file, or the name of a shipped problem")
    swp.add_argument("--vary", action="append", metavar="PATH=START:STOP:COUNT",
                     help="a swept key and its values (or PATH=V1,V2,...), in the key's own "
                     "unit; repeat for a full-factorial grid; default: the file's sweep section")
    swp.add_argument("--task", choices=("optimise", "simulate"),
                     help="default: sweep.task, else optimise if the file has an optimise "
                     "section")
    swp.add_argument("--workers", type=int, metavar="N", help="processes (default 1; more "
                     "run on a Dask LocalCluster on this machine)")
    swp.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster of this "
                     "scheduler, e.g. tcp://HOST:8786 (default: sweep.scheduler)")
    swp.add_argument("--csv", metavar="OUT", help="the table as CSV, updated as points finish")
    swp.add_argument("--json", metavar="OUT", help="the table as JSON")
    swp.add_argument("--plots", metavar="DIR", help="write the study's figures as PNG and SVG")
    _add_report(swp)
    swp.add_argument("--resume", action="store_true",
                     help="continue the sweep in --csv, skipping its finished points")
    _add_strict(swp)
    swp.set_defaults(run=cmd_sweep)
    cpl = sub.add_parser("compile", help="compile the problem's NLP to C once, kept on disk, "
                         "so that optimise and sweep load it instead of building it")
    cpl.add_argument("problem", help="problem file with an optimise section, or a shipped name")
    cpl.set_defaults(run=cmd_compile)
    rel = sub.add_parser("reliability", help="Monte Carlo: the probability that a launch of "
                         "the design meets its requirements (the uncertainty section)")
    rel.add_argument("problem", help="problem file with an uncertainty section, or the name "
                     "of a shipped one (paper_reliability); its design as written (for an "
                     "optimum: optimise P --design OUT, then reliability OUT)")
    rel.add_argument("--samples", type=int, metavar="N", help="launches simulated (default "
                     "1000)")
    rel.add_argument("--seed", type=int, metavar="S", help="seed of the draws (default 0)")
    rel.add_argument("--json", metavar="OUT", help="write the result as JSON")
    rel.add_argument("--plots", metavar="DIR", help="write histograms of release airspeed, "
                     "peak acceleration and rail length as DIR/reliability.png")
    rel.set_defaults(run=cmd_reliability)
    lst = sub.add_parser("list", help="the shipped problems and cords, one line each")
    lst.set_defaults(run=cmd_list)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = argv
    try:
        # Ctrl-C and SIGTERM recorded and acted on between solves and simulated
        # segments: CasADi would swallow a KeyboardInterrupt inside IPOPT
        with interrupts.deferred():
            code = args.run(args)
        sys.stdout.flush()  # here, where a closed pipe can still be caught
        return code
    except (ProblemError, UsageError, DataError, OutputError) as err:
        if args.debug:
            raise
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (| head): end quietly
        _quiet_stdout()
        return 128 + signal.SIGPIPE
    except Interrupted as err:
        print("interrupted", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # the last line of defence: no traceback for users
        if args.debug:
            raise
        print(f"error: {type(err).__name__}: {err}\n(run with --debug for the traceback)",
              file=sys.stderr)
        return 1


def _quiet_stdout() -> None:
    """Point standard output at /dev/null, so that nothing more fails on the closed pipe."""
    with contextlib.suppress(OSError):
        sys.stdout.flush()
    with contextlib.suppress(OSError, ValueError):  # (no file descriptor: nothing to do)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
