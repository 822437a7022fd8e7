"""Monte Carlo reliability: the probability that a launch of the design meets its requirements.

The design as the problem file gives it is launched N times, each time with
the inputs of the ``uncertainty`` section drawn afresh (`uncertainty`,
seeded, reproducible).  Every launch is simulated by the batch simulator
(`batch`, Monte Carlo grade); a launch whose margin lies within the batch
simulator's error of a limit, or that fails, is simulated again at the
verification grade, and if it is still that close, by the event-driven
simulator (`simulation.Simulator`), so that every count is the one a loop of
the event-driven simulator over the same samples gives.

A launch meets a requirement when it does not fail and its margin
(`vocabulary.REQUIREMENTS`) is >= 0; a sample whose inputs fall outside
their valid ranges (a normal distribution's tail below zero mass, say) is
not launched and counts as meeting none.  Each probability comes with its
Clopper-Pearson interval (`binomial`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import interrupts
from .arguments import integer_arg, optional_flag_arg, problem_arg
from .batch import BatchSimulator
from .binomial import clopper_pearson
from .dynamics import PARAMETERS, parameter_values
from .errors import ProblemError
from .limits import MAX_LAUNCHES
from .performance import evaluate
from .problem import Problem, from_dict, with_numbers
from .progress import Progress
from .settings import MONTE_CARLO, VERIFICATION, ReliabilitySettings
from .simulation import Simulator
from .vocabulary import REQUIREMENTS

#: per-launch figures the result keeps, by name (units: m/s, g, m, s)
FIGURES = ("release_speed", "peak_acceleration_g", "rail_length", "release_time")
ALL = "all"


# -- samples ----------------------------------------------------------------------------
#: sections that describe studies of the launch, not the launch itself
STUDIES = ("optimise", "sweep", "scenarios", "uncertainty")


def launch_problem(problem: Problem) -> Problem:
    """The problem without its study sections (`STUDIES`): one launch.

    A sample's UAV mass may leave the optimise section's bounds, say, and still
    be a launch to simulate.
    """
    doc = {k: v for k, v in problem.document.items() if k not in STUDIES}
    return from_dict(doc, problem.source)


def sample_problem(base: Problem, changes: dict[str, float]) -> Problem:
    """``base`` with the sampled inputs ``changes`` (path -> value), validated.

    Raises `ProblemError` for a sample outside an input's valid range, or one
    that breaks a rule across keys, as `Problem.with_values` would.
    """
    return with_numbers(base, {path: float(value) for path, value in changes.items()})


def draws(problem: Problem, samples: int, seed: int) -> dict[str, np.ndarray]:
    """The sampled inputs, path -> array of ``samples`` values (the key's unit)."""
    if problem.uncertainty is None:
        raise ProblemError(problem.source, [
            "uncertainty: missing section; add one giving how inputs scatter, e.g. "
            "uncertainty: {uav.mass: {normal: [175.0, 3.0]}} (see docs/reliability.md)"])
    return problem.uncertainty.sample(samples, seed)


def changes_of(inputs: dict[str, np.ndarray], i: int) -> dict[str, float]:
    """Sample ``i``'s inputs, path -> value."""
    return {path: float(values[i]) for path, values in inputs.items()}


# -- the result ---------------------------------------------------------------------------
@dataclass
class ReliabilityResult:
    """The outcome of a Monte Carlo reliability check.

    Attributes
    ----------
    problem : Problem
        The problem checked.
    seed : int
        Seed of the draws.
    confidence : float
        Confidence level of the intervals.
    inputs : dict
        Path -> the N sampled values (the key's unit).
    invalid : list of str or None
        Per sample, why its inputs are not a valid problem (None: launched).
    figures : dict
        `FIGURES` name -> per-sample array (NaN for invalid samples).
    headwind, stall_speed : numpy.ndarray
        Per sample, m/s (for the release airspeed).
    failure : numpy.ndarray of object
        Per sample, why the launch failed (None: it did not).
    margins, limits : dict
        Requirement name -> per-sample margin and limit (its unit; NaN if invalid).
    met : dict
        Requirement name, and ``"all"``, -> per-sample bool.
    settled : dict
        Samples simulated again: ``"verification"`` (batch, verification grade)
        and ``"event_driven"`` (`simulation.Simulator`), by index.
    timing : dict
        Seconds spent drawing and building samples, in the batch simulator, in
        the event-driven one, and in all.
    batch : dict
        The batch simulator's step (s), whether compiled, its error estimate.
    """

    problem: Problem
    seed: int
    confidence: float
    inputs: dict
    invalid: list
    figures: dict
    headwind: np.ndarray
    stall_speed: np.ndarray
    failure: np.ndarray
    margins: dict
    limits: dict
    met: dict
    settled: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)
    batch: dict = field(default_factory=dict)

    @property
    def samples(self) -> int:
        return len(self.failure)

    @property
    def valid(self) -> np.ndarray:
        return np.array([e is None for e in self.invalid], dtype=bool)

    def count(self, name: str = ALL) -> int:
        """Samples that meet a requirement (or ``"all"`` of them)."""
        return int(np.count_nonzero(self.met[name]))

    def probability(self, name: str = ALL) -> float:
        return self.count(name) / self.samples

    def interval(self, name: str = ALL) -> tuple[float, float]:
        """The Clopper-Pearson interval of the probability, at ``confidence``."""
        return clopper_pearson(self.count(name), self.samples, self.confidence)

    def scaled_margin(self) -> np.ndarray:
        """Per sample, the smallest margin divided by its requirement's scale (-inf: failed)."""
        scaled = np.min([self.margins[n] / REQUIREMENTS[n].scale for n in self.margins], axis=0)
        failed = np.array([f is not None for f in self.failure], dtype=bool)
        return np.where(failed | ~self.valid, -np.inf, scaled)

    def worst(self, count: int) -> list[int]:
        """The launched samples with the smallest scaled margin, worst first."""
        launched = np.nonzero(self.valid)[0]
        order = launched[np.argsort(self.scaled_margin()[launched], kind="stable")]
        return [int(i) for i in order[:count]]

    def airspeed(self) -> np.ndarray:
        """Release airspeed, ground speed + headwind, m/s (what the requirement is on)."""
        return self.figures["release_speed"] + self.headwind

    def sample_dict(self, i: int) -> dict:
        return {"sample": i, "inputs": changes_of(self.inputs, i),
                "failure": self.failure[i],
                "figures": {k: float(v[i]) for k, v in self.figures.items()},
                "margins": {k: float(v[i]) for k, v in self.margins.items()}}

    def to_dict(self, worst: int = 5) -> dict:
        """Plain data for JSON."""
        requirements = {}
        for name in [*self.margins, ALL]:
            lo, hi = self.interval(name)
            requirements[name] = {"met": self.count(name), "samples": self.samples,
                                  "probability": self.probability(name), "interval": [lo, hi]}
            if name != ALL:
                limits = self.limits[name][self.valid]
                requirements[name]["limit"] = ({"min": float(np.min(limits)),
                                                "max": float(np.max(limits))}
                                               if limits.size else None)
                requirements[name]["unit"] = REQUIREMENTS[name].unit
        valid = self.valid
        summary = {}
        for name, values in {**self.figures, "release_airspeed": self.airspeed()}.items():
            v = values[valid & np.isfinite(values)]
            summary[name] = ({"min": float(v.min()), "median": float(np.median(v)),
                              "max": float(v.max())} if v.size else None)
        return {
            "problem": self.problem.name, "fidelity": self.problem.fidelity,
            "samples": self.samples, "seed": self.seed, "confidence": self.confidence,
            "method": "Clopper-Pearson",
            "uncertainty": self.problem.uncertainty.to_dict(),
            "requirements": requirements,
            "launches_failed": int(sum(f is not None for f in self.failure[valid])),
            "samples_invalid": int(np.count_nonzero(~valid)),
            "invalid_examples": [{"sample": i, "reason": r} for i, r in
                                 enumerate(self.invalid) if r is not None][:5],
            "figures": summary,
            "worst": [self.sample_dict(i) for i in self.worst(worst)],
            "settled": {k: len(v) for k, v in self.settled.items()},
            "batch": self.batch, "timing": self.timing,
        }


