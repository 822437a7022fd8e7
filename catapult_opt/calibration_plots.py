"""Figures of a calibration: each record against the fit, and the residuals."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .calibration_report import CHANNEL_UNITS  # noqa: E402
from .calibration_result import PHASE_ENDS, CalibrationResult, RunFit  # noqa: E402
from .plots import save  # noqa: E402


def _simulated_trace(run: RunFit, channel: str):
    """The re-simulation's channel over its whole time, as measured along the launch."""
    tr = run.trajectory
    rows = tr.aboard | np.array([ph == "braking" for ph in tr.phase])
    t = tr.t[rows]
    values = {"position": tr.start_position - tr.x[rows], "speed": -tr.v[rows],
              "acceleration": -tr.a[rows]}
    return t, values[channel]


def run_figure(run: RunFit, path: Path) -> Path:
    """One record: measured and fitted traces (left), residuals with +-2 sigma (right)."""
    channels = [c for c in CHANNEL_UNITS if c in run.residuals]
    fig, axes = plt.subplots(len(channels), 2, figsize=(11, 2.9 * len(channels) + 0.6),
                             squeeze=False, sharex=True)
    t = run.record.time
    used = run.used
    for row, c in zip(axes, channels):
        unit = CHANNEL_UNITS[c]
        ax, res = row
        ax.plot(t[used], run.record.channels[c][used], ".", ms=2.5, color="C0",
                label="measured (fitted)")
        if (~used).any():
            ax.plot(t[~used], run.record.channels[c][~used], ".", ms=2.5, color="0.6",
                    label="measured, past point (3): not fitted")
        if run.trajectory is not None and not run.trajectory.failure:
            ax.plot(*_simulated_trace(run, c), "-", color="C3", lw=1.2,
                    label="simulation at the fitted values")
        ax.set_ylabel(f"{c} ({unit})")
        res.plot(t[used], run.residuals[c], ".", ms=2.5, color="C0")
        sigma = run.noise[c]
        res.axhspan(-2 * sigma, 2 * sigma, color="C2", alpha=0.15,
                    label=f"+-2 sigma ({sigma:.3g} {unit}, "
                    f"{'estimated' if run.estimated[c] else 'given'})")
        res.axhline(0.0, color="k", lw=0.6)
        res.set_ylabel(f"residual, fit - measured ({unit})")
        for a in row:
            for te in run.phase_ends:
                a.axvline(te, color="k", lw=0.6, ls="--")
            a.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        res.legend(fontsize=7, loc="upper left")
    for a in axes[-1]:
        a.set_xlabel("time t (s) from the pin's release")
    fig.suptitle(f"{run.record.name}: record against the fit (dashed: fitted "
                 f"{', '.join(PHASE_ENDS[:len(run.phase_ends)])})", fontsize=10)
    fig.tight_layout()
    return save(fig, path)


def calibration_figures(result: CalibrationResult, directory: str | Path) -> list[Path]:
    """Write one figure per record; return the files written."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    return [run_figure(run, d / f"calibration_{Path(run.record.name).stem}.png")
            for run in result.runs]
