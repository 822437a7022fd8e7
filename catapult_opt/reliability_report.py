"""The text report and the histograms of a Monte Carlo reliability check."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np

from .reliability import ALL, ReliabilityResult
from .vocabulary import REQUIREMENTS, required_release_speed


def _percent(p: float) -> str:
    return f"{100 * p:.2f} %"


def requirement_label(result: ReliabilityResult, name: str) -> str:
    """``"peak acceleration <= 10 g"``, the requirement in words."""
    if name == ALL:
        return "every requirement"
    r = REQUIREMENTS[name]
    settings = asdict(result.problem.requirements)
    if name == "release_speed":
        return f"release airspeed >= {settings['stall_margin']:g} x v_stall"
    return f"{r.label} {'>=' if r.at_least else '<='} {settings[r.setting]:g} {r.unit}"


def reliability_report(result: ReliabilityResult, worst: int = 5) -> str:
    """The report of `catapult-opt reliability`."""
    p = result.problem
    n = result.samples
    lines = [f"{p.name}  (fidelity: {p.fidelity})", "",
             f"Monte Carlo: {n} launches of the design as given, seed {result.seed}; "
             "inputs scatter as"]
    width = max(len(d.path) for d in p.uncertainty.inputs)
    lines += [f"  {d.path:<{width}}  {d.describe()}" for d in p.uncertainty.inputs]
    level = f"{100 * result.confidence:g} %"
    lines += ["", f"Probability of meeting each requirement ({level} Clopper-Pearson interval)"]
    for name in [*result.margins, ALL]:
        lo, hi = result.interval(name)
        lines.append(f"  {requirement_label(result, name):<36} {result.count(name):>7}/{n:<7} "
                     f"{_percent(result.probability(name)):>9}   [{_percent(lo)}, "
                     f"{_percent(hi)}]")
    valid = result.valid
    failed = [i for i in np.nonzero(valid)[0] if result.failure[i] is not None]
    lines.append(f"  launches that fail: {len(failed)}"
                 + (f" (first: sample {failed[0]}, {result.failure[failed[0]]})"
                    if failed else ""))
    invalid = np.count_nonzero(~valid)
    if invalid:
        first = next(i for i, r in enumerate(result.invalid) if r is not None)
        lines.append(f"  samples outside the inputs' valid ranges: {invalid}, counted as "
                     f"failing every requirement (first: sample {first}: "
                     f"{result.invalid[first]}); a truncated distribution avoids them")
    lines += ["", "Figures over the launches (min / median / max)"]
    rows = (("release speed (ground)", result.figures["release_speed"], "m/s", ".3f"),
            ("release airspeed", result.airspeed(), "m/s", ".3f"),
            ("peak acceleration", result.figures["peak_acceleration_g"], "g", ".3f"),
            ("rail length needed", result.figures["rail_length"], "m", ".4f"))
    for label, values, unit, fmt in rows:
        v = values[valid & np.isfinite(values)]
        if v.size:
            lines.append(f"  {label:<24} {format(v.min(), fmt):>9} / "
                         f"{format(np.median(v), fmt):>9} / {format(v.max(), fmt):>9} {unit}")
    lines += ["", "Worst samples (smallest margin, each scaled by its requirement's size)"]
    units = {d.path: "" if d.unit == "-" else f" {d.unit}" for d in p.uncertainty.inputs}
    for i in result.worst(worst):
        inputs = ", ".join(f"{path} {values[i]:.4g}{units[path]}"
                           for path, values in result.inputs.items())
        if result.failure[i] is not None:
            what = f"FAILS: {result.failure[i]}"
        else:
            what = ", ".join(f"{name} {result.margins[name][i]:+.4g} {REQUIREMENTS[name].unit}"
                             for name in result.margins)
        lines.append(f"  #{i:<6} {inputs}")
        lines.append(f"          margins: {what}")
    b, t = result.batch, result.timing
    engine = "compiled C" if b.get("compiled") else "CasADi's virtual machine (no C compiler)"
    settled = result.settled
    batch = (f"Batch simulation: RK4 step {1e3 * b['step']:g} ms, {engine}, error estimate "
             f"{b['estimated_error']:.1e} (tolerance {b['tolerance']:g}); "
             f"{len(settled['verification'])} launches near a limit simulated again at the "
             f"verification grade, {len(settled['event_driven'])} settled by the event-driven "
             "simulator") if "step" in b else "Batch simulation: none (no sample was valid)"
    lines += ["", batch,
              f"Time: {t['total']:.2f} s (samples {t['samples']:.2f} s, batch "
              f"{t['batch']:.2f} s, event-driven {t['event_driven']:.2f} s)"]
    return "\n".join(lines)


def reliability_figure(result: ReliabilityResult, path: str | Path) -> Path:
    """Histograms of release airspeed, peak acceleration and rail length, limits drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    valid = result.valid & np.array([f is None for f in result.failure], dtype=bool)
    req = result.problem.requirements
    stall = result.stall_speed[valid]
    panels = [
        ("release airspeed (ground speed + headwind), m/s", result.airspeed()[valid],
         # the airspeed needed: the ground speed needed in still air
         required_release_speed(req.stall_margin, stall) if stall.size else np.array([]),
         f"{req.stall_margin:g} x v_stall"),
        ("peak acceleration while the UAV is aboard, g",
         result.figures["peak_acceleration_g"][valid], np.array([req.max_acceleration]),
         f"limit {req.max_acceleration:g} g"),
        ("rail length needed, m", result.figures["rail_length"][valid],
         np.array([] if req.max_rail_length is None else [req.max_rail_length]),
         "limit" if req.max_rail_length is not None else "no limit set"),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, (label, values, limit, limit_label) in zip(axes, panels):
        if values.size:
            ax.hist(values, bins=min(60, max(10, int(np.sqrt(values.size)))), color="C0",
                    alpha=0.8)
        if limit.size:
            lo, hi = float(np.min(limit)), float(np.max(limit))
            if hi > lo:
                ax.axvspan(lo, hi, color="C3", alpha=0.2, label=f"{limit_label} ({lo:.3g}-"
                                                                f"{hi:.3g})")
            ax.axvline(float(np.median(limit)), color="C3", lw=2,
                       label=f"{limit_label}: {float(np.median(limit)):.4g}")
        else:
            ax.plot([], [], " ", label=limit_label)
        ax.set_xlabel(label)
        ax.set_ylabel("launches")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    lo, hi = result.interval()
    fig.suptitle(f"{result.problem.name}: {result.samples} launches, P(every requirement) = "
                 f"{_percent(result.probability())} [{_percent(lo)}, {_percent(hi)}]")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
