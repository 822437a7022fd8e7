"""Problem files: YAML in, a validated `Problem` in SI units out.

Every key is checked against `schema.SCHEMA`; all errors in a file are
collected and reported together, each naming the key path, the value and
what is expected.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from . import calibration_section, scenarios
from . import cords as cord_data
from .atmosphere import isa_density
from .cord_files import check_curves, load_cord_file
from .dynamics import CORRECTIONS, corrections_of, fidelity_name
from .errors import DataError, GridError, ProblemError, excerpt
from .hardware import Catapult, CordSet, Environment, Launcher, Requirements, Uav
from .limits import MAX_RK4_STEPS, MAX_SAMPLES
from .reader import read_problem_document
from .schema import SCHEMA, Number, Section, _did_you_mean, leaf_spec
from .settings import (
    TRANSCRIBED_PHASES,
    IpoptSettings,
    SearchSettings,
    ShootingGrid,
    SimulationSettings,
)
from .uncertainty import Uncertainty
from .uncertainty import parse as parse_uncertainty
from .vocabulary import DESIGN_VARIABLES, OBJECTIVES, Objective

__all__ = ["OptimisationSettings", "Problem", "ProblemError", "SimulationSettings",
           "SweepSection", "from_dict", "load_problem", "resolve", "shipped_problems"]


@dataclass(frozen=True)
class OptimisationSettings:
    """The ``optimise`` section.

    Attributes
    ----------
    objective : Objective
        What to optimise (`vocabulary.OBJECTIVES`).
    variables : dict
        Design-variable path -> ``(min, max)`` in the key's own unit.
    grid : ShootingGrid
        The shooting grid the search starts on.
    search : SearchSettings
        Verification tolerance, refinements, penalty and solver settings.
    worst : bool
        With scenarios, the objective is the worst scenario's.
    anchor : tuple of (str, float) or None
        For the objective ``minimise change`` (repair advice): the design
        variable's parameter and the value (SI) its change is measured from.
    """

    objective: Objective
    variables: dict
    grid: ShootingGrid = field(default_factory=ShootingGrid)
    search: SearchSettings = field(default_factory=SearchSettings)
    worst: bool = False
    anchor: tuple | None = None

    @property
    def verify_tolerance(self) -> float:
        """Relative agreement demanded between NLP and simulation."""
        return self.search.verify_tolerance

    def value(self, figures: dict) -> float:
        """The objective's value from an NLP's figures: the nominal scenario's or the worst."""
        if not self.worst or "scenarios" not in figures:
            return self.objective.value(figures)
        o = self.objective
        return o.sense * max(o.sense * o.value(f) for f in figures["scenarios"])


@dataclass(frozen=True)
class SweepSection:
    """The ``sweep`` section: a study the file carries with it.

    Attributes
    ----------
    axes : tuple of Axis
        The swept keys and their values, in the order given.
    task : str or None
        ``"optimise"`` or ``"simulate"``; None: optimise if the file has an
        ``optimise`` section.
    workers : int
        Processes solving points in parallel.
    scheduler : str or None
        Address of a Dask scheduler to run on instead (``tcp://host:8786``).
    plot : dict
        ``x``, ``y``, ``series`` of the study's figure (None: the default).
    """

    axes: tuple
    task: str | None = None
    workers: int = 1
    plot: dict = field(default_factory=dict)
    scheduler: str | None = None


