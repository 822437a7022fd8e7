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

Along a straight run the same extrapolation, from the last few points where
they were solved exactly, also predicts the two frontier solves' relaxed
cord counts and each count's objective, each with an error estimate (the
difference between the quadratic and the linear extrapolation).  Where no
integer lies within `SAFETY` errors of either frontier and the best count
is ahead of every other by more than `SAFETY` errors of both, the count set
is certified (`Certificate`) and only the best count is solved; the
optimiser falls back to the exact search whenever that solve does not land
within the predicted band.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .optimiser import CountResult, OptimisationResult, Search
from .transcription import Solution

#: degree of the extrapolating polynomial (2: quadratic through the last three points)
DEGREE = 2
#: multipliers above this size (in the NLP's scaling) mark an active constraint or bound
ACTIVE = 1e-6
#: the next step may be at most this many times the last one
MAX_RATIO = 2.0
#: a certified prediction must hold by this many times its error estimate
SAFETY = 10.0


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
        structure=a.structure, grid=a.grid, objective_scale=a.objective_scale,
        count_bounds=a.count_bounds)
    return dataclasses.replace(last, search=search)


# -- certified count sets ------------------------------------------------------------
@dataclass(frozen=True)
class Estimate:
    """A predicted value and the size of its error."""

    value: float
    error: float

    def within(self, lo: float, hi: float) -> bool:
        """The whole band value +- SAFETY error lies in [lo, hi]."""
        return lo <= self.value - SAFETY * self.error and self.value + SAFETY * self.error <= hi


@dataclass(frozen=True)
class Certificate:
    """What the next point's exact count search would find, predicted.

    Attributes
    ----------
    ends : dict
        Frontier sense (+1: fewest cords, -1: most) -> `Estimate` of its relaxed
        count, or the string ``"bound"`` when it sits on the count's bound.
    objectives : dict
        Cord count -> `Estimate` of its optimal objective.
    """

    ends: dict
    objectives: dict


def extrapolate(samples: list[tuple[float, float]], at: float) -> Estimate | None:
    """The value at ``at`` from the last exact ``(t, value)`` samples (two or three)."""
    if len(samples) < 2:
        return None
    (t0, v0), (t1, v1) = samples[-2:]
    linear = v1 + (v1 - v0) / (t1 - t0) * (at - t1)
    if len(samples) < 3:  # no curvature known: the whole last change as the error
        return Estimate(linear, abs(linear - v1))
    t = [t for t, _ in samples[-3:]]
    quadratic = float(_weights(t, at) @ np.array([v for _, v in samples[-3:]]))
    return Estimate(quadratic, abs(quadratic - linear))


@dataclass
class SweepMemory:
    """A sweep run's recent results: warm starts, and the exact samples for certificates.

    ``history`` holds the last converged results (for the warm start);
    ``exact`` the exactly solved quantities along the current straight line,
    each its own last few samples: the frontier ends (solved at some points
    only) and each count's objective.
    """

    history: list = field(default_factory=list)
    exact: dict = field(default_factory=dict)
    line: list = field(default_factory=list)

    def record(self, values: dict, result: OptimisationResult) -> None:
        """Keep a converged result (feasible, or infeasible and confirmed)."""
        self.history = [*self.history[-DEGREE:], (values, result)]
        search = result.search
        if search is None or not result.feasible or search.structure is None:
            self.exact, self.line = {}, []
            return
        if _line_position([*self.line[-1:], values]) is None or \
                _line_position([*self.line[-2:], values]) is None:
            self.exact, self.line = {}, []  # a turn of the serpentine: a new line
        self.line = [*self.line[-1:], values]
        quantities = {("count", r.count): result.problem.optimisation.value(r.solution.figures)
                      for r in search.counts if r.feasible and r.solution is not None}
        if not search.certified:
            for sense, sol in search.frontier.items():
                quantities[("end", sense)] = _frontier_end(search, sol)
        for key, value in quantities.items():
            self.exact[key] = [*self.exact.get(key, [])[-DEGREE:], (values, value)]

    def warm_start(self, values: dict) -> OptimisationResult | None:
        """The last result moved on along the sweep, carrying a certificate where one holds."""
        if not self.history:
            return None
        start = self.history[-1][1]
        for k in range(len(self.history), 1, -1):  # the longest run on one line
            t = positions_on_line([v for v, _ in self.history[-k:]], values)
            if t is not None:
                start = predicted([r for _, r in self.history[-k:]], t[:-1], t[-1])
                break
        certificate = self._certificate(values)
        if certificate is not None and start.search is not None:
            search = dataclasses.replace(start.search, certificate=certificate)
            start = dataclasses.replace(start, search=search)
        return start

    def _certificate(self, values: dict) -> Certificate | None:
        if not self.exact or _line_position([*self.line, values]) is None:
            return None
        key = next(k for k in values if values[k] != self.line[-1].get(k))
        at = float(values[key])
        series = {q: [(float(v[key]), x) for v, x in samples]
                  for q, samples in self.exact.items()}
        ends = {}
        for sense in (1, -1):
            samples = series.get(("end", sense), [])
            if len(samples) >= 2 and all(x == "bound" for _, x in samples[-2:]):
                ends[sense] = "bound"
            else:
                ends[sense] = extrapolate([(t, x) for t, x in samples if x != "bound"], at)
        objectives = {q[1]: extrapolate(samples, at) for q, samples in series.items()
                      if q[0] == "count"}
        return Certificate(ends, {n: e for n, e in objectives.items() if e is not None})


def _frontier_end(search: Search, sol: Solution):
    """The relaxed count of a frontier solve, or "bound" when it sits on a count bound."""
    j = search.structure.free.index("cord_count")
    count = float(sol.nlp.block(sol.w, "design")[j] * sol.parameters["scale.cord_count"])
    if any(abs(count - b) <= 1e-7 * b for b in search.count_bounds):
        return "bound"
    return count


def _line_position(points: list[dict]) -> list[float] | None:
    """The values of the one key in which every point differs, monotone; else None."""
    if len(points) < 2:
        return None
    changed = {k for a, b in zip(points, points[1:]) for k in a if a[k] != b.get(k)}
    if len(changed) != 1:
        return None
    key = changed.pop()
    t = [float(p[key]) for p in points]
    steps = np.diff(t)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        return None
    return t
