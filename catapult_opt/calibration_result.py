"""What a calibration gives: each run's fit, and the fitted values with their statistics."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .problem import Problem
from .records import LaunchRecord
from .simulation import Trajectory

#: the events that end the launch phases, in the simulation's names
PHASE_ENDS = ("position (1)", "release", "farthest")
#: `RunFit.phase` of a sample after the farthest point (3), and of one left out of a
#: solve because the phase it belongs to is in doubt
PAST_FARTHEST, LEFT_OUT = -1, -2


@dataclass
class RunFit:
    """One run's record and fit.

    Attributes
    ----------
    record : LaunchRecord
        The measurements.
    values : dict
        The run's own problem values (``calibrate.runs``).
    phase : numpy.ndarray
        The phase (0, 1, 2) of each sample; `PAST_FARTHEST` for samples after
        the farthest point (3) and `LEFT_OUT` for samples whose phase did not
        settle, which are not fitted.
    label : str
        The record's file as the problem (or ``--data``) names it.
    fitted : dict
        Channel -> the fit's value at each fitted sample.
    residuals : dict
        Channel -> fitted minus measured at each fitted sample, SI units.
    noise : dict
        Channel -> sigma used as its weight (given or estimated), SI units.
    estimated : dict
        Channel -> whether its sigma was estimated from the residuals.
    phase_ends : tuple of float
        s: the fitted times of position (1), release, the farthest point
        (as far as the record reaches).
    trajectory : Trajectory or None
        The event-driven simulation at the fitted values.
    simulated : dict
        Channel -> the simulation's value at each fitted sample.
    """

    record: LaunchRecord
    values: dict
    phase: np.ndarray
    label: str = ""
    fitted: dict = field(default_factory=dict)
    residuals: dict = field(default_factory=dict)
    noise: dict = field(default_factory=dict)
    estimated: dict = field(default_factory=dict)
    phase_ends: tuple = ()
    trajectory: Trajectory | None = None
    simulated: dict = field(default_factory=dict)

    @property
    def used(self) -> np.ndarray:
        """Which samples are fitted."""
        return self.phase >= 0

    def rms(self, channel: str) -> float:
        """Residual RMS of a channel, SI units."""
        return float(np.sqrt(np.mean(self.residuals[channel] ** 2)))

    def agreement(self, channel: str) -> float:
        """Largest |NLP - simulation| of a channel, in its sigma."""
        if channel not in self.simulated:
            return float("nan")
        return float(np.max(np.abs(self.fitted[channel] - self.simulated[channel]))
                     / self.noise[channel])


@dataclass
class CalibrationResult:
    """The fit: values, intervals, correlations, residuals, warnings.

    Attributes
    ----------
    problem : Problem
        The problem calibrated (its values are the fit's first guess).
    keys : tuple of str
        The fitted keys, in the order of the section.
    start, values : dict
        Key -> first guess / fitted value, in the key's unit.
    bounds : dict
        Key -> ``(min, max)``.
    standard_errors : dict
        Key -> standard error (NaN when it cannot be told, or at a bound).
    intervals : dict
        Key -> ``(low, high)``, the 95 % confidence interval.
    correlation : numpy.ndarray
        Correlation matrix of the fitted keys (NaN rows for keys at a bound).
    covariance : numpy.ndarray
        In the keys' units.
    runs : list of RunFit
    chi2 : float
        Sum of the squared weighted residuals.
    dof : int
        Measurements less fitted keys.
    warnings : list of str
    solver : dict
        ``solves``, ``iterations``, ``time`` (s), ``build_time`` (s), ``success``,
        ``status``.
    at_bound : tuple of str
        The keys the fit left at a bound (no interval).
    """

    problem: Problem
    keys: tuple
    start: dict
    values: dict
    bounds: dict
    standard_errors: dict
    intervals: dict
    correlation: np.ndarray
    covariance: np.ndarray
    runs: list
    chi2: float
    dof: int
    warnings: list
    solver: dict
    at_bound: tuple = ()

    @property
    def ok(self) -> bool:
        """IPOPT converged and the re-simulation agrees with the fit."""
        return self.solver["success"] and all(
            not run.agreement(c) > 0.1 for run in self.runs for c in run.residuals)

    def calibrated_problem(self) -> Problem:
        """The problem with the fitted values put in and no ``calibrate`` section."""
        return self.problem.with_values({**self.values, "calibrate": None})

    def to_dict(self) -> dict:
        """Plain data for JSON (SI units, keys in their own units)."""
        return {
            "problem": self.problem.name, "fidelity": self.problem.fidelity,
            "parameters": {k: {"start": self.start[k], "value": self.values[k],
                               "standard_error": self.standard_errors[k],
                               "interval_95": list(self.intervals[k]),
                               "bounds": list(self.bounds[k]),
                               "at_bound": k in self.at_bound} for k in self.keys},
            "correlation": self.correlation.tolist(),
            "runs": [{"data": r.label, "values": r.values,
                      "samples": len(r.record), "fitted_samples": int(r.used.sum()),
                      "phase_ends": list(r.phase_ends),
                      "rms": {c: r.rms(c) for c in r.residuals},
                      "noise": dict(r.noise), "noise_estimated": dict(r.estimated),
                      "simulation_agreement_sigma": {c: r.agreement(c) for c in r.residuals}}
                     for r in self.runs],
            "chi2": self.chi2, "dof": self.dof, "warnings": self.warnings,
            "solver": self.solver, "ok": self.ok,
        }
