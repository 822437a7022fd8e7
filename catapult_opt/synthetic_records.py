"""Synthetic launch records: the simulator's launch, sampled and given noise.

For examples and tests of a calibration (known true values), and to plan
launch tests: how well would runs like these determine the parameters?
The launch is simulated by the event-driven simulator (`simulation`) up to
the farthest point (3); each sample is the simulated state at its time
(cubic Hermite between the simulation's outputs, the acceleration from the
right-hand side at that state) plus Gaussian noise.
"""

from __future__ import annotations

import numpy as np

from .calibration_nlp import channel_values
from .calibration_result import PHASE_ENDS
from .dynamics import Params, parameter_values, start_position
from .files import write_atomic
from .phases import LAUNCH_SEQUENCE
from .problem import Problem
from .records import CHANNELS, UNITS, LaunchRecord
from .sampling import trace
from .simulation import Simulator


def synthetic_record(problem: Problem, rate: float, noise: dict, seed: int,
                     until: float | str | None = None, source: str = "synthetic.csv",
                     simulator: Simulator | None = None) -> LaunchRecord:
    """A record of ``problem``'s launch.

    Parameters
    ----------
    problem : Problem
        The launch, with the true values.
    rate : float
        Samples per second, from t = 0.
    noise : dict
        Channel -> standard deviation (SI units) of its Gaussian noise; the
        record carries these channels.
    seed : int
        Of numpy's default generator.
    until : float or str, optional
        s, the last sample's time at most, or the event the record ends at
        (``"position (1)"``, ``"release"``); default: the farthest point (3).
    """
    simulator = simulator or Simulator(problem.fidelity, problem.simulation)
    p = parameter_values(problem.launcher)
    trajectory = simulator.run(p, until="farthest")
    if trajectory.failure:
        raise ValueError(f"the launch fails: {trajectory.failure}")
    ends = [trajectory.event(kind)["t"] for kind in PHASE_ENDS]
    if isinstance(until, str):
        until = ends[PHASE_ENDS.index(until)]
    end = ends[-1] if until is None else min(until, ends[-1])
    t = np.arange(0.0, end, 1.0 / rate)
    phase = np.searchsorted(ends, t, side="right")
    x, v, a = (np.empty(t.size) for _ in range(3))
    for k, segment in enumerate(LAUNCH_SEQUENCE):
        rows = phase == k
        if rows.any():
            x[rows], v[rows] = trace(trajectory, segment.phase, t[rows])
            a[rows] = simulator.dynamics.rhs_at(segment.mode, np.vstack([x[rows], v[rows]]),
                                                p)[1]
    x0 = float(start_position(Params(p), problem.fidelity))
    exact = channel_values(x, v, a, x0)
    rng = np.random.default_rng(seed)
    channels = {c: exact[c] + rng.normal(0.0, noise[c], t.size) for c in CHANNELS
                if c in noise}
    units = {"time": "s", **{c: next(iter(UNITS[c])) for c in channels}}
    return LaunchRecord(source, t, channels, np.arange(2, t.size + 2), units)


def write_record(record: LaunchRecord, path, header: str = "", units: dict | None = None
                 ) -> None:
    """Write a record as CSV, each channel in ``units`` (default SI), atomically."""
    units = {**{c: next(iter(UNITS[c])) for c in record.channels}, **(units or {})}
    names = ["time", *record.channels]
    lines = [f"# {line}" for line in header.splitlines()]
    lines.append(",".join(["time_s"] + [f"{c}_{units[c]}" for c in record.channels]))
    columns = [record.time] + [record.channels[c] / UNITS[c][units[c]]
                               for c in names[1:]]
    lines += [",".join(f"{value:.6f}" for value in row) for row in zip(*columns)]
    write_atomic(path, "\n".join(lines) + "\n")
