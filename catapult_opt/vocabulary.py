"""The vocabulary of a design study: design variables, objectives and requirements.

This is the one list of each.  The schema, the problem loader, the
transcription, the optimiser, the reports, the sweep's columns and the
README's key table read these tables; none of them keeps its own.

A *launch's figures* are a mapping with the same names wherever they come
from, so that one function reads an objective or a requirement's margin
from all of them:

- ``rail_length`` (m), ``release_speed`` (m/s, ground speed along the
  launch), ``peak_acceleration_g`` (g), ``efficiency`` (-), ``stall_speed``
  (m/s), ``start_position`` (m);
- every model parameter by its name in `dynamics.PARAMETERS` (SI units).

The NLP fills such a mapping with symbolic expressions, `LaunchNLP.figures`
with the NLP's numbers, and `performance.launch_figures` with a
simulation's.

Adding a design variable is one `DesignVariable` entry below (the physics
of its parameter being in `dynamics`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass


# -- units --------------------------------------------------------------------------
def degrees_to_radians(value):
    """Degrees (a problem file's unit of angles) to radians (the model's)."""
    return value * (math.pi / 180.0)


def radians_to_degrees(value: float) -> float:
    """Radians to degrees, rounded to 1e-10 deg so that file values read back exactly."""
    return round(value * (180.0 / math.pi), 10)


def _same(value):
    return float(value)


def _leaf(path: str):
    from .schema import leaf_spec  # the schema reads this module: import when asked

    return leaf_spec(path)


# -- design variables -----------------------------------------------------------------
@dataclass(frozen=True)
class DesignVariable:
    """A problem-file key the optimiser may leave free.

    Attributes
    ----------
    path : str
        Dotted problem-file path, e.g. ``"cords.count"``.
    parameter : str
        Its parameter in `dynamics.PARAMETERS`, also its key in a design dict
        (``result.design["cord_count"]``) and in sweep columns
        (``design.cord_count``).
    label : str
        Its name in the paper's terms, for reports and axes.
    fmt : str
        Display format in the file's unit.
    to_si, from_si : callable
        File unit to the model's SI unit and back.
    check : callable, optional
        ``check(lo, hi, values) -> list of str``: what the key's range alone
        cannot say about the bounds ``lo``, ``hi`` (file units), given the
        validated problem ``values``; each message names its key.
    """

    path: str
    parameter: str
    label: str
    fmt: str
    to_si: Callable = _same
    from_si: Callable = _same
    check: Callable | None = None

    @property
    def unit(self) -> str:
        """The key's unit in a problem file (from the schema)."""
        return _leaf(self.path).unit

    @property
    def integer(self) -> bool:
        """An integer variable (the cord count)."""
        return _leaf(self.path).integer

    def check_bound(self, value) -> str | None:
        """None if ``value`` is a valid value of the key, else what is expected."""
        return _leaf(self.path).check(value)


def _stretch_bounds(lo: float, hi: float, values: dict) -> list[str]:
    where = "optimise.variables.cords.stretch"
    errors = []
    if hi > values["cords"]["max_stretch"]:
        errors.append(f"{where}.max = {hi!r}: beyond the cord maker's limit "
                      f"cords.max_stretch = {values['cords']['max_stretch']!r}")
    if lo <= values["cords"]["pre_stretch"]:
        errors.append(f"{where}.min = {lo!r}: must be above cords.pre_stretch = "
                      f"{values['cords']['pre_stretch']!r}")
    return errors


DESIGN_VARIABLES: dict[str, DesignVariable] = {v.path: v for v in (
    DesignVariable("cords.count", "cord_count", "cord count n", "d"),
    DesignVariable("catapult.brake_force", "brake_force", "brake force F_BR", ".1f"),
    DesignVariable("catapult.release_position", "release_position", "release position x_F",
                   ".4f"),
    DesignVariable("uav.mass", "uav_mass", "UAV mass m_UAV", ".2f"),
    DesignVariable("cords.stretch", "stretch", "start stretch", ".4f", check=_stretch_bounds),
    DesignVariable("catapult.elevation", "elevation", "rail elevation alpha", ".3f",
                   to_si=degrees_to_radians, from_si=radians_to_degrees),
    DesignVariable("cords.free_length", "free_length", "cord free length b0", ".4f"),
    DesignVariable("catapult.pulley_offset", "pulley_offset", "pulley offset d", ".4f"),
)}
#: design-dict key (the parameter) -> design variable
BY_PARAMETER = {v.parameter: v for v in DESIGN_VARIABLES.values()}


