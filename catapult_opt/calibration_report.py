"""The text report of a calibration (`catapult-opt calibrate`)."""

from __future__ import annotations

import math
import textwrap

from .calibration_result import PHASE_ENDS, CalibrationResult
from .schema import leaf_spec

CHANNEL_UNITS = {"position": "m", "speed": "m/s", "acceleration": "m/s^2"}


def _g(value: float, spec: str = ".6g") -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) \
        else format(value, spec)


def _rms_cell(run, channel: str) -> str:
    if channel not in run.residuals:
        return "-"
    how = "est." if run.estimated[channel] else "given"
    return f"{run.rms(channel):.4g} (sigma {run.noise[channel]:.3g} {how})"


def calibration_report(result: CalibrationResult) -> str:
    """Fitted values and intervals, correlations, residuals per run and channel, warnings."""
    problem = result.problem
    lines = [f"{problem.name}  (fidelity: {problem.fidelity})", "",
             f"Calibrated from {len(result.runs)} launch record(s):"]
    for run in result.runs:
        own = ", ".join(f"{k} = {v:g}" for k, v in run.values.items()) or "the problem's values"
        lines.append(f"  {run.label}: {len(run.record)} samples, "
                     f"{', '.join(run.record.channels)}; {own}")
    estimated = any(any(r.estimated.values()) for r in result.runs)
    lines += ["", "Fitted values with 95 % confidence intervals (Gauss-Newton covariance"
                  + (", noise estimated from the residuals)" if estimated else
                     ", noise as given)"),
              f"  {'key':<27} {'unit':<6} {'start':>10} {'fitted':>12} {'std. error':>11}  "
              "95 % interval"]
    for key in result.keys:
        lo, hi = result.intervals[key]
        se = result.standard_errors[key]
        interval = (f"[{_g(lo)}, {_g(hi)}]" if not math.isnan(se) else
                    "none: at a bound" if key in result.at_bound else "n/a")
        lines.append(f"  {key:<27} {leaf_spec(key).unit:<6} {_g(result.start[key]):>10} "
                     f"{_g(result.values[key], '.6g'):>12} {_g(se, '.3g'):>11}  {interval}")
    if len(result.keys) > 1:
        lines += ["", "Correlation of the fitted values"]
        width = max(len(k) for k in result.keys)
        lines.append(f"  {'':<{width}} " + " ".join(f"{i + 1:>7}" for i in
                                                     range(len(result.keys))))
        for i, key in enumerate(result.keys):
            row = " ".join(f"{_g(c, '+.3f'):>7}" for c in result.correlation[i])
            lines.append(f"  {key:<{width}} {row}   ({i + 1})")
    channels = [c for c in CHANNEL_UNITS if any(c in r.residuals for r in result.runs)]
    lines += ["", "Residuals (fit - measured), RMS per run and channel; the noise sigma of "
                  "each (est.: estimated, given: from calibrate.noise)"]
    head = "".join(f"  {f'{c} ({CHANNEL_UNITS[c]})':>30}" for c in channels)
    lines.append(f"  {'record':<18} {'samples':>7}{head}")
    for run in result.runs:
        cells = "".join(f"  {_rms_cell(run, c):>30}" for c in channels)
        lines.append(f"  {run.record.name:<18} {int(run.used.sum()):>7}{cells}")
    lines += ["", "Fitted phase ends and the event-driven re-simulation at the fitted values"]
    for run in result.runs:
        ends = ", ".join(f"{name} {t:.5f} s" for name, t in zip(PHASE_ENDS, run.phase_ends))
        worst = max((run.agreement(c) for c in run.residuals), default=float("nan"))
        lines.append(f"  {run.record.name:<18} {ends}; simulation within "
                     f"{_g(worst, '.2g')} sigma of the fit")
    lines.append(f"  chi^2 = {result.chi2:.6g} over {result.dof} degrees of freedom "
                 f"({result.chi2 / max(result.dof, 1):.4g} per degree)")
    if result.warnings:
        lines += ["", "Warnings"] + [textwrap.fill(w, 96, initial_indent="  ",
                                                   subsequent_indent="    ")
                                     for w in result.warnings]
    s = result.solver
    lines += ["", f"Solver: {s['solves']} IPOPT solves (Gauss-Newton Hessian), "
                  f"{s['iterations']} iterations, {s['time']:.3f} s (NLP build "
                  f"{s['build_time']:.3f} s); {s['status']}"]
    return "\n".join(lines)