@dataclass(frozen=True)
class Problem:
    """A validated problem file.

    Attributes
    ----------
    name : str
        Label for reports.
    fidelity : str
        Model fidelity as `dynamics.fidelity_name` spells it: ``paper``,
        ``full`` (every correction) or ``full[...]`` (the ones switched on).
    launcher : Launcher
        Hardware, in SI units.
    requirements : Requirements
        What a launch must achieve.
    simulation : SimulationSettings
        Numerics of the simulation.
    optimisation : OptimisationSettings or None
        The ``optimise`` section, if any.
    scenarios : tuple of Scenario
        The ``scenarios`` section (robust design), the nominal one not included.
    sweep : SweepSection or None
        The ``sweep`` section, if any.
    document : dict
        The validated file with defaults filled in, for derived problems.
    source : str
        Where it came from (a path or ``"<dict>"``).
    uncertainty : Uncertainty or None
        The ``uncertainty`` section, if any: how inputs scatter.
    calibration : CalibrationSection or None
        The ``calibrate`` section, if any (`calibration_section`).
    warnings : tuple of str
        What the loader found doubtful but usable (cord data, ...).
    """

    name: str
    fidelity: str
    launcher: Launcher
    requirements: Requirements
    simulation: SimulationSettings
    optimisation: OptimisationSettings | None
    scenarios: tuple
    sweep: SweepSection | None
    document: dict
    source: str
    uncertainty: Uncertainty | None = None
    calibration: calibration_section.CalibrationSection | None = None
    warnings: tuple = ()

    def with_values(self, changes: Mapping[str, object]) -> Problem:
        """A new problem with dotted-path keys changed, e.g. ``{"uav.mass": 160.0}``.

        Values may be numpy scalars or arrays (0-d too), ranges or pandas
        Series (`arguments.plain`); each is validated as in a problem file.
        """
        from .arguments import describe, plain

        if not isinstance(changes, Mapping):
            raise TypeError("changes: expected a mapping of dotted problem-file paths to "
                            f"values, such as {{'uav.mass': 160.0}}, got {describe(changes)}")
        doc = copy.deepcopy(self.document)
        for path, value in changes.items():
            if not isinstance(path, str) or not path.strip():
                raise TypeError(f"changes: the key {path!r} is not a dotted problem-file path "
                                "(text, such as 'uav.mass')")
            *parents, leaf = path.split(".")
            node = doc
            for depth, key in enumerate(parents):
                node = node.setdefault(key, {})
                if not isinstance(node, dict):
                    above = ".".join(parents[:depth + 1])
                    raise ProblemError(self.source, [f"{path}: {above} is a value, not a "
                                                     "section of keys"])
            node[leaf] = plain(value)
        return from_dict(doc, self.source)

    def without_scenarios(self) -> Problem:
        """The problem alone, its ``scenarios`` section removed."""
        return self.with_values({"scenarios": None})


def shipped_problems() -> list[str]:
    """Names of the problem files shipped with catapult_opt."""
    root = resources.files("catapult_opt.problems")
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def resolve(name_or_path: str | Path) -> Path:
    """A path to a problem file: an existing path, or a shipped problem's name."""
    path = Path(name_or_path)
    if path.is_file():  # a directory of the same name (a plots folder) is not a problem file
        return path
    if path.exists() and not path.is_dir():
        raise ProblemError(str(name_or_path), ["not a regular file (a device, a pipe or a "
                                               "socket); expected a problem file"])
    name = path.name[:-5] if path.name.endswith(".yaml") else path.name
    shipped = resources.files("catapult_opt.problems").joinpath(f"{name}.yaml")
    if shipped.is_file():
        return Path(str(shipped))
    hint = _did_you_mean(name, shipped_problems())
    raise ProblemError(str(name_or_path), [
        f"no such file, and no shipped problem of that name{hint} "
        f"(shipped: {', '.join(shipped_problems())})"])


def load_problem(name_or_path: str | Path) -> Problem:
    """Read and validate a problem file (a path, or the name of a shipped problem)."""
    if not isinstance(name_or_path, (str, os.PathLike)):
        from .arguments import describe

        raise TypeError("name_or_path: expected a path to a problem file or the name of a "
                        f"shipped problem (str or os.PathLike), got {describe(name_or_path)}; "
                        "a mapping is validated by catapult_opt.problem.from_dict")
    path = resolve(name_or_path)
    document = read_problem_document(path)
    if document is None:
        raise ProblemError(str(path), ["the file is empty; expected a problem (see the "
                                       "README's problem-file reference)"])
    return from_dict(document, str(path))