# -- the check -------------------------------------------------------------------------------
@interrupts.stoppable
def reliability(problem: Problem | str | Path, samples: int | None = None,
                seed: int | None = None, settings: ReliabilitySettings | None = None,
                progress: bool | None = None) -> ReliabilityResult:
    """The probability that a launch of the problem's design meets its requirements.

    Parameters
    ----------
    problem : Problem, or a path or shipped name
        With an ``uncertainty`` section.
    samples, seed : int, optional
        Override ``settings.samples`` and ``settings.seed``.
    settings : ReliabilitySettings, optional
        Confidence level, samples listed as worst, the settling band.
    progress : bool, optional
        Draw a progress bar (default: when standard error is a terminal).
    """
    problem = problem_arg(problem)
    progress = optional_flag_arg(progress, "progress")
    if settings is not None and not isinstance(settings, ReliabilitySettings):
        raise TypeError(f"settings: expected a ReliabilitySettings, got "
                        f"{type(settings).__name__}")
    settings = settings or ReliabilitySettings()
    n = integer_arg(settings.samples if samples is None else samples, "samples", 1,
                    MAX_LAUNCHES)
    seed = integer_arg(settings.seed if seed is None else seed, "seed", 0)
    start = time.perf_counter()
    inputs = draws(problem, n, seed)
    base = launch_problem(problem)
    centres = {d.path: d.centre for d in problem.uncertainty.inputs}
    try:
        sample_problem(base, centres)
    except ProblemError as err:
        at = ", ".join(f"{k} = {v:g}" for k, v in centres.items())
        raise ProblemError(problem.source, [f"uncertainty: with every input at its centre "
                                            f"({at}) the problem is invalid: {e}"
                                            for e in err.errors]) from None
    bar = Progress(n, "reliability", delay=1.0, enabled=progress, unit="samples")
    run = _Check(problem, base, inputs, settings)
    for lo in range(0, n, settings.block):
        interrupts.check()  # between blocks: a million launches take a minute or more
        run.block(np.arange(lo, min(n, lo + settings.block)))
        bar.update(min(n, lo + settings.block))
    bar.close()
    result = run.result(seed, settings.confidence)
    result.timing["total"] = time.perf_counter() - start
    return result


