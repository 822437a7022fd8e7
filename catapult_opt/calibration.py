"""Calibration: the model fitted to a catapult's own launch records.

`calibrate` fits the problem's ``calibrate.parameters`` (any numeric keys
the equation of motion is linear in: friction, cord force scale, drag
coefficient, masses, ...) to one or more launch records (`records`), each
run with its own values (its mass, its release position), by the
least-squares NLP of `calibration_nlp`.  Then:

- the samples are assigned to the phases anew from the fitted phase ends,
  and the fit repeated, until each sample lies in the phase whose mode
  predicts it;
- unless the problem gives the noise of a channel, it is estimated from
  each run's residuals (RMS per run and channel) and the fit repeated with
  those weights;
- the covariance of the fitted keys is the Gauss-Newton one, s^2 (J' J)^-1,
  with J the weighted residuals' Jacobian along the shooting constraints and
  s^2 the residuals' mean square per degree of freedom (1 when the noise is
  given); 95 % intervals are the estimate +- 1.96 standard errors;
- every run is simulated again by the event-driven simulator at the fitted
  values, and its channels compared with the NLP's.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import interrupts
from .arguments import describe, problem_arg
from .calibration_nlp import CalibrationNLP, RunPlan, Structure, channel_values
from .calibration_result import LEFT_OUT, PAST_FARTHEST, PHASE_ENDS, CalibrationResult, RunFit
from .calibration_section import Run
from .calibration_statistics import statistics
from .dynamics import PARAMETERS, Params, parameter_values, start_position
from .errors import DataError, ProblemError
from .limits import MAX_RECORD_SAMPLES
from .phases import LAUNCH_SEQUENCE
from .problem import Problem
from .records import CHANNELS, LaunchRecord, read_record
from .sampling import trace
from .settings import FitSettings
from .simulation import Simulator, Trajectory

#: first weights of channels whose noise is to be estimated: sigma in SI units
START_NOISE = {"position": 0.01, "speed": 0.1, "acceleration": 1.0}
class Calibrator:
    """Fits; keeps the NLPs (one per `Structure`) and simulators it builds."""

    def __init__(self):
        self._nlps: dict = {}
        self._simulators: dict = {}

    def nlp(self, structure: Structure) -> tuple[CalibrationNLP, bool]:
        """The NLP of a structure, and whether it was built just now."""
        fresh = structure not in self._nlps
        if fresh:
            self._nlps[structure] = CalibrationNLP(structure)
        return self._nlps[structure], fresh

    def simulator(self, problem: Problem) -> Simulator:
        key = (problem.fidelity, problem.simulation)
        if key not in self._simulators:
            self._simulators[key] = Simulator(problem.fidelity, problem.simulation)
        return self._simulators[key]

    def calibrate(self, problem: Problem | str | Path, data=None, records=None
                  ) -> CalibrationResult:
        """Fit ``problem``'s ``calibrate.parameters`` to launch records.

        Parameters
        ----------
        problem : Problem, or a path or shipped name
        data : list of paths, optional
            The records (instead of the section's ``runs``); each takes the
            values of the section's entry of the same file name.
        records : list of LaunchRecord, optional
            Records already read, with the section's runs in the same order
            (or ``data``'s): for repeated fits of one set of runs.
        """
        problem = problem_arg(problem)
        section = problem.calibration
        if section is None:
            raise ProblemError(problem.source, [
                "calibrate: missing section; add calibrate.parameters (the keys to fit, "
                "with bounds) and calibrate.runs (docs/calibration.md)"])
        runs = _runs(problem, section, data)
        if records is None:
            records = [read_record(path) for _, path in runs]
        keys = tuple(section.parameters)
        total = sum(len(record) for record in records)
        if total > MAX_RECORD_SAMPLES:
            sizes = ", ".join(f"{record.name} {len(record):,}" for record in records[:4])
            sizes += ", ..." if len(records) > 4 else ""
            raise DataError(problem.source, [
                f"calibrate: the records hold {total:,} samples at t >= 0 ({sizes}), more "
                f"than the {MAX_RECORD_SAMPLES:,} a calibration may fit (about 15 s at the "
                "limit); keep every k-th sample, or fewer runs"])
        for record in records:
            if len(record) < len(keys):
                raise DataError(record.source, [
                    f"{len(record)} samples at t >= 0, fewer than the {len(keys)} "
                    "parameters to fit"])
        fit = _Fit(self, problem, section.settings, keys, section.parameters)
        return fit.run([run for run, _ in runs], records, section.noise)


@interrupts.stoppable
def calibrate(problem: Problem | str | Path, data=None,
              calibrator: Calibrator | None = None) -> CalibrationResult:
    """Fit the problem's ``calibrate`` section to its launch records (or ``data``).

    See `Calibrator.calibrate`.
    """
    if calibrator is not None and not isinstance(calibrator, Calibrator):
        raise TypeError(f"calibrator: expected a Calibrator (or None), got "
                        f"{describe(calibrator)}")
    return (calibrator or Calibrator()).calibrate(problem, data)


def _runs(problem: Problem, section, data) -> list[tuple[Run, Path]]:
    """Each run and the path of its record."""
    if data:
        out = []
        for path in data:
            run = section.run_for(str(path))
            out.append((Run(str(path), run.values if run else {}), Path(path)))
        return out
    if not section.runs:
        raise ProblemError(problem.source, [
            "calibrate.runs: no launch records; name them there (file: {values}) or give "
            "them on the command line (--data FILE)"])
    base = Path(problem.source).parent
    return [(run, base / run.data) for run in section.runs]


def _key_value(problem: Problem, path: str):
    group, key = path.split(".")
    return problem.document[group][key]


class _Fit:
    """One calibration: the runs' model maps, the solves, the statistics."""

    def __init__(self, calibrator: Calibrator, problem: Problem, settings: FitSettings,
                 keys: tuple, bounds: dict):
        self.calibrator, self.problem, self.settings = calibrator, problem, settings
        self.keys, self.bounds = keys, bounds
        self.theta0 = np.array([float(_key_value(problem, k)) for k in keys])
        lo, hi = (np.array([bounds[k][i] for k in keys]) for i in (0, 1))
        self.scale = np.maximum(np.abs(self.theta0), (hi - lo) / 10)
        self.lower, self.upper = lo / self.scale, hi / self.scale
        self.solves = self.iterations = 0
        self.solve_time = self.build_time = 0.0

    # -- the model of each run ----------------------------------------------------------
    def _run_problem(self, run: Run) -> Problem:
        """The problem of one run: its own values, no optimise or sweep section to check."""
        try:
            return self.problem.with_values({**run.values, "optimise": None, "sweep": None})
        except ProblemError as err:
            raise ProblemError(self.problem.source, [f"calibrate.runs.{run.data}: {e}"
                                                     for e in err.errors]) from None

    def _affine(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        """p0 and J with p(theta) = p0 + J (theta - theta0); refuses keys it is not linear in."""
        def values(changes: dict) -> np.ndarray:
            try:
                return parameter_values(problem.with_values(changes).launcher)
            except ProblemError as err:
                at = ", ".join(f"{k} = {v:g}" for k, v in changes.items())
                raise ProblemError(self.problem.source, [
                    f"calibrate.parameters: at {at}: {e}" for e in err.errors]) from None

        base = parameter_values(problem.launcher)
        jac = np.zeros((len(PARAMETERS), len(self.keys)))
        steps = {}
        for i, key in enumerate(self.keys):
            lo, hi = self.bounds[key]
            t0 = self.theta0[i]
            delta = hi - t0 if hi - t0 >= t0 - lo else lo - t0
            jac[:, i] = (values({key: t0 + delta}) - base) / delta
            steps[key] = t0 + delta / 2
            where = f"calibrate.parameters.{key}"
            if not np.any(jac[:, i]):
                raise ProblemError(self.problem.source, [
                    f"{where}: does not enter the launch's equation of motion (under fidelity "
                    f"{problem.fidelity}), so no record can tell it"])
            half = values({key: t0 + delta / 2})
            if not np.allclose(half, base + jac[:, i] * delta / 2, rtol=1e-9, atol=1e-12):
                raise ProblemError(self.problem.source, [
                    f"{where}: the equation of motion is not linear in it, which the fit "
                    "needs; fit a key that enters it linearly (e.g. a coefficient, a mass, "
                    "a force)"])
        both = values(steps)
        expected = base + jac @ (np.array(list(steps.values())) - self.theta0)
        if not np.allclose(both, expected, rtol=1e-9, atol=1e-12):
            raise ProblemError(self.problem.source, [
                f"calibrate.parameters: the equation of motion is not linear in "
                f"{', '.join(self.keys)} together (a product of two of them); fit one of "
                "each such pair"])
        return base, jac

    def p_of(self, r: int, theta: np.ndarray) -> np.ndarray:
        return self.p0[r] + self.jac[r] @ (theta - self.theta0)

    # -- plans and guesses --------------------------------------------------------------
    def _simulate(self, r: int, theta: np.ndarray) -> tuple[Trajectory, list[float]]:
        sim = self.calibrator.simulator(self.run_problems[r])
        trajectory = sim.run(self.p_of(r, theta), until="farthest")
        ends = [e["t"] for kind in PHASE_ENDS if (e := trajectory.event(kind)) is not None]
        return trajectory, ends

    def _plan(self, r: int, phase: np.ndarray, ends: list[float]) -> RunPlan:
        t = self.records[r].time
        spacing = float(np.median(np.diff(t))) if len(t) > 1 else self.settings.max_step
        substeps = max(1, min(50, math.ceil(spacing / self.settings.max_step - 1e-9)))
        longest = substeps * self.settings.max_step
        n_phases = int(phase.max()) + 1
        samples, pieces = [], []
        def cut(length: float) -> int:
            return max(1, math.ceil(length / longest - 1e-9))

        for k in range(n_phases):
            times = t[phase == k]
            if times.size:
                # between samples as their spacing needs; a phase's first and last gap
                # (to a phase end) as the spacing next to it, whatever the guess's ends
                inner = [cut(b - a) for a, b in zip(times[:-1], times[1:])]
                first = cut(times[0]) if k == 0 else (inner[0] if inner else 1)
                gaps = [first, *inner, inner[-1] if inner else 1]
            else:  # no sample: a fixed count, in steps of gap_nodes as the guess needs
                n = self.settings.gap_nodes
                length = ends[k] - (ends[k - 1] if k else 0.0)
                gaps = [n * max(1, math.ceil(length / (n * longest) - 1e-9))]
            samples.append(int(times.size))
            pieces.append(tuple(gaps))
        channels = tuple(c for c in CHANNELS if c in self.records[r].channels)
        return RunPlan(tuple(samples), tuple(pieces), channels, substeps)

    @staticmethod
    def _assign(t: np.ndarray, ends, bands=()) -> np.ndarray:
        """Each sample's phase from the three phase ends.

        `PAST_FARTHEST` past the farthest point (3); `LEFT_OUT` inside one of
        the ``bands`` ``(start, end)`` (s), where the phase is in doubt.
        """
        phase = np.searchsorted(np.asarray(ends, dtype=float), t, side="right")
        phase[phase >= 3] = PAST_FARTHEST
        for lo, hi in bands:
            phase[(t > lo) & (t < hi) & (phase >= 0)] = LEFT_OUT
        return phase

    # -- the solves ---------------------------------------------------------------------------
    def run(self, runs: list[Run], records: list[LaunchRecord], noise: dict
            ) -> CalibrationResult:
        self.records = records
        self.run_problems = [self._run_problem(run) for run in runs]
        maps = [self._affine(p) for p in self.run_problems]
        self.p0, self.jac = [m[0] for m in maps], [m[1] for m in maps]
        fits = []
        guesses = []
        for r, record in enumerate(records):
            trajectory, ends = self._simulate(r, self.theta0)
            if trajectory.failure and len(ends) < 3:
                raise ProblemError(self.problem.source, [
                    f"calibrate: the launch of {record.name} at the first guess fails "
                    f"({trajectory.failure}); start from other values"])
            phase = self._assign(record.time, ends)
            fits.append(RunFit(record, runs[r].values, phase, runs[r].data))
            guesses.append((trajectory, ends))
        for fit in fits:
            for c in fit.record.channels:
                fit.estimated[c] = c not in noise
                fit.noise[c] = noise.get(c, START_NOISE[c])
        self.fits = fits
        theta, solution = self._solve_assigned(self.theta0, guesses,
                                               guard=self.settings.guard)
        for _ in range(self.settings.reweightings if any(
                any(f.estimated.values()) for f in fits) else 0):
            self._estimate_noise(solution)
            theta, solution = self._solve_assigned(theta, solution["guesses"], solution)
        return self._result(theta, solution)

    def _solve_assigned(self, theta, guesses, previous=None, guard: float = 0.0):
        """Solve; assign the samples anew from the fitted phase ends until they agree.

        Where a phase end moves past samples, those samples are left out of the
        next solve (their phase is in doubt), and a solve with every sample in
        the phase of the ends fitted before it settles the assignment.  A sample
        in the wrong phase near a jump of the acceleration (the release, the
        branch switch at position (1)) would pull the fit far off; ``guard``
        leaves out, in the first solve, the samples within that fraction of each
        guessed end's time.
        """
        bands = [[(e * (1 - guard), e * (1 + guard)) for e in ends] for _, ends in guesses]
        for _ in range(self.settings.reassignments + 1):
            for fit, (_, ends), band in zip(self.fits, guesses, bands):
                fit.phase = self._assign(fit.record.time, ends, band)
            plans = tuple(self._plan(r, f.phase, ends) for r, (f, (_, ends))
                          in enumerate(zip(self.fits, guesses)))
            structure = Structure(self.problem.fidelity, len(self.keys), plans,
                                  self.settings)
            nlp, fresh = self.calibrator.nlp(structure)
            if fresh:
                self.build_time += nlp.build_time
            # the last solution starts a solve of the same shape (new weights); else the
            # simulation does
            w0 = (previous["w"] if previous is not None and previous["nlp"] is nlp
                  else self._guess(nlp, plans, theta, guesses))
            solution = nlp.solve(w0, self._parameters(nlp, plans), self.lower, self.upper)
            self.solves += 1
            self.iterations += solution["iterations"]
            self.solve_time += solution["time"]
            theta = nlp.block(solution["w"], "u") * self.scale
            solution.update(nlp=nlp, plans=plans)
            moved, bands = False, []
            for r, fit in enumerate(self.fits):
                fitted = list(nlp.block(solution["w"], f"tau.{r}"))
                old = list(guesses[r][1])
                ends = fitted + old[len(fitted):]
                t = fit.record.time
                changed = bool(np.any(fit.phase == LEFT_OUT)) or not np.array_equal(
                    self._assign(t, ends), fit.phase)
                if changed:
                    trajectory, simulated = self._simulate(r, theta)
                    guesses[r] = (trajectory, fitted + simulated[len(fitted):])
                else:
                    guesses[r] = (guesses[r][0], ends)
                bands.append([(min(a, b), max(a, b)) for a, b in zip(old, ends)]
                             if changed else [])
                moved |= changed
            solution["guesses"] = guesses
            solution["settled"] = not moved
            if not moved:
                break
        return theta, solution

    def _parameters(self, nlp: CalibrationNLP, plans):
        values = {"scale": self.scale, "theta0": self.theta0}
        for r, (fit, plan) in enumerate(zip(self.fits, plans)):
            values[f"p0.{r}"] = self.p0[r]
            values[f"J.{r}"] = self.jac[r].flatten(order="F")
            values[f"weight.{r}"] = [1.0 / fit.noise[c] for c in plan.channels]
            t = fit.record.time
            for k in range(plan.phases):
                values[f"t.{r}.{k}"] = t[fit.phase == k]
            for c in plan.channels:
                values[f"y.{r}.{c}"] = fit.record.channels[c][fit.used]
        return nlp.pack(values)

    def _guess(self, nlp: CalibrationNLP, plans, theta, guesses) -> np.ndarray:
        w = np.zeros(nlp.size)
        w[nlp.blocks["u"]] = theta / self.scale
        for r, (fit, plan) in enumerate(zip(self.fits, plans)):
            trajectory, ends = guesses[r]
            ends = list(ends)[:plan.phases]
            t = fit.record.time
            w[nlp.blocks[f"tau.{r}"]] = ends
            start = 0.0
            for k in range(plan.phases):
                points = np.concatenate([[start], t[fit.phase == k], [ends[k]]])
                times = np.concatenate([a + (b - a) * np.arange(1, n + 1) / n for a, b, n
                                        in zip(points[:-1], points[1:], plan.pieces[k])])
                x, v = trace(trajectory, LAUNCH_SEQUENCE[k].phase, times)
                w[nlp.blocks[f"X.{r}.{k}"]] = np.column_stack([x, v]).ravel()
                start = ends[k]
        return w

    def _estimate_noise(self, solution) -> None:
        nlp = solution["nlp"]
        n_total = len(solution["residuals"])
        offset = 0
        for r, c, count in nlp.residual_layout:
            fit = self.fits[r]
            e = solution["residuals"][offset:offset + count] * fit.noise[c]
            offset += count
            if fit.estimated[c] and count:
                dof = count - len(self.keys) * count / n_total
                rms = math.sqrt(float(np.sum(e**2)) / max(dof, 1.0))
                scale = float(np.max(np.abs(fit.record.channels[c]))) or 1.0
                fit.noise[c] = max(rms, 1e-9 * scale)

    # -- statistics ------------------------------------------------------------------------
    def _result(self, theta, solution) -> CalibrationResult:
        nlp, plans = solution["nlp"], solution["plans"]
        parameters = self._parameters(nlp, plans)
        offset = 0
        for r, c, count in nlp.residual_layout:
            fit = self.fits[r]
            weighted = solution["residuals"][offset:offset + count]
            fit.residuals[c] = weighted * fit.noise[c]
            fit.fitted[c] = solution["predicted"][offset:offset + count]
            offset += count
        for r, fit in enumerate(self.fits):
            fit.phase_ends = tuple(nlp.block(solution["w"], f"tau.{r}"))
        chi2 = float(np.sum(solution["residuals"] ** 2))
        n = len(solution["residuals"])
        u = theta / self.scale
        span = self.upper - self.lower
        free = (u - self.lower > 1e-7 * span) & (self.upper - u > 1e-7 * span)
        dof = n - int(free.sum())
        estimated = any(any(f.estimated.values()) for f in self.fits)
        s2 = chi2 / dof if estimated and dof > 0 else 1.0
        warnings: list[str] = []
        jacobian = None
        if free.any():
            try:
                jacobian = nlp.reduced_jacobian(solution["w"], parameters, free)
            except RuntimeError:  # a singular shooting Jacobian: no covariance to give
                warnings.append("the covariance cannot be computed: the shooting "
                                "constraints are singular at the fitted values")
        values = {key: float(v) for key, v in zip(self.keys, theta)}
        stats = statistics(self.keys, values, jacobian, s2, free, self.scale, self.bounds,
                           self.settings)
        warnings += stats.warnings
        if not solution["settled"]:
            warnings.append("the samples of some run still changed phase after the last "
                            "fit: its phase ends lie between samples that moved; the values "
                            "are from the last assignment")
        if not solution["success"]:
            warnings.append(f"IPOPT did not converge ({solution['status']}); the values are "
                            "the last iterate")
        if estimated and dof < 30:
            warnings.append(f"only {dof} degrees of freedom: the normal intervals are "
                            "optimistic")
        self._resimulate(theta, warnings)
        for fit in self.fits:
            dropped = int((fit.phase == PAST_FARTHEST).sum())
            if np.any(fit.phase == LEFT_OUT):
                warnings.append(f"{fit.record.name}: {int((fit.phase == LEFT_OUT).sum())} "
                                "samples near a phase end whose phase did not settle are not "
                                "fitted")
            if dropped:
                warnings.append(f"{fit.record.name}: {dropped} samples after the farthest "
                                f"point (3) at t = {fit.phase_ends[-1]:.4f} s are not fitted")
            if fit.record.before_start:
                warnings.append(f"{fit.record.name}: {fit.record.before_start} samples before "
                                "t = 0 are not fitted")
        solver = {"solves": self.solves, "iterations": self.iterations,
                  "time": self.solve_time, "build_time": self.build_time,
                  "success": solution["success"], "status": solution["status"]}
        return CalibrationResult(self.problem, self.keys, dict(zip(self.keys, self.theta0)),
                                 values, dict(self.bounds),
                                 dict(zip(self.keys, stats.standard_errors)), stats.intervals,
                                 stats.correlation, stats.covariance, self.fits, chi2, dof,
                                 warnings, solver,
                                 tuple(k for k, f in zip(self.keys, free) if not f))

    def _resimulate(self, theta, warnings: list[str]) -> None:
        """The event-driven simulation of every run at the fitted values, at its samples."""
        for r, fit in enumerate(self.fits):
            p = self.p_of(r, theta)
            trajectory, _ = self._simulate(r, theta)
            fit.trajectory = trajectory
            if trajectory.failure:
                warnings.append(f"{fit.record.name}: the simulation at the fitted values "
                                f"fails: {trajectory.failure}")
                continue
            t = fit.record.time[fit.used]
            phase = fit.phase[fit.used]
            x, v, a = (np.empty(t.size) for _ in range(3))
            dynamics = self.calibrator.simulator(self.run_problems[r]).dynamics
            for k in np.unique(phase):
                rows = phase == k
                segment = LAUNCH_SEQUENCE[k]
                x[rows], v[rows] = trace(trajectory, segment.phase, t[rows])
                a[rows] = dynamics.rhs_at(segment.mode, np.vstack([x[rows], v[rows]]), p)[1]
            x0 = float(start_position(Params(p), self.problem.fidelity))
            values = channel_values(x, v, a, x0)
            fit.simulated = {c: values[c] for c in fit.residuals}
            worst = max(fit.agreement(c) for c in fit.residuals)
            if worst > 0.1:
                warnings.append(f"{fit.record.name}: the fit's RK4 and the simulation differ "
                                f"by up to {worst:.2g} sigma; lower calibrate.max_step")