def from_dict(document, source: str = "<dict>") -> Problem:
    """Validate a problem given as a (parsed YAML) mapping."""
    errors: list[str] = []
    values = _validate(document, SCHEMA, "", errors)
    if isinstance(document, dict):
        # an empty uncertainty section is refused, not taken for an absent one
        given = document.get("uncertainty", values.pop("uncertainty", None))
        if "uncertainty" in document:
            values["uncertainty"] = {} if given is None else given
    if errors:
        raise ProblemError(source, errors)
    problem = _build(values, source, errors, [])
    if errors:
        raise ProblemError(source, errors)
    return problem


def _name(key) -> str:
    """A key as a message names it: itself, or an excerpt of a very long one."""
    text = str(key) if isinstance(key, (str, int, float, bool)) or key is None else ""
    return text if text and len(text) <= 60 else excerpt(key)


def _validate(node, section: Section, prefix: str, errors: list[str]) -> dict:
    """Check ``node`` against ``section``; return it with defaults filled in."""
    where = prefix.rstrip(".") or "the file"
    if node is None and not section.required:
        if any(getattr(spec, "required", False) for spec in section.keys.values()):
            return None  # an optional section that is absent
        node = {}
    if node is None:
        errors.append(f"{where}: missing section ({section.doc})")
        return {}
    if not isinstance(node, dict):
        errors.append(f"{where}: expected a mapping of keys, got {excerpt(node)}")
        return {}
    out = {}
    for key in node:
        if key not in section.keys:
            hint = _did_you_mean(str(key), section.keys)
            errors.append(f"{prefix}{_name(key)}: unknown key{hint} "
                          f"(known here: {', '.join(section.keys)})")
    for key, spec in section.keys.items():
        path = f"{prefix}{key}"
        if isinstance(spec, Section):
            out[key] = _validate(node.get(key), spec, path + ".", errors)  # type: ignore
            continue
        if key not in node or node[key] is None:
            if spec.required:
                errors.append(f"{path}: missing; expected {spec.describe_range()} "
                              f"({spec.unit}): {spec.doc}")
            out[key] = spec.default
            continue
        message = spec.check(node[key])
        if message:
            errors.append(f"{path} = {excerpt(node[key])}: {message}")
        out[key] = node[key]
    return out


def _build(v: dict, source: str, errors: list[str], warnings: list[str]) -> Problem:
    """Turn validated values into hardware, checking what one key alone cannot."""
    uav, cat, cords, env = v["uav"], v["catapult"], v["cords"], v["environment"]
    if uav["stall_speed"] is None and uav["max_lift_coefficient"] is None:
        errors.append("uav.stall_speed: missing; give stall_speed (m/s) or "
                      "max_lift_coefficient (-) to compute it")
    model = _cord_model(cords["curve"], errors, _directory(source), warnings)
    if model is not None:
        strain_limit = model.max_elongation / model.reference_length
        if cords["stretch"] > strain_limit + 1e-12:
            errors.append(f"cords.stretch = {excerpt(cords['stretch'])}: beyond the cord data, "
                          f"which end at {strain_limit:g} of the free length "
                          f"({model.max_elongation:g} m on the {model.reference_length:g} m "
                          "cord measured)")
    if cords["stretch"] > cords["max_stretch"]:
        errors.append(f"cords.stretch = {excerpt(cords['stretch'])}: beyond the cord maker's limit "
                      f"cords.max_stretch = {excerpt(cords['max_stretch'])}")
    if cords["mass"] > 0 and cords["mass_per_cord"] > 0:
        errors.append(f"cords.mass_per_cord = {cords['mass_per_cord']!r}: give either "
                      f"cords.mass (all cords, kg) or cords.mass_per_cord, not both")
    sim = v["simulation"]
    if sim["max_time"] / sim["step"] > MAX_SAMPLES:
        errors.append(f"simulation.max_time = {sim['max_time']!r}, simulation.step = "
                      f"{sim['step']!r}: {sim['max_time'] / sim['step']:.3g} samples on the "
                      f"output grid, more than the {MAX_SAMPLES:,} allowed (a million take "
                      "about 7 s and 250 MB); give a longer step or a shorter max_time")
    fidelity = _fidelity(v, model, errors)
    if model is not None:
        _cords_pull(model, fidelity, errors)
    optimisation = _optimisation(v, errors) if v["optimise"] is not None else None
    sweep = _sweep(v["sweep"], errors) if v["sweep"] is not None else None
    cases = scenarios.parse(v["scenarios"], v, errors)
    uncertainty = (parse_uncertainty(v["uncertainty"], FULL_ONLY, fidelity, errors)
                   if v.get("uncertainty") is not None else None)
    calibration = (calibration_section.parse(v["calibrate"], v, errors)
                   if v["calibrate"] is not None else None)
    if errors:
        return None  # type: ignore[return-value]
    env = dict(env, air_density=_air_density(env, fidelity))
    launcher = Launcher(
        Uav(**uav),
        Catapult(**cat),
        CordSet(int(cords["count"]), cords["free_length"], cords["stretch"], model,
                cords["mass"], cords["pre_stretch"], cords["force_scale"],
                cords["mass_per_cord"]),
        Environment(**env),
    )
    problem = Problem(v["name"], fidelity, launcher, Requirements(**v["requirements"]),
                      SimulationSettings(**v["simulation"]), optimisation, cases, sweep, v,
                      source, uncertainty, calibration, tuple(warnings))
    if cases:
        _scenario_errors(problem, errors)
    return problem