class _Check:
    """Samples, batch simulations and the settling of close calls, block by block."""

    def __init__(self, problem: Problem, base: Problem, inputs: dict, settings):
        self.problem, self.base, self.inputs, self.settings = problem, base, inputs, settings
        n = len(next(iter(inputs.values())))
        self.n = n
        self.invalid: list = [None] * n
        self.figures = {name: np.full(n, np.nan) for name in FIGURES}
        self.headwind, self.stall = np.full(n, np.nan), np.full(n, np.nan)
        self.failure = np.full(n, None, dtype=object)
        # the requirements the problem sets (no rail limit: no rail requirement)
        names = [name for name, r in REQUIREMENTS.items()
                 if getattr(problem.requirements, r.setting) is not None]
        self.margins = {name: np.full(n, np.nan) for name in names}
        self.limits = {name: np.full(n, np.nan) for name in names}
        self.parameters = np.full((len(PARAMETERS), n), np.nan)
        self.settled = {"verification": [], "event_driven": []}
        self.timing = {"samples": 0.0, "batch": 0.0, "event_driven": 0.0}
        max_time = problem.simulation.max_time
        self.coarse = BatchSimulator(problem.fidelity, MONTE_CARLO, max_time)
        self.fine = BatchSimulator(problem.fidelity, VERIFICATION, max_time)
        self.batch: dict = {}

    def block(self, idx: np.ndarray) -> None:
        t0 = time.perf_counter()
        launched = []
        for i in idx:
            try:
                q = sample_problem(self.base, changes_of(self.inputs, i))
            except ProblemError as err:
                self.invalid[i] = "; ".join(err.errors)
                continue
            self.parameters[:, i] = parameter_values(q.launcher)
            self.stall[i] = q.launcher.stall_speed()
            launched.append(i)
        launched = np.array(launched, dtype=int)
        self.headwind[launched] = self.parameters[PARAMETERS.index("headwind"), launched]
        t1 = time.perf_counter()
        self.timing["samples"] += t1 - t0
        if not launched.size:
            return
        close = self._batch(self.coarse, launched)
        if close.size:
            self.settled["verification"] += close.tolist()
            close = self._batch(self.fine, close)
        t2 = time.perf_counter()
        self.timing["batch"] += t2 - t1
        for i in close:
            self._event_driven(int(i))
        self.settled["event_driven"] += close.tolist()
        self.timing["event_driven"] += time.perf_counter() - t2

    def _batch(self, simulator: BatchSimulator, idx: np.ndarray) -> np.ndarray:
        """Simulate ``idx`` in one batch; return the samples too close to call."""
        res = simulator.run(self.parameters[:, idx])
        margins, limits = res.margins(self.problem.requirements, self.stall[idx])
        for name in FIGURES:
            self.figures[name][idx] = getattr(res, name)
        self.failure[idx] = res.failure
        for name in self.margins:
            self.margins[name][idx], self.limits[name][idx] = margins[name], limits[name]
        close = res.close_calls(margins, self.settings.settle_factor)
        if simulator is self.coarse or not self.batch:
            self.batch = {"step": res.step, "compiled": res.compiled,
                          "estimated_error": res.estimated_error,
                          "tolerance": res.tolerance}
        return idx[close]

    def _event_driven(self, i: int) -> None:
        """Settle sample ``i`` by the event-driven simulator, the reference."""
        if not hasattr(self, "_simulator"):
            self._simulator = Simulator(self.problem.fidelity, self.problem.simulation)
        q = sample_problem(self.base, changes_of(self.inputs, i))
        p = self.parameters[:, i]
        perf = evaluate(self._simulator.run(p, until="farthest"), q, p)
        for name in FIGURES:
            self.figures[name][i] = getattr(perf, name)
        self.failure[i] = perf.failure
        for name in self.margins:
            self.margins[name][i], self.limits[name][i] = perf.margins[name], perf.limits[name]

    def result(self, seed: int, confidence: float) -> ReliabilityResult:
        valid = np.array([e is None for e in self.invalid], dtype=bool)
        ok = valid & np.array([f is None for f in self.failure], dtype=bool)
        met = {name: ok & (m >= 0) for name, m in self.margins.items()}
        met[ALL] = ok & np.all([m >= 0 for m in self.margins.values()], axis=0)
        return ReliabilityResult(
            self.problem, seed, confidence, self.inputs, self.invalid, self.figures,
            self.headwind, self.stall, self.failure, self.margins, self.limits, met,
            {k: sorted(v) for k, v in self.settled.items()}, dict(self.timing),
            dict(self.batch))
