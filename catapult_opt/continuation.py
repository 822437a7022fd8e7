"""Warm starts along a sweep: a secant predictor for the next point's solves.

Along one axis of a sweep the optimum moves smoothly as long as the set of
active constraints stays the same.  Each solve of the next point (the two
frontier solves and every cord count) is then started not from the last
point's solution but from the straight line through the last two: the
primal-dual point moved on by the step between them, scaled to the next
step.  The error of that guess is second order in the step, so IPOPT needs
fewer iterations to converge.  Where the active set changed between the two
points, or either solve failed, the last solution is used as it is: a
secant across a change of active set points the wrong way.

Only where IPOPT starts differs; what it converges to is checked as before
(the feasibility test on the slacks and the re-simulation of the optimum).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .optimiser import CountResult, OptimisationResult, Search
from .transcription import Solution

#: multipliers above this size (in the NLP's scaling) mark an active constraint or bound
ACTIVE = 1e-6
#: the next step may be at most this many times the last one
MAX_RATIO = 2.0


def step_ratio(before: dict, last: dict, next_: dict) -> float | None:
    """How far ``next_`` lies beyond ``last`` along the line from ``before``.

    The three are sweep points (path -> value).  Returns the ratio of the
    next step to the last, or None unless the three differ in one and the
    same key, in the same direction, the next step at most `MAX_RATIO`
    times the last.
    """
    changed = [k for k in last if last[k] != before.get(k)]
    if len(changed) != 1 or any(next_.get(k) != last[k] for k in last if k not in changed):
        return None
    key = changed[0]
    ratio = (float(next_[key]) - float(last[key])) / (float(last[key]) - float(before[key]))
    return ratio if 0.0 < ratio <= MAX_RATIO else None


def _active(sol: Solution) -> np.ndarray:
    return np.concatenate([np.sign(sol.lam_x) * (np.abs(sol.lam_x) > ACTIVE),
                           np.sign(sol.lam_g) * (np.abs(sol.lam_g) > ACTIVE)])


def _secant(last: Solution | None, before: Solution | None, ratio: float) -> Solution | None:
    """``last`` moved on by ``ratio`` times its change since ``before``, where that is safe."""
    if (last is None or before is None or not (last.success and before.success)
            or not np.array_equal(_active(last), _active(before))):
        return last
    return dataclasses.replace(last, w=last.w + ratio * (last.w - before.w),
                               lam_x=last.lam_x + ratio * (last.lam_x - before.lam_x),
                               lam_g=last.lam_g + ratio * (last.lam_g - before.lam_g),
                               _figures=None, start=None)


def predicted(last: OptimisationResult, before: OptimisationResult,
              ratio: float) -> OptimisationResult:
    """A warm start for the next sweep point from the results of the last two.

    Each solution of ``last``'s search is extrapolated along its change since
    ``before`` (same NLP, same cord count or frontier, same active set);
    everything else is ``last``'s.  Without two comparable searches, ``last``
    itself is returned.
    """
    a, b = last.search, before.search
    if a is None or b is None or a.structure != b.structure or a.grid != b.grid:
        return last
    counts_before = {r.count: r.solution for r in b.counts}
    search = Search(
        _secant(a.relaxed, b.relaxed, ratio),
        [CountResult(r.count, _secant(r.solution, counts_before.get(r.count), ratio),
                     r.feasible) for r in a.counts],
        frontier={s: _secant(f, b.frontier.get(s), ratio) for s, f in a.frontier.items()},
        structure=a.structure, grid=a.grid, objective_scale=a.objective_scale)
    return dataclasses.replace(last, search=search)