def _scenario_errors(problem: Problem, errors: list[str]) -> None:
    """Each scenario must be a valid problem of the nominal one's structure."""
    base = problem.without_scenarios()
    for case in problem.scenarios:
        try:
            other = base.with_values(case.overrides)
        except ProblemError as err:
            errors += [f"scenarios.{case.name}: {e}" for e in err.errors]
            continue
        if (other.launcher.uav.stall_speed is None) != (problem.launcher.uav.stall_speed is None):
            errors.append(f"scenarios.{case.name}: the stall speed must come from the same "
                          "source as the nominal one's (uav.stall_speed given, or from "
                          "uav.max_lift_coefficient)")


def _directory(source: str) -> Path:
    """Where a problem's relative paths start: its file's directory (else the current one)."""
    path = Path(source)
    return path.parent if source != "<dict>" and path.is_file() else Path.cwd()


#: inputs of fidelity full -> the correction that uses them
FULL_ONLY = {
    "uav.thrust_zero_speed": "thrust_decay",
    "catapult.slider_mass": "effective_mass",
    "catapult.travelling_pulley_mass": "effective_mass",
    "catapult.travelling_pulley_inertia": "effective_mass",
    "catapult.travelling_pulley_radius": "effective_mass",
    "catapult.fixed_pulley_inertia": "effective_mass",
    "catapult.fixed_pulley_radius": "effective_mass",
    "catapult.rope_mass": "effective_mass",
    "cords.mass": "effective_mass",
    "cords.mass_per_cord": "effective_mass",
    "cords.pre_stretch": "rope_geometry",
    "environment.altitude": "atmosphere",
    "environment.temperature_offset": "atmosphere",
}
#: of those, the inputs the paper's model takes too (the ISA density, without a correction)
PAPER_TOO = ("environment.altitude", "environment.temperature_offset")
#: the full model's masses and inertias: zero, when not given, leaves them out
FULL_MASSES = ("catapult.slider_mass", "catapult.travelling_pulley_mass",
               "catapult.travelling_pulley_inertia", "catapult.fixed_pulley_inertia",
               "catapult.rope_mass", "cords.mass")


