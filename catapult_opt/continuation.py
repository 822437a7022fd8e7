"""Warm starts along a sweep: a polynomial predictor for the next point's solves.

Along one axis of a sweep the optimum moves smoothly as long as the set of
active constraints stays the same.  Each solve of the next point (the two
frontier solves and every cord count) is then started not from the last
point's solution but from the polynomial through the last few (up to
`DEGREE` + 1) solutions of the same solve, extrapolated one step on: primal
and dual values alike.  The guess is off by a term of order DEGREE + 1 in
the step, so IPOPT needs fewer iterations to converge.  Only solutions with
the active set of the last one take part: a curve through a change of active
set points the wrong way; with one such solution the last is used as it is.

Only where IPOPT starts differs; what it converges to is checked as before
(the feasibility test on the slacks and the re-simulation of the optimum).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .optimiser import CountResult, OptimisationResult, Search
from .transcription import Solution

#: degree of the extrapolating polynomial (2: quadratic through the last three points)
DEGREE = 2
#: multipliers above this size (in the NLP's scaling) mark an active constraint or bound
ACTIVE = 1e-6
#: the next step may be at most this many times the last one
MAX_RATIO = 2.0


def positions_on_line(points: list[dict], next_: dict) -> list[float] | None:
    """Where ``points`` (sweep points, path -> value, oldest first) lie along one key.

    Returns the values of the one key in which they and ``next_`` differ, or
    None unless all of them differ in that key alone and move the same way,
    the step to ``next_`` at most `MAX_RATIO` times the last.
    """
    if len(points) < 2:
        return None
    chain = [*points, next_]
    changed = {k for a, b in zip(chain, chain[1:]) for k in a if a[k] != b.get(k)}
    if len(changed) != 1:
        return None
    key = changed.pop()
    t = [float(p[key]) for p in chain]
    steps = np.diff(t)
    if not (np.all(steps > 0) or np.all(steps < 0)) or abs(steps[-1]) > MAX_RATIO * abs(
            steps[-2]):
        return None
    return t


def _active(sol: Solution) -> np.ndarray:
    return np.concatenate([np.sign(sol.lam_x) * (np.abs(sol.lam_x) > ACTIVE),
                           np.sign(sol.lam_g) * (np.abs(sol.lam_g) > ACTIVE)])


def _weights(t: list[float], at: float) -> np.ndarray:
    """Lagrange weights: the polynomial through values at ``t``, evaluated at ``at``."""
    return np.array([np.prod([(at - tj) / (ti - tj) for j, tj in enumerate(t) if j != i])
                     for i, ti in enumerate(t)])


def _extrapolated(chain: list[Solution | None], t: list[float], at: float) -> Solution | None:
    """The newest solution of ``chain`` (newest first) moved on to ``at``, where safe."""
    last = chain[0]
    if last is None or not last.success:
        return last
    use = [last]
    for sol in chain[1:DEGREE + 1]:
        if sol is None or not sol.success or not np.array_equal(_active(sol), _active(last)):
            break
        use.append(sol)
    if len(use) == 1:
        return last
    c = _weights(t[:len(use)], at)

    def combine(name: str) -> np.ndarray:
        return sum(ci * getattr(s, name) for ci, s in zip(c, use))

    return dataclasses.replace(last, w=combine("w"), lam_x=combine("lam_x"),
                               lam_g=combine("lam_g"), _figures=None, start=None)


def predicted(history: list[OptimisationResult], t: list[float], at: float
              ) -> OptimisationResult:
    """A warm start for the next sweep point from the results of the last ones.

    Parameters
    ----------
    history : list of OptimisationResult
        The last converged results, oldest first.
    t : list of float
        Their positions along the swept key.
    at : float
        The next point's position.

    Each solve of the newest result's search is extrapolated from the same
    solve of the earlier ones (same NLP and grid); everything else is the
    newest result's.
    """
    last = history[-1]
    newest_first = [r.search for r in reversed(history)]
    if any(s is None or s.structure != last.search.structure or s.grid != last.search.grid
           for s in newest_first):
        return last
    times = list(reversed(t))
    counts = [{r.count: r.solution for r in s.counts} for s in newest_first]
    a = newest_first[0]
    search = Search(
        _extrapolated([s.relaxed for s in newest_first], times, at),
        [CountResult(r.count, _extrapolated([c.get(r.count) for c in counts], times, at),
                     r.feasible) for r in a.counts],
        frontier={k: _extrapolated([s.frontier.get(k) for s in newest_first], times, at)
                  for k in a.frontier},
        structure=a.structure, grid=a.grid, objective_scale=a.objective_scale)
    return dataclasses.replace(last, search=search)
