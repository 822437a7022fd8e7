"""Bungee cords: force-elongation curves with hysteresis, fitted to data.

A cord is stiffer while it is being stretched (the *loading*, upper curve)
than while it contracts (the *unloading*, lower curve).  Each curve is the
paper's model function, eq. (36),

    F1(x1) = a1 x1 + a2 x1^2 + a3 x1^3        (no constant term)

with x1 the absolute elongation of one cord in m and F1 its force in N,
measured on a cord of a given free length (5 m for the paper's Ø30 data).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

SHIPPED_CURVES = ("paper-d30",)


@dataclass(frozen=True)
class CordCurve:
    """One branch of a cord's force-elongation diagram.

    Attributes
    ----------
    a1, a2, a3 : float
        Coefficients of ``a1 x1 + a2 x1^2 + a3 x1^3`` in N/m, N/m^2, N/m^3.
    points : tuple of (float, float)
        The data the curve was fitted to, ``(elongation m, force N)``;
        empty when the coefficients were given directly.
    correlation : float or None
        Pearson correlation of the fit with its data, the paper's eq. (38).
    """

    a1: float
    a2: float
    a3: float
    points: tuple[tuple[float, float], ...] = ()
    correlation: float | None = None

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """``(a1, a2, a3)``."""
        return (self.a1, self.a2, self.a3)

    def force(self, elongation):
        """Force of one cord in N at an absolute elongation in m."""
        x = np.asarray(elongation, dtype=float)
        return self.a1 * x + self.a2 * x**2 + self.a3 * x**3

    @property
    def residuals(self) -> np.ndarray:
        """Force of the fit minus the data, N, at each data point (empty without data)."""
        if not self.points:
            return np.zeros(0)
        x, force = np.array(self.points).T
        return self.force(x) - force

    def work(self, elongation: float) -> float:
        """Work in J stored by one cord stretched from 0 to ``elongation`` m."""
        x = elongation
        return self.a1 * x**2 / 2 + self.a2 * x**3 / 3 + self.a3 * x**4 / 4

    @classmethod
    def fit(cls, points) -> CordCurve:
        """Least-squares fit of the model function to ``(elongation, force)`` points."""
        data = np.asarray(points, dtype=float)
        x, force = data[:, 0], data[:, 1]
        basis = np.column_stack([x, x**2, x**3])
        coefficients, *_ = np.linalg.lstsq(basis, force, rcond=None)
        correlation = float(np.corrcoef(basis @ coefficients, force)[0, 1])
        return cls(*map(float, coefficients), points=tuple(map(tuple, data.tolist())),
                   correlation=correlation)


@dataclass(frozen=True)
class CordModel:
    """A cord type: its loading and unloading curves and where they hold.

    Attributes
    ----------
    name : str
        Shipped name or a label for a user's cord.
    loading : CordCurve
        Upper curve, used while the cord is stretched.
    unloading : CordCurve
        Lower curve, used while the cord contracts.
    reference_length : float
        Free length in m of the cord the curves were measured on.
    max_elongation : float
        Largest elongation in m the curves describe (the data's end).
    """

    name: str
    loading: CordCurve
    unloading: CordCurve
    reference_length: float
    max_elongation: float


def read_table(text: str) -> tuple[dict[str, list[tuple[float, float]]], float]:
    """Parse a cord table: ``curve,elongation_m,force_N`` rows, ``#`` comments.

    A comment ``# free_length_m: 5.0`` gives the measured cord's free length.
    """
    tables: dict[str, list[tuple[float, float]]] = {"loading": [], "unloading": []}
    free_length = None
    rows = []
    for line in text.splitlines():
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            if key.strip() == "free_length_m":
                free_length = float(value)
        elif line.strip():
            rows.append(line)
    for row in csv.DictReader(rows):
        tables[row["curve"]].append((float(row["elongation_m"]), float(row["force_N"])))
    if free_length is None:
        raise ValueError("cord table has no '# free_length_m:' line")
    return tables, free_length


@cache
def shipped_cord(name: str) -> CordModel:
    """The cord model fitted to a data table shipped with catapult_opt (fitted once)."""
    if name not in SHIPPED_CURVES:
        raise KeyError(name)
    text = resources.files("catapult_opt.data").joinpath(f"{name}.csv").read_text("utf-8")
    tables, free_length = read_table(text)
    return from_points(name, tables["loading"], tables["unloading"], free_length)


def from_points(name: str, loading, unloading, reference_length: float) -> CordModel:
    """A cord model fitted to loading and unloading ``(elongation m, force N)`` points."""
    up, down = CordCurve.fit(loading), CordCurve.fit(unloading)
    top = min(max(p[0] for p in up.points), max(p[0] for p in down.points))
    return CordModel(name, up, down, reference_length, top)