def _fidelity(v: dict, model, errors: list[str]) -> str:
    """The fidelity string, checking the inputs that only fidelity full uses.

    Under ``full`` a correction switched off ignores its inputs (that is what
    the comparison needs); under ``paper`` giving them is an error, since the
    paper's model would silently drop them.
    """
    switches = v["corrections"] or {}
    env = v["environment"]
    if env["air_density"] is not None:
        for key in ("altitude", "temperature_offset"):
            if env[key] not in (None, 0.0):
                errors.append(f"environment.{key} = {env[key]!r}: give either the ISA "
                              "(altitude, temperature_offset) or air_density, not both")
    if v["fidelity"] == "paper":
        for key, value in switches.items():
            if value is not None:
                errors.append(f"corrections.{key} = {excerpt(value)}: corrections apply to "
                              "fidelity full only; set fidelity: full")
        for path, correction in FULL_ONLY.items():
            if path in PAPER_TOO:
                continue
            group, key = path.split(".")
            value = v[group][key]
            if value is not None and value != leaf_spec(path).default:
                errors.append(f"{path} = {excerpt(value)}: used only by fidelity full (correction "
                              f"{correction}); set fidelity: full, or remove it")
        return "paper"
    on = [c for c in CORRECTIONS if switches.get(c) is not False]
    fidelity = fidelity_name("full", on)
    cat, cords = v["catapult"], v["cords"]
    for pulley in ("travelling_pulley", "fixed_pulley"):
        if cat[f"{pulley}_inertia"] > 0 and cat[f"{pulley}_radius"] is None:
            errors.append(f"catapult.{pulley}_radius: missing; expected a number > 0 (m), "
                          f"the radius that turns catapult.{pulley}_inertia into a mass")
    if cords["pre_stretch"] >= cords["stretch"]:
        errors.append(f"cords.pre_stretch = {excerpt(cords['pre_stretch'])}: must be below "
                      f"cords.stretch = {excerpt(cords['stretch'])} (the cords must still "
                      "contract during the power stroke)")
    return fidelity


def _cords_pull(model, fidelity: str, errors: list[str]) -> None:
    """The cords can only pull: their curves must not change sign where they are used.

    Up to 1.5 x the data's last elongation each curve must be >= 0; without the
    mirror correction (the paper's model, too) the printed polynomial is also
    evaluated at the negative elongation -x1 for x < 0, where it must be <= 0.
    """
    errors += _push_faults(model, fidelity)


@lru_cache(maxsize=64)  # a reliability run validates a problem per sample, one cord model
def _push_faults(model, fidelity: str) -> tuple[str, ...]:
    errors: list[str] = []
    e = np.linspace(0.0, 1.5 * model.max_elongation, 301)[1:]
    on = corrections_of(fidelity)
    # for x < 0 the branch is the loading one, or either under the hysteresis correction
    negative = () if "mirror" in on else ("loading", "unloading") if "hysteresis" in on \
        else ("loading",)
    for branch in ("loading", "unloading"):
        curve = getattr(model, branch)
        if np.any(curve.force(e) < 0):
            errors.append(f"cords.curve.{branch}: the cord force goes negative below "
                          f"1.5 x the data's last elongation ({model.max_elongation:g} "
                          "m); a cord cannot push")
        elif branch in negative and np.any(curve.force(-e) > 0):
            errors.append(f"cords.curve.{branch}: past position (1) the paper's polynomial "
                          "(evaluated at -x1, its x^2 term keeping its sign) turns positive "
                          f"within 1.5 x the data's last elongation ({model.max_elongation:g}"
                          " m), so the cords would push; use fidelity full with "
                          "corrections.mirror, or another curve")
    return tuple(errors)


def _air_density(env: dict, fidelity: str) -> float:
    """rho in kg/m^3: given, from the ISA (altitude, temperature offset), or sea level.

    Both fidelities take the ISA; under fidelity full with the atmosphere
    correction switched off the ISA inputs are left out (what the
    comparison of the corrections needs).
    """
    isa = env["altitude"] is not None or env["temperature_offset"] != 0.0
    if isa and (fidelity == "paper" or "atmosphere" in corrections_of(fidelity)):
        return isa_density(env["altitude"] or 0.0, env["temperature_offset"])
    return env["air_density"] if env["air_density"] is not None else 1.225