def design_of(parameters: Mapping[str, float]) -> dict:
    """Every design variable's value in the file's units, from parameters by name (SI)."""
    out = {}
    for v in DESIGN_VARIABLES.values():
        value = v.from_si(parameters[v.parameter])
        out[v.parameter] = int(round(value)) if v.integer else value
    return out


# -- objectives ------------------------------------------------------------------------
@dataclass(frozen=True)
class Objective:
    """What an optimisation minimises or maximises.

    Attributes
    ----------
    text : str
        As written in a problem file, ``"minimise rail_length"``.
    figure : str
        The launch figure it reads (see the module notes).
    maximise : bool
        Maximise rather than minimise.
    unit : str
        The figure's unit.
    label : str
        What its optimum is called, ``"shortest rail"``.
    needs : str or None
        A design-variable path that must be free for it to mean anything.
    """

    text: str
    figure: str
    maximise: bool
    unit: str
    label: str
    needs: str | None = None

    @property
    def sense(self) -> float:
        """+1 to minimise, -1 to maximise."""
        return -1.0 if self.maximise else 1.0

    @property
    def quantity(self) -> str:
        """The figure's name as a reader says it: ``"rail length"``."""
        return self.text.split(" ", 1)[1].replace("_", " ").replace(".", " ")

    def value(self, figures: Mapping) -> float:
        """The objective's value, in its unit, from a launch's figures."""
        return figures[self.figure]

    def better(self, a: float, b: float) -> bool:
        """``a`` is a better value than ``b``."""
        return a > b if self.maximise else a < b


OBJECTIVES: dict[str, Objective] = {o.text: o for o in (
    Objective("minimise rail_length", "rail_length", False, "m", "shortest rail"),
    Objective("maximise uav.mass", "uav_mass", True, "kg", "heaviest UAV", needs="uav.mass"),
    Objective("minimise cords.count", "cord_count", False, "cords", "fewest cords",
              needs="cords.count"),
    Objective("maximise efficiency", "efficiency", True, "-", "highest efficiency"),
    Objective("minimise peak_acceleration", "peak_acceleration_g", False, "g",
              "lowest peak acceleration"),
    Objective("maximise release_speed", "release_speed", True, "m/s", "fastest release"),
)}
#: the repair advice's objective: the smallest change of one design variable from an
#: anchor, ((x - anchor) / scale)^2; not offered in problem files
CHANGE = Objective("minimise change", "change", False, "-", "smallest change")


# -- requirements -----------------------------------------------------------------------
def required_release_speed(stall_margin, stall_speed, headwind=0.0):
    """The ground speed a launch must reach at release, m/s.

    The requirement is on the airspeed, stall_margin x v_stall; a headwind
    (m/s along the launch, negative for a tailwind) supplies part of it.
    """
    return stall_margin * stall_speed - headwind


