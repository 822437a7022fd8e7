"""The ``calibrate`` section of a problem file: what to fit, to which records.

::

    calibrate:
      parameters:                     # the keys to fit, with bounds, in their own units
        catapult.friction: {min: 0.02, max: 0.3}
        cords.force_scale: {min: 0.7, max: 1.3}
      runs:                           # each record and that run's own values
        run_175kg.csv: {uav.mass: 175.0}
        run_120kg.csv: {uav.mass: 120.0, catapult.release_position: -0.6}
      noise: {position: 0.002}        # m; the others estimated from the residuals

This module knows the schema but not `problem`, so that the problem loader
can check the section with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import excerpt
from .schema import _did_you_mean
from .settings import FitSettings
from .sweep_grid import sweepable_paths

#: sections whose keys are settings, not the launcher's: never fitted or set per run
NOT_HARDWARE = ("calibrate.", "optimise.", "simulation.", "requirements.", "sweep.")
#: the channels a launch record may carry, with their SI units
CHANNELS = {"position": "m", "speed": "m/s", "acceleration": "m/s^2"}


@dataclass(frozen=True)
class Run:
    """One launch record and the values of its run.

    Attributes
    ----------
    data : str
        The record's file, as written (relative to the problem file).
    values : dict
        Problem-file path -> value in the key's unit, for this run only.
    """

    data: str
    values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class CalibrationSection:
    """The validated ``calibrate`` section.

    Attributes
    ----------
    parameters : dict
        Path -> ``(min, max)`` in the key's own unit, in the order given.
    runs : tuple of Run
        The records named in the file (``--data`` may name others).
    noise : dict
        Channel -> standard deviation in SI units, for the channels given.
    settings : FitSettings
        Numerics of the fit.
    """

    parameters: dict
    runs: tuple
    noise: dict
    settings: FitSettings = field(default_factory=FitSettings)

    def run_for(self, name: str) -> Run | None:
        """The run whose record has this file name (the last path component)."""
        from pathlib import PurePath

        wanted = PurePath(name).name
        return next((r for r in self.runs if PurePath(r.data).name == wanted), None)


def hardware_paths() -> dict:
    """Numeric keys of the launcher itself: what a fit may vary or a run may set."""
    return {p: s for p, s in sweepable_paths().items() if not p.startswith(NOT_HARDWARE)}


def parse(section: dict, values: dict, errors: list[str]) -> CalibrationSection | None:
    """The section from validated problem ``values``; each fault appended to ``errors``."""
    keys = hardware_paths()
    parameters = _parameters(section["parameters"], keys, values, errors)
    runs = _runs(section["runs"], keys, parameters or {}, errors)
    noise = {k: float(v) for k, v in (section["noise"] or {}).items() if v is not None}
    settings = FitSettings(max_step=float(section["max_step"]),
                           correlation_limit=float(section["correlation_limit"]))
    if parameters is None or runs is None:
        return None
    return CalibrationSection(parameters, runs, noise, settings)


def _parameters(spec, keys: dict, values: dict, errors: list[str]) -> dict | None:
    where = "calibrate.parameters"
    if not isinstance(spec, dict) or not spec:
        errors.append(f"{where} = {excerpt(spec)}: expected at least one key to fit, as "
                      "<path>: {min: .., max: ..}, e.g. catapult.friction: {min: 0.02, "
                      "max: 0.3}")
        return None
    out, ok = {}, True
    for path, bounds in spec.items():
        here = f"{where}.{path}"
        path = str(path)
        if path not in keys:
            hint = _did_you_mean(path, keys)
            errors.append(f"{here}: not a numeric key of the launcher{hint} (e.g. "
                          "catapult.friction, cords.force_scale, uav.drag_coefficient)")
            ok = False
            continue
        leaf = keys[path]
        if leaf.integer:
            errors.append(f"{here}: an integer key cannot be fitted; give its value")
            ok = False
            continue
        if not isinstance(bounds, dict) or set(bounds) != {"min", "max"}:
            errors.append(f"{here} = {excerpt(bounds)}: expected {{min: .., max: ..}} "
                          f"({leaf.unit})")
            ok = False
            continue
        bad = [side for side in ("min", "max") if leaf.check(bounds[side])]
        for side in bad:
            errors.append(f"{here}.{side} = {excerpt(bounds[side])}: {leaf.check(bounds[side])}")
        if bad:
            ok = False
            continue
        lo, hi = float(bounds["min"]), float(bounds["max"])
        if not lo < hi:
            errors.append(f"{here}: min = {lo!r} is not below max = {hi!r}")
            ok = False
            continue
        group, key = path.split(".")
        given = values[group][key]
        if given is None:
            errors.append(f"{here}: {path} has no value to start the fit from; give it")
            ok = False
        elif not lo <= given <= hi:
            errors.append(f"{here}: the bounds [{lo:g}, {hi:g}] exclude the value given, "
                          f"{path} = {excerpt(given)} ({leaf.unit}), the fit's first guess")
            ok = False
        out[path] = (lo, hi)
    return out if ok else None


def _runs(spec, keys: dict, parameters: dict, errors: list[str]) -> tuple | None:
    where = "calibrate.runs"
    if spec is None:
        return ()
    if not isinstance(spec, dict):
        errors.append(f"{where} = {excerpt(spec)}: expected a mapping of record file -> "
                      "{path: value} (the run's own values, {} for none)")
        return None
    runs, ok = [], True
    for name, changes in spec.items():
        here = f"{where}.{name}"
        if not isinstance(name, str) or not name.strip():
            errors.append(f"{here}: expected the record's file name")
            ok = False
            continue
        changes = {} if changes is None else changes
        if not isinstance(changes, dict):
            errors.append(f"{here} = {excerpt(changes)}: expected {{path: value, ...}}, the run's "
                          "own values ({} for none)")
            ok = False
            continue
        for path, value in changes.items():
            path = str(path)
            if path not in keys:
                hint = _did_you_mean(path, keys)
                errors.append(f"{here}.{path}: not a numeric key of the launcher{hint}")
                ok = False
            elif path in parameters:
                errors.append(f"{here}.{path}: fitted (calibrate.parameters), so it cannot "
                              "take a value of its own in one run")
                ok = False
            else:
                message = keys[path].check(value)
                if message:
                    errors.append(f"{here}.{path} = {excerpt(value)}: {message}")
                    ok = False
        runs.append(Run(name, dict(changes)))
    return tuple(runs) if ok else None