def _optimisation(v: dict, errors: list[str]) -> OptimisationSettings | None:
    """The ``optimise`` section: design variables and their bounds, objective, grid."""
    o = v["optimise"]
    variables = {}
    spec_vars = o["variables"] if o["variables"] is not None else {}
    if not isinstance(spec_vars, dict) or not spec_vars:
        errors.append(f"optimise.variables = {excerpt(spec_vars)}: expected at least one design "
                      f"variable, as <path>: {{min: .., max: ..}} with paths "
                      f"{', '.join(DESIGN_VARIABLES)}")
        spec_vars = {}
    for path, bounds in spec_vars.items():
        where = f"optimise.variables.{_name(path)}"
        variable = DESIGN_VARIABLES.get(path)
        if variable is None:
            hint = _did_you_mean(str(path), DESIGN_VARIABLES)
            errors.append(f"{where}: not a design variable{hint} "
                          f"(design variables: {', '.join(DESIGN_VARIABLES)})")
            continue
        if not isinstance(bounds, dict) or set(bounds) != {"min", "max"}:
            errors.append(f"{where} = {excerpt(bounds)}: expected {{min: .., max: ..}}")
            continue
        bad = False
        for side in ("min", "max"):
            message = variable.check_bound(bounds[side])
            if message:
                errors.append(f"{where}.{side} = {excerpt(bounds[side])}: {message}")
                bad = True
        if bad:
            continue
        lo, hi = bounds["min"], bounds["max"]
        if lo > hi:
            errors.append(f"{where}: min = {excerpt(lo)} is above max = {excerpt(hi)}")
            continue
        group, key = path.split(".")
        given = v[group][key]
        if not lo <= given <= hi:
            errors.append(f"{where}: the bounds [{excerpt(lo)}, {excerpt(hi)}] exclude the "
                          f"value given, {path} = {excerpt(given)} ({variable.unit})")
        if variable.check is not None:
            errors += variable.check(lo, hi, v)
        variables[path] = (float(lo), float(hi))
    objective = OBJECTIVES.get(o["objective"])
    if objective is not None and objective.needs and objective.needs not in spec_vars:
        errors.append(f"optimise.objective = {excerpt(o['objective'])}: {objective.needs} is not "
                      "among optimise.variables, so there is nothing to optimise")
    intervals = _intervals(o["intervals"], errors)
    if intervals is not None:
        finest = sum(intervals) * o["substeps"] * 2 ** o["refinements"]
        if finest > MAX_RK4_STEPS:
            errors.append(f"optimise.intervals = {list(intervals)}, substeps = "
                          f"{o['substeps']}, refinements = {o['refinements']}: the finest "
                          f"shooting grid the refinements can reach has {finest} RK4 steps "
                          f"(intervals x substeps x 2^refinements), more than the "
                          f"{MAX_RK4_STEPS} allowed (each costs about 8 ms to build and "
                          "solve); give fewer intervals, substeps or refinements")
    if errors or intervals is None:
        return None
    search = SearchSettings(verify_tolerance=o["verify_tolerance"],
                            refinements=int(o["refinements"]),
                            ipopt=IpoptSettings(max_iterations=int(o["max_iterations"])))
    return OptimisationSettings(objective, variables,
                                ShootingGrid(*intervals, int(o["substeps"])), search,
                                worst=o["scenario_objective"] == "worst")


def _sweep(section: dict, errors: list[str]) -> SweepSection | None:
    """The ``sweep`` section: its axes must name numeric keys and valid values."""
    from .sweep_grid import axis, check_size

    vary = section["vary"]
    if not isinstance(vary, dict) or not vary:
        errors.append(f"sweep.vary = {excerpt(vary)}: expected a mapping of path -> "
                      "START:STOP:COUNT or a list of values, e.g. uav.mass: '120:190:36'")
        return None
    axes = []
    for path, spec in vary.items():
        try:
            axes.append(axis(str(path), spec))
        except GridError as err:
            errors.append(f"sweep.vary.{err}")
    if len(axes) == len(vary):
        try:
            check_size(axes)
        except GridError as err:
            errors.append(f"sweep.vary.{err}")
    plot = {k: v for k, v in (section["plot"] or {}).items() if v is not None}
    return SweepSection(tuple(axes), section["task"], int(section["workers"]), plot,
                        section["scheduler"] or None)


