"""A user's cord data: the shipped table format with units, and the checks on any cord data.

A cord file is the format of the shipped ``data/paper-d30.csv``::

    # free_length_m: 5.0
    curve,elongation_m,force_N
    loading,0.09,376.72
    ...
    unloading,0.11,234.41

The header gives the units: the elongation of one cord as ``elongation_m``
(or ``_mm``) in absolute terms, or as ``elongation_fraction`` /
``elongation_percent`` of the free length; the force as ``force_N`` (or
``_kN``).  ``# free_length_m:`` is the free length of the cord measured.

The same checks apply to points given in a problem file.  Errors: a
negative force or elongation, elongations that do not increase along a
curve, a force that falls by more than `DROP_LIMIT` of its peak, fewer than
`MIN_POINTS` points, elongations beyond `PERCENT_SUSPECT` free lengths (they
look like percent), an unloading curve above the loading curve.  Warnings: a
force that falls by less (noise in a load-cell record).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from .cords import CordModel, from_points
from .csv_columns import describe_cell, number, read_table, split_header
from .errors import DataError
from .reader import read_text

#: header unit -> (what the elongation is relative to, factor)
ELONGATION_UNITS = {"m": ("absolute", 1.0), "mm": ("absolute", 1e-3),
                    "fraction": ("free length", 1.0), "percent": ("free length", 0.01),
                    "%": ("free length", 0.01)}
#: header unit -> factor to N
FORCE_UNITS = {"N": 1.0, "kN": 1e3}
#: points per curve the fit needs: three coefficients and a residual
MIN_POINTS = 4
#: elongations beyond this many free lengths are not a bungee cord's: percent, or mm
PERCENT_SUSPECT = 3.0
#: a fall of the force along a curve larger than this fraction of its peak is refused
DROP_LIMIT = 0.02
#: the unloading curve may lie above the loading one by this fraction of the peak (noise)
CROSSING_LIMIT = 0.01
BRANCHES = ("loading", "unloading")


def check_curves(curves: dict, free_length: float, errors: list[str],
                 warnings: list[str]) -> None:
    """Check cord data; append each fault to ``errors`` or ``warnings``.

    Parameters
    ----------
    curves : dict
        ``"loading"`` / ``"unloading"`` -> list of ``(elongation m, force N, where)``,
        ``where`` naming the point for a message (``"line 12"``, ``"point 3"``).
    free_length : float
        m, free length of the cord measured.
    """
    for branch, points in curves.items():
        _check_curve(branch, points, free_length, errors, warnings)
    if len(curves) == 2 and all(len(p) >= 2 for p in curves.values()):
        _check_order(curves["loading"], curves["unloading"], errors)


def _check_curve(branch, points, free_length, errors, warnings) -> None:
    if len(points) < MIN_POINTS:
        errors.append(f"{branch}: {len(points)} point(s); the fit of a1 x + a2 x^2 + a3 x^3 "
                      f"needs at least {MIN_POINTS} (three coefficients and a residual)")
    for x, f, where in points:
        if x < 0:
            errors.append(f"{where}: elongation {x:g} m is negative; give the elongation "
                          "from the free length, >= 0")
        if f < 0:
            errors.append(f"{where}: force {f:g} N is negative; a cord can only pull")
    peak = max((f for _, f, _ in points), default=0.0)
    drops = []
    for (x0, f0, w0), (x1, f1, w1) in zip(points, points[1:]):
        if x1 <= x0:
            errors.append(f"{w1}: elongation {x1:g} m is not above the {x0:g} m of {w0}; "
                          f"the {branch} curve's points must go up in elongation")
        elif f1 < f0:
            drops.append((f0 - f1, w0, w1))
    for fall, w0, w1 in drops:
        text = (f"{w1}: the {branch} force falls by {fall:.4g} N from {w0} "
                f"({fall / peak:.1%} of its peak {peak:.4g} N)")
        if fall > DROP_LIMIT * peak:
            errors.append(text + "; a cord's force grows with its elongation")
        else:
            warnings.append(text + "; read as noise")
    top = max((x for x, _, _ in points), default=0.0)
    if top > PERCENT_SUSPECT * free_length:
        errors.append(f"{branch}: the elongations reach {top:g} m, {top / free_length:.3g} "
                      f"times the free length {free_length:g} m: they look like percent (or "
                      "mm); give metres, or head the column elongation_percent")


def _check_order(loading, unloading, errors) -> None:
    """The unloading curve must not lie above the loading one (a cord gives back less)."""
    lx, lf = np.array([(x, f) for x, f, _ in loading]).T
    ux, uf = np.array([(x, f) for x, f, _ in unloading]).T
    if np.any(np.diff(lx) <= 0) or np.any(np.diff(ux) <= 0):
        return  # reported already
    top = min(lx[-1], ux[-1])
    xs = np.unique(np.concatenate([lx, ux]))
    xs = xs[(xs > 0) & (xs <= top)]
    if not xs.size:
        return
    above = np.interp(xs, ux, uf) - np.interp(xs, lx, lf)
    peak = max(lf.max(), uf.max())
    worst = int(np.argmax(above))
    if above[worst] > CROSSING_LIMIT * peak:
        over = xs[above > CROSSING_LIMIT * peak]
        errors.append(f"the unloading curve lies above the loading curve at elongations "
                      f"{over.min():g}-{over.max():g} m (by up to {above[worst]:.4g} N at "
                      f"{xs[worst]:g} m); a cord gives back less force while it contracts "
                      "than it takes while stretched: are the curves swapped?")


def read_cord_table(text: str, source: str) -> tuple[CordModel, list[str]]:
    """A cord model from a cord file's text, and the warnings about its data.

    Raises
    ------
    DataError
        Naming ``source`` and every line or column at fault.
    """
    table = read_table(text)
    errors: list[str] = []
    free_length = _free_length(table.metadata, errors)
    columns = {}
    for i, cell in enumerate(table.header):
        name, unit = split_header(cell)
        columns.setdefault(name, (i, unit, cell))
    if not table.header_line:
        raise DataError(source, ["no header; expected curve,elongation_m,force_N"])
    for name in ("curve", "elongation", "force"):
        if name not in columns:
            errors.append(f"header: no '{name}' column; expected curve,elongation_m,force_N "
                          f"(got {','.join(table.header)})")
    unknown = [c for c in table.header if split_header(c)[0] not in ("curve", "elongation",
                                                                      "force")]
    if unknown:
        errors.append(f"header: unknown column(s) {', '.join(unknown)}; expected curve, "
                      "elongation_<unit>, force_<unit>")
    relative, scale_x, scale_f = "absolute", 1.0, 1.0
    if "elongation" in columns:
        unit = columns["elongation"][1]
        if unit not in ELONGATION_UNITS:
            errors.append(f"header: column {columns['elongation'][2]!r}: unknown elongation "
                          f"unit {unit!r}; expected elongation_m, elongation_mm, "
                          "elongation_fraction or elongation_percent")
        else:
            relative, scale_x = ELONGATION_UNITS[unit]
    if "force" in columns:
        unit = columns["force"][1]
        if unit not in FORCE_UNITS:
            errors.append(f"header: column {columns['force'][2]!r}: unknown force unit "
                          f"{unit!r}; expected force_N or force_kN")
        else:
            scale_f = FORCE_UNITS[unit]
    if errors or free_length is None:
        raise DataError(source, errors)
    if relative == "free length":
        scale_x *= free_length
    curves = {b: [] for b in BRANCHES}
    ci, xi, fi = columns["curve"][0], columns["elongation"][0], columns["force"][0]
    for line, cells in table.rows:
        where = f"line {line}"
        if len(cells) != len(table.header):
            errors.append(f"{where}: {len(cells)} cells, the header has {len(table.header)}")
            continue
        branch = cells[ci].strip()
        if branch not in curves:
            errors.append(f"{where}, column curve: {branch!r}; expected loading or unloading")
            continue
        x, f = number(cells[xi]), number(cells[fi])
        for value, col in ((x, xi), (f, fi)):
            if value is None:
                errors.append(f"{where}, column {table.header[col].strip()}: "
                              f"{describe_cell(cells[col])}")
        if x is not None and f is not None:
            curves[branch].append((x * scale_x, f * scale_f, where))
    warnings: list[str] = []
    if not errors:
        check_curves(curves, free_length, errors, warnings)
        if relative == "free length":
            top = max(max((x for x, _, _ in c), default=0.0) for c in curves.values())
            if top < 0.03 * free_length and scale_x == 0.01 * free_length:
                warnings.append(f"elongations reach only {100 * top / free_length:.3g} % of "
                                "the free length: do they look like fractions? (head the "
                                "column elongation_fraction)")
    if errors:
        raise DataError(source, errors)
    model = from_points(Path(source).name, *([(x, f) for x, f, _ in curves[b]]
                                             for b in BRANCHES), free_length)
    return model, [f"{Path(source).name}: {w}" for w in warnings]


def _free_length(metadata: dict, errors: list[str]) -> float | None:
    text = metadata.get("free_length_m")
    if text is None:
        errors.append("no '# free_length_m: <m>' line: the free length of the cord measured")
        return None
    value = number(text)
    if value is None or value <= 0:
        errors.append(f"# free_length_m: {text!r}; expected the free length in m (> 0)")
        return None
    return value


@cache
def _cached(path: str, mtime_ns: int) -> tuple[CordModel, tuple[str, ...]]:
    text = read_text(path, "cord table", "CSV text", DataError)
    model, warnings = read_cord_table(text, path)
    return model, tuple(warnings)


def load_cord_file(path: Path) -> tuple[CordModel, tuple[str, ...]]:
    """The cord model of a cord file and its warnings (read and fitted once per version)."""
    try:
        stat = path.stat()
        return _cached(str(path), stat.st_mtime_ns)
    except OSError as err:
        raise DataError(str(path), [f"cannot read the file: {err.strerror}"]) from None
