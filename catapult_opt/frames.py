"""Tables for pandas and xarray: a sweep's table and a launch's time history.

pandas and xarray are optional (``pip install 'catapult-opt[pandas]'``);
each function imports its library when called and says how to install it
when it is missing.  Units go in ``DataFrame.attrs["units"]`` (column ->
unit) and in each xarray variable's ``attrs["units"]``.
"""

from __future__ import annotations

import importlib

import numpy as np

from .dynamics import FORCES

#: columns blanked (NaN) for a point without a verified optimum: what it did
#: achieve is not a design that works (`SweepResult.rows` keep them)
UNVERIFIED = ("objective", "rail_length", "release_speed", "peak_acceleration_g")
INSTALL = "pip install 'catapult-opt[pandas]'"


def require(name: str):
    """Import ``name`` (pandas, xarray), or say how to install it."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise ImportError(f"this needs {name}, which is not installed: {INSTALL}") from None


def grid_order(result) -> list[dict]:
    """The rows of a sweep in grid order: the first axis slowest, each axis's values as given."""
    index = [{v: i for i, v in enumerate(a.values)} for a in result.axes]
    return sorted(result.rows, key=lambda row: tuple(ix[row[a.path]]
                                                     for ix, a in zip(index, result.axes)))


def _masked(result, row: dict, only_verified: bool) -> dict:
    if not only_verified or result.settings.task != "optimise" or row.get("verified"):
        return row
    blank = {c for c in result.columns if c in UNVERIFIED or c.startswith(("margin.", "design."))}
    return {k: (None if k in blank else v) for k, v in row.items()}


def _column(pd, values: list, name: str, kind: str):
    """A pandas column: int64 (Int64 with gaps), float64 with NaN, bool, or text."""
    if kind == "int":
        if any(v is None for v in values):
            return pd.array(values, dtype="Int64")
        return np.asarray(values, dtype=np.int64)
    if kind == "float":
        return np.asarray([np.nan if v is None else v for v in values], dtype=float)
    if kind == "bool":
        return np.asarray(values, dtype=bool)
    return pd.array(values, dtype=object)


def _kinds(result) -> dict:
    from .sweep_table import _BOOLS, _INTS, _TEXT

    kinds = {}
    for c in result.columns:
        axis = next((a for a in result.axes if a.path == c), None)
        if axis is not None:
            kinds[c] = "int" if all(isinstance(v, int) for v in axis.values) else "float"
        else:
            kinds[c] = ("int" if c in _INTS else "bool" if c in _BOOLS
                        else "text" if c in _TEXT else "float")
    return kinds


def sweep_frame(result, only_verified: bool = True):
    """A sweep's table as a pandas DataFrame, in grid order (see `SweepResult.to_pandas`)."""
    pd = require("pandas")
    rows = [_masked(result, row, only_verified) for row in grid_order(result)]
    kinds = _kinds(result)
    frame = pd.DataFrame({c: _column(pd, [row.get(c) for row in rows], c, kinds[c])
                          for c in result.columns})
    frame.attrs.update(_about(result))
    frame.attrs["units"] = {c: result.unit(c) for c in result.columns}
    return frame


def sweep_dataset(result, only_verified: bool = True):
    """A sweep's table as an xarray Dataset, one dimension per swept key."""
    xr = require("xarray")
    require("pandas")
    paths = [a.path for a in result.axes]
    shape = tuple(len(a.values) for a in result.axes)
    index = [{v: i for i, v in enumerate(a.values)} for a in result.axes]
    kinds = _kinds(result)
    rows = [_masked(result, row, only_verified) for row in result.rows]
    where = [tuple(ix[row[a.path]] for ix, a in zip(index, result.axes)) for row in rows]
    variables = {}
    for c in result.columns:
        if c in paths:
            continue
        complete = len(rows) == int(np.prod(shape)) and all(row.get(c) is not None
                                                            for row in rows)
        kind = kinds[c]
        dtype = (float if kind == "float" or (kind == "int" and not complete)
                 else np.int64 if kind == "int" else bool if kind == "bool" and complete
                 else object)
        fill = np.nan if dtype is float else None if dtype is object else 0  # 0: overwritten
        data = np.full(shape, fill, dtype=dtype)
        for at, row in zip(where, rows):
            value = row.get(c)
            data[at] = np.nan if value is None and dtype is float else value
        variables[c] = xr.Variable(paths, data, attrs={"units": result.unit(c)})
    coords = {a.path: xr.Variable(a.path, np.asarray(a.values), attrs={"units": a.unit})
              for a in result.axes}
    return xr.Dataset(variables, coords=coords, attrs=_about(result))


def _about(result) -> dict:
    return {"problem": result.problem.name, "task": result.settings.task,
            "objective": result.objective or ""}


#: the time history's columns and their units
TRAJECTORY_UNITS = {"t": "s", "x": "m", "v": "m/s", "a": "m/s^2", "phase": "-",
                    "aboard": "-", **{f"work.{f}": "J" for f in FORCES}}


def trajectory_frame(trajectory):
    """A launch's time history as a DataFrame: t, x, v, a, phase, aboard, work of each force.

    At an event the sample appears twice, at the end of a phase and at the
    start of the next.  ``attrs``: ``units`` and ``events`` (each event's t, x,
    v, kind and phase).
    """
    pd = require("pandas")
    data = {"t": trajectory.t, "x": trajectory.x, "v": trajectory.v, "a": trajectory.a,
            "phase": pd.array(list(trajectory.phase), dtype=object),
            "aboard": np.asarray(trajectory.aboard, dtype=bool)}
    data.update({f"work.{f}": trajectory.work[:, j] for j, f in enumerate(FORCES)})
    frame = pd.DataFrame(data)
    frame.attrs["units"] = dict(TRAJECTORY_UNITS)
    frame.attrs["events"] = [dict(e) for e in trajectory.events]
    return frame