def _intervals(spec, errors: list[str]) -> tuple[int, int, int] | None:
    phases = TRANSCRIBED_PHASES
    defaults = dict(zip(phases, ShootingGrid().intervals))
    spec = {} if spec is None else spec
    if not isinstance(spec, dict):
        errors.append(f"optimise.intervals = {excerpt(spec)}: expected a mapping of "
                      f"{', '.join(phases)} to integers >= 2")
        return None
    for key, value in spec.items():
        if key not in phases:
            errors.append(f"optimise.intervals.{_name(key)}: unknown phase"
                          f"{_did_you_mean(str(key), phases)} (phases: {', '.join(phases)})")
        elif isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= 2000:
            errors.append(f"optimise.intervals.{key} = {excerpt(value)}: expected an integer in "
                          "[2, 2000]")
    return tuple(int(spec.get(k, defaults[k])) for k in phases)  # type: ignore


#: the numbers of a user's cord curve, checked as the schema checks a key
_CURVE_NUMBERS = {
    "reference_length": Number("m", "free length of the measured cord", low=0.0, low_open=True,
                               high=1e3),
    "max_elongation": Number("m", "largest elongation the coefficients describe", low=0.0,
                             low_open=True, high=1e3),
    "elongation": Number("m", "elongation of a data point", low=0.0, high=1e3),
    "force": Number("N", "force of a data point", low=-1e8, high=1e8),
    "a1": Number("N/m", "", low=-1e9, high=1e9),
    "a2": Number("N/m^2", "", low=-1e9, high=1e9),
    "a3": Number("N/m^3", "", low=-1e9, high=1e9),
}


def _curve_number(name: str, value, path: str, errors: list[str]) -> bool:
    """Check one number of a cord curve; False (and an error naming it) if it is bad."""
    message = _CURVE_NUMBERS[name].check(value)
    if message:
        errors.append(f"{path} = {excerpt(value)}: {message}")
    return message is None


def _cord_model(spec, errors: list[str], directory: Path, warnings: list[str]
                ) -> cord_data.CordModel | None:
    """A cord model from a shipped name, a cord file or a mapping of loading/unloading curves."""
    if isinstance(spec, str) and spec.lower().endswith(".csv"):
        path = directory / spec
        if not path.exists():  # a pipe or a directory: read_text says what it is
            errors.append(f"cords.curve = {spec!r}: no such cord file (looked in "
                          f"{directory}, the problem file's directory)")
            return None
        try:
            model, notes = load_cord_file(path)
        except DataError as err:
            errors += [f"cords.curve = {spec!r}: {e}" for e in err.errors]
            return None
        warnings += [f"cords.curve: {note}" for note in notes]
        return model
    if isinstance(spec, str):
        if spec in cord_data.SHIPPED_CURVES:
            return cord_data.shipped_cord(spec)
        hint = _did_you_mean(spec, cord_data.SHIPPED_CURVES)
        errors.append(f"cords.curve = {excerpt(spec)}: no shipped cord of that name{hint} "
                      f"(shipped: {', '.join(cord_data.SHIPPED_CURVES)}; a cord file's name "
                      "ends in .csv)")
        return None
    form = "a shipped name or {loading, unloading, reference_length[, max_elongation]}"
    if not isinstance(spec, dict) or set(spec) - {"loading", "unloading", "reference_length",
                                                    "max_elongation"}:
        errors.append(f"cords.curve = {excerpt(spec)}: expected {form}")
        return None
    reference = spec.get("reference_length")
    if reference is None:
        errors.append("cords.curve.reference_length: missing; expected the free length in m "
                      "(> 0) of the cord the curves were measured on")
    good = reference is not None and _curve_number(
        "reference_length", reference, "cords.curve.reference_length", errors)
    curves, top = {}, []
    for branch in ("loading", "unloading"):
        curve = _cord_curve(spec.get(branch), f"cords.curve.{branch}", errors)
        if curve is not None:
            curves[branch] = curve
            if curve.points:
                top.append(max(p[0] for p in curve.points))
    where = "cords.curve.max_elongation"
    limit = spec.get("max_elongation")
    if limit is not None:
        good = _curve_number("max_elongation", limit, where, errors) and good
    if len(curves) < 2 or not good:
        return None
    if limit is not None:
        top.append(limit)
    elif not top:
        errors.append(f"{where}: missing; expected the largest elongation in m (> 0) the "
                      "coefficients describe")
        return None
    given = {b: [(x, f, f"cords.curve.{b}.points[{i}]") for i, (x, f) in enumerate(c.points)]
             for b, c in curves.items() if c.points}
    found: list[str] = []
    check_curves(given, float(reference), found, warnings)
    if found:
        errors += [e if e.startswith("cords.curve") else f"cords.curve.{e}"
                   if e.split(":")[0] in curves else f"cords.curve: {e}" for e in found]
        return None
    return cord_data.CordModel("user cord", curves["loading"], curves["unloading"],
                               float(reference), float(min(top)))


