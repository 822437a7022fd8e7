"""Sweep grids: the axes of a parameter sweep and the order its points are solved in.

An axis is a problem-file key (a dotted path, ``uav.mass``) and the values it
takes, in the key's own unit.  The grid is the full factorial of its axes,
ordered boustrophedon (serpentine): consecutive points differ by one step of
one axis, so each point can be warm-started from the one before it.

This module knows the schema but not `problem`, so the problem loader can
check a file's ``sweep`` section with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import GridError, excerpt
from .limits import MAX_SWEEP_POINTS
from .schema import SCHEMA, Number, Section, _did_you_mean, walk

RANGE_FORM = "PATH=START:STOP:COUNT (COUNT values from START to STOP) or PATH=V1,V2,..."
#: the forms of an axis's values, in Python and in a problem file
VALUES_FORM = ("'START:STOP:COUNT' (COUNT values from START to STOP), 'V1,V2,...', or "
               "numbers (a list, a numpy array, a range, a pandas Series)")


@dataclass(frozen=True)
class Axis:
    """One swept key.

    Attributes
    ----------
    path : str
        Dotted problem-file path, e.g. ``"uav.mass"``.
    values : tuple of float (or int for integer keys)
        The values it takes, in the key's unit (see `unit`), in the order given.
    unit : str
        The key's unit from the schema.
    """

    path: str
    values: tuple
    unit: str


def sweepable_paths() -> dict[str, Number]:
    """Every numeric problem-file key a sweep can vary, with its schema entry."""
    return {path: spec for path, spec in walk(SCHEMA)
            if isinstance(spec, Number) and not path.startswith("sweep.")}


def leaf(path: str) -> Number:
    """The schema entry of a sweepable ``path``; `GridError` naming it otherwise."""
    paths = sweepable_paths()
    if path in paths:
        return paths[path]
    node, known = SCHEMA, True
    for key in path.split("."):
        if not isinstance(node, Section) or key not in node.keys:
            known = False
            break
        node = node.keys[key]
    if known:
        raise GridError(f"{path}: not a numeric key, so it cannot be swept")
    hint = _did_you_mean(path, paths)
    raise GridError(f"{path}: no such key in a problem file{hint} (numeric keys: "
                    f"{', '.join(paths)})")


def _number(text: str, path: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise GridError(f"{path}: {excerpt(text.strip())} is not a number; expected "
                        f"{VALUES_FORM}") from None
    if not math.isfinite(value):
        raise GridError(f"{path}: {excerpt(text.strip())} is not a finite number")
    return value


def axis(path: str, spec) -> Axis:
    """An axis from ``"START:STOP:COUNT"``, ``"V1,V2,..."``, a number or numbers.

    Numbers may come as a list or tuple, a numpy array (0-d too), a range or
    a pandas Series (`arguments.plain`).  Every value is checked against the
    key's range in the schema.
    """
    from .arguments import describe, plain

    if not isinstance(path, str):
        raise GridError(f"vary: the key {describe(path)} is not a dotted problem-file path "
                        "(text, such as 'uav.mass')")
    path = path.strip()
    entry = leaf(path)
    spec = plain(spec)
    if isinstance(spec, str) and ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise GridError(f"{path}: {excerpt(spec)} is not START:STOP:COUNT")
        start, stop = _number(parts[0], path), _number(parts[1], path)
        count = _number(parts[2], path)
        if count != int(count) or not 1 <= count <= MAX_SWEEP_POINTS:
            raise GridError(f"{path}: count {excerpt(parts[2].strip())} in {excerpt(spec)} is "
                            f"not an integer in [1, {MAX_SWEEP_POINTS}] (the most points a "
                            "sweep may have)")
        count = int(count)
        values = [start] if count == 1 else [start + (stop - start) * i / (count - 1)
                                              for i in range(count)]
    elif isinstance(spec, str):
        values = [_number(v, path) for v in spec.split(",") if v.strip()]
    elif isinstance(spec, (list, tuple)):
        values = []
        for v in spec:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise GridError(f"{path}: {excerpt(v)} is not a number; expected "
                                f"{VALUES_FORM}")
            values.append(_number(str(v), path))
    elif isinstance(spec, (int, float)) and not isinstance(spec, bool):
        values = [_number(str(spec), path)]
    else:
        raise GridError(f"{path} = {excerpt(spec)}: expected {VALUES_FORM}")
    if not values:
        raise GridError(f"{path}: no values given; expected {VALUES_FORM}")
    if len(values) > MAX_SWEEP_POINTS:
        raise GridError(f"{path}: {len(values)} values, more than the {MAX_SWEEP_POINTS} "
                        "points a sweep may have")
    if entry.integer:
        bad = [v for v in values if v != round(v)]
        if bad:
            raise GridError(f"{path} = {excerpt(bad[0])}: expected an integer (it counts "
                            f"{entry.doc.rstrip('.')})")
        values = [int(round(v)) for v in values]
    for v in values:
        message = entry.check(v)
        if message:
            raise GridError(f"{path} = {excerpt(v)}: {message}")
    if len(set(values)) != len(values):
        raise GridError(f"{path}: a value is repeated in {excerpt(spec)}")
    return Axis(path, tuple(values), entry.unit)


def parse_vary(text: str) -> Axis:
    """An axis from the command line's ``--vary PATH=SPEC``."""
    if "=" not in text:
        raise GridError(f"{excerpt(text)}: expected {RANGE_FORM}, e.g. uav.mass=120:190:36")
    path, spec = text.split("=", 1)
    if not path.strip():
        raise GridError(f"{excerpt(text)}: no key before '='; expected {RANGE_FORM}")
    return axis(path, spec)


def check_size(axes: list[Axis]) -> None:
    """`GridError` if the full factorial of ``axes`` has more than `MAX_SWEEP_POINTS` points."""
    size = math.prod(len(a.values) for a in axes)
    if size > MAX_SWEEP_POINTS:
        counts = " x ".join(f"{len(a.values)} ({a.path})" for a in axes)
        raise GridError(f"{', '.join(a.path for a in axes)}: the grid has {counts} = {size} "
                        f"points, more than the {MAX_SWEEP_POINTS} a sweep may have (each "
                        "is checked before the first solve and solved in 10-50 ms)")


def serpentine(axes: list[Axis]) -> list[dict]:
    """Every point of the full-factorial grid, in boustrophedon order.

    The first axis varies slowest.  Every other pass through the inner axes
    runs backwards, so consecutive points differ by one step of one axis.
    """
    check_size(axes)
    if not axes:
        return [{}]
    inner = serpentine(axes[1:])
    points = []
    for i, value in enumerate(axes[0].values):
        for rest in (inner if i % 2 == 0 else inner[::-1]):
            points.append({axes[0].path: value, **rest})
    return points


def axes_of(vary: dict) -> list[Axis]:
    """Axes from a mapping ``path -> values or spec`` (see `axis`)."""
    axes = [spec if isinstance(spec, Axis) else axis(path, spec) for path, spec in vary.items()]
    if not axes:
        raise GridError("nothing to vary; give at least one key and its values")
    return axes
