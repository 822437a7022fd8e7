"""A simulated launch sampled at given times, within one phase."""

from __future__ import annotations

import numpy as np

from .simulation import Trajectory


def trace(trajectory: Trajectory, phase: str, times: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """x and v of one phase of a simulation at ``times``: cubic Hermite, x' = v, v' = a.

    Outside the phase's samples the end cubic is continued (a sample a hair
    past the phase's simulated end).
    """
    rows = [j for j, ph in enumerate(trajectory.phase) if ph == phase]
    if len(rows) < 2:  # the simulation does not reach this phase: hold its last state
        j = rows[-1] if rows else len(trajectory.t) - 1
        return (np.full(len(times), trajectory.x[j]), np.full(len(times), trajectory.v[j]))
    t, keep = np.unique(trajectory.t[rows], return_index=True)
    rows = np.asarray(rows)[keep]
    x, v, a = trajectory.x[rows], trajectory.v[rows], trajectory.a[rows]
    i = np.clip(np.searchsorted(t, times) - 1, 0, len(t) - 2)
    h = t[i + 1] - t[i]
    s = (times - t[i]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    xs = h00 * x[i] + h10 * h * v[i] + h01 * x[i + 1] + h11 * h * v[i + 1]
    vs = h00 * v[i] + h10 * h * a[i] + h01 * v[i + 1] + h11 * h * a[i + 1]
    return xs, vs