def _cord_curve(spec, path: str, errors: list[str]) -> cord_data.CordCurve | None:
    if isinstance(spec, dict) and set(spec) == {"points"}:
        points = spec["points"]
        if not (isinstance(points, list) and len(points) >= 2 and all(
                isinstance(p, list) and len(p) == 2 for p in points)):
            errors.append(f"{path}.points = {excerpt(points)}: expected a list of pairs "
                          "[elongation m, force N], at least 4")
            return None
        ok = True
        for i, (elongation, force) in enumerate(points):
            ok = (_curve_number("elongation", elongation, f"{path}.points[{i}][0]", errors)
                  & _curve_number("force", force, f"{path}.points[{i}][1]", errors)) and ok
            if not ok and len(errors) > 20:
                break
        if not ok:
            return None
        if len({float(e) for e, _ in points}) < 3:
            errors.append(f"{path}.points: expected at least 3 different elongations, to fit "
                          "a1 x + a2 x^2 + a3 x^3")
            return None
        return cord_data.CordCurve.fit(points)
    if isinstance(spec, dict) and set(spec) == {"coefficients"}:
        c = spec["coefficients"]
        if isinstance(c, dict) and set(c) == {"a1", "a2", "a3"}:
            ok = all([_curve_number(k, c[k], f"{path}.coefficients.{k}", errors)
                      for k in ("a1", "a2", "a3")])
            return cord_data.CordCurve(float(c["a1"]), float(c["a2"]), float(c["a3"])) \
                if ok else None
        errors.append(f"{path}.coefficients = {excerpt(c)}: expected {{a1: N/m, a2: N/m^2, "
                      "a3: N/m^3}}")
        return None
    errors.append(f"{path} = {excerpt(spec)}: expected {{points: [[m, N], ...]}} or "
                  "{coefficients: {a1, a2, a3}}")
    return None


def with_numbers(problem: Problem, changes: dict[str, float]) -> Problem:
    """``problem.with_values(changes)`` for numeric keys, validating only the keys changed.

    The rest of the document was validated when ``problem`` was built, so only
    each changed key's own check and the checks across keys (`_build`) run:
    the same problem and the same errors as `Problem.with_values`, a few times
    faster, for the many samples of a Monte Carlo run.
    """
    doc = dict(problem.document)
    errors: list[str] = []
    for path, value in changes.items():
        *parents, leaf = path.split(".")
        message = leaf_spec(path).check(value)
        if message:
            errors.append(f"{path} = {value!r}: {message}")
        node = doc
        for key in parents:
            node[key] = dict(node[key])
            node = node[key]
        node[leaf] = value
    if errors:
        raise ProblemError(problem.source, errors)
    built = _build(doc, problem.source, errors, [])
    if errors:
        raise ProblemError(problem.source, errors)
    return built