@dataclass(frozen=True)
class Requirement:
    """A limit every launch must respect.

    Attributes
    ----------
    name : str
        Its key among the margins (``margins["acceleration"]``, ``margin.acceleration``).
    figure : str
        The launch figure it limits.
    at_least : bool
        The figure must be at least the limit (else at most).
    unit : str
        Unit of the figure, the limit and the margin.
    scale : float
        Typical size in that unit: it scales the requirement's slack in the
        NLP's penalty and in the feasibility test.
    label : str
        The figure's name, for reports.
    setting : str
        The `hardware.Requirements` field that sets the limit (for the NLP's
        settings and for the back-off).
    optional : bool
        Only a problem that sets its limit has it (the NLP then includes it).
    """

    name: str
    figure: str
    at_least: bool
    unit: str
    scale: float
    label: str
    setting: str
    optional: bool = False

    def limit(self, settings: Mapping, figures: Mapping):
        """The limit, from the requirements (by field name) and the launch's figures.

        None when the requirement is not set (no rail limit).
        """
        if self.name == "release_speed":
            return required_release_speed(settings["stall_margin"], figures["stall_speed"],
                                          figures["headwind"])
        return settings[self.setting]

    def margin(self, settings: Mapping, figures: Mapping):
        """How far the figure is inside the limit, in its unit (None: no limit)."""
        limit = self.limit(settings, figures)
        if limit is None:
            return None
        return figures[self.figure] - limit if self.at_least else limit - figures[self.figure]

    def condition(self, settings: Mapping, figures: Mapping, limit: float) -> str:
        """The requirement in words with its limit, ``"peak acceleration <= 10 g"``."""
        if self.name == "release_speed":
            wind = figures.get("headwind", 0.0)
            text = f"release speed >= {settings['stall_margin']:g} x {figures['stall_speed']:.3f}"
            return text + (f" - {wind:g} (wind) m/s" if wind else " m/s")
        return f"{self.label} {'>=' if self.at_least else '<='} {limit:g} {self.unit}"

    def reading(self, figures: Mapping, limit: float) -> str:
        """The figure as a report shows it beside the condition."""
        value = figures[self.figure]
        text = "n/a" if value != value else f"{value:.3f} {self.unit}"
        return f"{text} (need {limit:.3f})" if self.name == "release_speed" else text

    def shortfall(self, figures: Mapping, limit: float, margin: float, settings: Mapping
                  ) -> str:
        """What a failing margin means, in the engineer's terms."""
        value = figures[self.figure]
        if self.name == "acceleration":
            return (f"peak acceleration {value:.2f} g exceeds the {limit:g} g limit by "
                    f"{-margin:.2f} g")
        if self.name == "release_speed":
            wind = figures.get("headwind", 0.0)
            return (f"release speed {value:.2f} m/s is {-margin:.2f} m/s short of the "
                    f"{limit:.2f} m/s needed ({settings['stall_margin']:g} x v_stall "
                    f"{figures['stall_speed']:.2f} m/s"
                    + (f" less a headwind of {wind:g} m/s)" if wind else ")"))
        return (f"the rail needed, {value:.3f} m, is {-margin:.3f} m longer than the "
                f"{limit:g} m allowed")


REQUIREMENTS: dict[str, Requirement] = {r.name: r for r in (
    Requirement("acceleration", "peak_acceleration_g", False, "g", 10.0,
                "peak acceleration", "max_acceleration"),
    Requirement("release_speed", "release_speed", True, "m/s", 30.0, "release speed",
                "stall_margin"),
    Requirement("rail_length", "rail_length", False, "m", 10.0, "rail length",
                "max_rail_length"),
    Requirement("rope_tension", "peak_rope_tension", False, "N", 1e4, "peak rope tension",
                "max_rope_tension", optional=True),
    Requirement("trolley_deceleration", "peak_trolley_deceleration_g", False, "g", 10.0,
                "peak trolley deceleration after release", "max_trolley_deceleration",
                optional=True),
)}
#: the requirements every NLP has (the rail's with no limit when none is set)
CORE_REQUIREMENTS = tuple(n for n, r in REQUIREMENTS.items() if not r.optional)


def scaled_violation(slacks, names=CORE_REQUIREMENTS) -> float:
    """The requirement violation of slacks (of the requirements ``names``), each scaled."""
    return sum(s / REQUIREMENTS[n].scale for s, n in zip(slacks, names))


# -- figures of a launch, as sweep columns and report rows -------------------------------
#: launch figure -> (unit, label), as reported
FIGURES = {
    "rail_length": ("m", "rail length needed"),
    "release_speed": ("m/s", "release speed (simulated)"),
    "required_release_speed": ("m/s", "required release speed, stall_margin x v_stall"),
    "peak_acceleration_g": ("g", "peak acceleration, UAV aboard"),
}
