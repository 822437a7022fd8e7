"""The problem-file schema: every key, its type, unit, range and meaning.

The schema is data: `problem` validates files against it and the README's
problem-file reference is generated from it (``python -m catapult_opt.schema``).
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field

from .limits import MAX_CORDS, MAX_SCENARIOS, MAX_WORKERS
from .settings import (
    TRANSCRIBED_PHASES,
    FitSettings,
    IpoptSettings,
    SearchSettings,
    ShootingGrid,
    SimulationSettings,
    default,
)
from .vocabulary import DESIGN_VARIABLES, OBJECTIVES


@dataclass(frozen=True)
class Number:
    """A finite real (or integer) number with a unit and a range."""

    unit: str
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    default: float | None = None
    required: bool = True
    #: a value in range that is probably a unit slip: (below, message with {value})
    suspicious_below: tuple[float, str] | None = None

    def describe_range(self) -> str:
        kind = "an integer" if self.integer else "a number"
        if self.low is not None and self.high is not None:
            lb, rb = ("(" if self.low_open else "["), (")" if self.high_open else "]")
            return f"{kind} in {lb}{self.low:g}, {self.high:g}{rb}"
        if self.low is not None:
            return f"{kind} {'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"{kind} {'<' if self.high_open else '<='} {self.high:g}"
        return kind

    def check(self, value) -> str | None:
        """None if ``value`` fits, else what was expected."""
        expected = self.describe_range() + (f" ({self.unit})" if self.unit != "-" else "")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            if isinstance(value, str) and _reads_as_number(value):
                if "e" not in value.lower():
                    return f"expected {expected}; YAML read {value} as text (remove the quotes)"
                return (f"expected {expected}; YAML read {value} as text: a number with an "
                        "exponent needs a decimal point and a sign after the e, e.g. "
                        f"{float(value):.1e}")
            return f"expected {expected}"
        if isinstance(value, int) and abs(value) > 1e300:  # beyond a float: no conversion
            return f"expected {expected}"
        if not math.isfinite(value):
            return f"expected a finite number: {expected}"
        if self.integer and value != int(value):
            return f"expected {expected}"
        lo, hi = self.low, self.high
        lo_bad = lo is not None and (value <= lo if self.low_open else value < lo)
        hi_bad = hi is not None and (value >= hi if self.high_open else value > hi)
        if lo_bad or hi_bad:
            return f"expected {expected}"
        if self.suspicious_below and value < self.suspicious_below[0]:
            return self.suspicious_below[1].format(value=value)
        return None


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings."""

    options: tuple[str, ...]
    doc: str
    default: str | None = None
    required: bool = True
    unit: str = "-"

    def describe_range(self) -> str:
        return "one of " + ", ".join(repr(o) for o in self.options)

    def check(self, value) -> str | None:
        if value in self.options:
            return None
        hint = _did_you_mean(str(value), self.options)
        return f"expected {self.describe_range()}{hint}"


@dataclass(frozen=True)
class Flag:
    """true or false."""

    doc: str
    default: bool | None = None
    required: bool = False
    unit: str = "-"

    def describe_range(self) -> str:
        return "true or false"

    def check(self, value) -> str | None:
        return None if isinstance(value, bool) else "expected true or false"


@dataclass(frozen=True)
class Text:
    """Free text."""

    doc: str
    default: str | None = None
    required: bool = False
    unit: str = "-"

    def describe_range(self) -> str:
        return "text"

    def check(self, value) -> str | None:
        return None if isinstance(value, str) else "expected text"


@dataclass(frozen=True)
class Custom:
    """A value checked by the problem loader (cord curves, design variables, ...)."""

    doc: str
    form: str
    required: bool = False
    default: object = None
    unit: str = "-"

    def describe_range(self) -> str:
        return self.form

    def check(self, value) -> str | None:
        return None


@dataclass(frozen=True)
class Section:
    """A mapping of named keys."""

    doc: str
    keys: dict = field(default_factory=dict)
    required: bool = True


def is_finite_number(value) -> bool:
    """A finite int or float, not a bool; an integer beyond 1e300 is not (no float holds it)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    return abs(value) <= 1e300 if isinstance(value, int) else math.isfinite(value)


def _reads_as_number(text: str) -> bool:
    """Whether text that YAML left a string (such as ``1e-3``) is a number to Python."""
    if len(text) > 40:
        return False
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def _did_you_mean(word: str, options) -> str:
    if len(word) > 100:  # no key or name is that long: nothing to suggest
        return ""
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


POSITIVE = {"low": 0.0, "low_open": True}
_GRID = ShootingGrid()

SCHEMA = Section("A problem file.", {
    "name": Text("A label for reports.", default="catapult problem"),
    "fidelity": Choice(("paper", "full"), "Model fidelity: 'full' (the default) applies the "
                       "corrections below (README: the full model), the masses it needs "
                       "zero unless given; 'paper' is the paper's eq. (32) as printed.",
                       default="full", required=False),
    "corrections": Section("Fidelity full only: switch each correction on (true, the "
                           "default) or off; all off is the paper's model.", {
        "rope_geometry": Flag("Cord elongation from the rope, (sqrt(x^2+d^2) - d)/2 plus "
                              "cords.pre_stretch, instead of x/2."),
        "hysteresis": Flag("Loading curve while the cords stretch, unloading while they "
                           "contract (the paper: by the sign of x)."),
        "rope_friction": Flag("Friction of the rope's normal force opposes the motion."),
        "mirror": Flag("For x < 0 the cord force is the mirror of the loading curve."),
        "thrust_decay": Flag("T = T0 (1 - |v|/v_S), eq. (20), when uav.thrust_zero_speed "
                             "is given."),
        "effective_mass": Flag("Kinetic energy of slider, pulleys, rope and cords "
                               "(the catapult.* and cords.mass or cords.mass_per_cord "
                               "inputs)."),
        "atmosphere": Flag("Air density from the ISA troposphere when environment.altitude "
                           "or temperature_offset is given (off: they are left out)."),
    }, required=False),
    "uav": Section("The aircraft.", {
        "mass": Number("kg", "Launch mass m_UAV.", **POSITIVE, high=1e4),
        "thrust": Number("N", "Propeller thrust T during the launch run.", low=0.0, high=1e6),
        "drag_coefficient": Number("-", "Drag coefficient C_x on the reference area.",
                                   low=0.0, high=5.0),
        "lift_coefficient": Number("-", "Lift coefficient C_z of the trolley with the UAV "
                                   "aboard, on the reference area; the lift unloads the rail.",
                                   low=-2.0, high=5.0),
        "reference_area": Number("m^2", "Wing (reference) area A.", **POSITIVE, high=1e3),
        "stall_speed": Number("m/s", "Stall speed v_stall; give it or max_lift_coefficient.",
                              **POSITIVE, high=300.0, required=False),
        "max_lift_coefficient": Number("-", "C_L,max for v_stall = sqrt(2 m g / (rho A C_L,max)),"
                                       " used when stall_speed is not given.",
                                       **POSITIVE, high=5.0, required=False),
        "thrust_zero_speed": Number("m/s", "v_S, the speed at which the thrust has fallen to "
                                    "zero, eq. (20) (fidelity full); constant thrust if "
                                    "absent.", **POSITIVE, high=1e3, required=False),
    }),
    "catapult": Section("Rail, trolley, rope and brake.", {
        "trolley_mass": Number("kg", "Launch trolley mass m_LT.", **POSITIVE, high=1e4),
        "elevation": Number("deg", "Rail elevation alpha, in degrees (the paper's range is 7-20); "
                            "a value below 1 is taken for radians and refused.",
                            low=0.0, high=90.0, low_open=True, high_open=True,
                            suspicious_below=(1.0, "elevation is in degrees; {value} looks like "
                                              "radians; expected a number in [1, 90) (deg)")),
        "friction": Number("-", "Sliding friction coefficient mu of trolley and brake.",
                           low=0.0, high=1.0, high_open=True),
        "pulley_offset": Number("m", "d: distance of pulley (9) from the rail at position (1).",
                                **POSITIVE, high=100.0),
        "brake_force": Number("N", "F_BR: normal force of the friction brake after release.",
                              low=0.0, high=1e7),
        "release_position": Number("m", "x where the UAV is released, past position (1) "
                                   "(x = 0), so negative.", low=-1e3, high=0.0, high_open=True),
        "slider_mass": Number("kg", "Slider carrying the travelling pulley (fidelity full); "
                              "counts 1/4 at the trolley (2:1 reeving).", low=0.0,
                              high=1e5, default=0.0, required=False),
        "travelling_pulley_mass": Number("kg", "Travelling pulley (7) (fidelity full); "
                                         "moves with the slider.", low=0.0, high=1e5,
                                         default=0.0, required=False),
        "travelling_pulley_inertia": Number("kg m^2", "Travelling pulley's moment of "
                                            "inertia about its axle (fidelity full).",
                                            low=0.0, high=1e4, default=0.0, required=False),
        "travelling_pulley_radius": Number("m", "Radius at which the rope runs on the "
                                           "travelling pulley; needed with its inertia.",
                                           **POSITIVE, high=10.0, required=False),
        "fixed_pulley_inertia": Number("kg m^2", "Pulley (9)'s moment of inertia "
                                       "(fidelity full); its rim runs at the rope's speed.",
                                       low=0.0, high=1e4, default=0.0, required=False),
        "fixed_pulley_radius": Number("m", "Radius at which the rope runs on pulley (9); "
                                      "needed with its inertia.", **POSITIVE, high=10.0,
                                      required=False),
        "rope_mass": Number("kg", "Steel rope that runs, trolley to travelling pulley "
                            "(fidelity full); at the rope's speed.", low=0.0, high=1e5,
                            default=0.0, required=False),
    }),
    "cords": Section("The double set of elastic cords.", {
        "count": Number("-", "n, the number of cords.", low=1, high=MAX_CORDS, integer=True),
        "free_length": Number("m", "b0, a cord's unstretched length.", **POSITIVE, high=1e3),
        "stretch": Number("-", "Start stretch as a fraction of b0 (0.8 = 80 %), within the "
                          "cord data's range.", **POSITIVE, high=10.0),
        "max_stretch": Number("-", "The cord maker's limit on the stretch (fraction of b0); "
                              "bounds cords.stretch, also as a design variable.", **POSITIVE,
                              high=10.0, default=0.8, required=False),
        "curve": Custom("Force-elongation curves: a shipped name ('paper-d30'), a cord file "
                        "in the shipped format ('my_cord.csv', relative to the problem "
                        "file; docs/calibration.md), or "
                        "{loading: ..., unloading: ...} each {points: [[m, N], ...]} or "
                        "{coefficients: {a1: N/m, a2: N/m^2, a3: N/m^3}}, with "
                        "reference_length (m) of the measured cord.",
                        "a name or a mapping", default="paper-d30"),
        "mass": Number("kg", "All the cords together (fidelity full); a cord fixed at one "
                       "end counts a third at the slider's speed.", low=0.0, high=1e5,
                       default=0.0, required=False),
        "mass_per_cord": Number("kg", "One cord's mass, instead of cords.mass (fidelity "
                                "full): the cords' inertia then scales with the count, also "
                                "when the count is a design variable.", low=0.0, high=1e3,
                                default=0.0, required=False),
        "force_scale": Number("-", "Multiplies every cord's force, loading and unloading: "
                              "temperature (stiffer when cold), ageing (softer), batch "
                              "scatter; 1 is the cord as measured.", low=0.0, high=5.0,
                              low_open=True, default=1.0, required=False),
        "pre_stretch": Number("-", "Elongation at position (1), fraction of b0 (fidelity "
                              "full, rope_geometry); >= 0, so the rope is never slack, "
                              "and below cords.stretch.", low=0.0, high=10.0,
                              default=0.0, required=False),
    }),
    "environment": Section("Air and gravity.", {
        "air_density": Number("kg/m^3", "Air density rho; 1.225 when neither it nor "
                              "altitude is given.", **POSITIVE, high=100.0, required=False),
        "altitude": Number("m", "Instead of air_density (both fidelities): rho from the "
                           "ISA troposphere at this altitude (ignored by fidelity full with "
                           "the atmosphere correction off).", low=0.0, high=11000.0,
                           required=False),
        "temperature_offset": Number("K", "ISA + dT, instead of air_density: at "
                                     "environment.altitude, sea level if none.", low=-80.0,
                                     high=80.0, default=0.0, required=False),
        "gravity": Number("m/s^2", "Gravitational acceleration g.", **POSITIVE, high=100.0,
                          default=9.81, required=False),
        "headwind": Number("m/s", "Wind along the launch direction, against the launch "
                           "(negative: a tailwind). The release speed is required of the "
                           "airspeed, ground speed + headwind; drag, lift and the thrust's "
                           "decay act on the airspeed.", low=-20.0, high=20.0, default=0.0,
                           required=False),
    }, required=False),
    "requirements": Section("What a launch must achieve.", {
        "max_acceleration": Number("g", "Limit on the acceleration while the UAV is aboard.",
                                   **POSITIVE, high=1e3, default=10.0, required=False),
        "stall_margin": Number("-", "Release speed >= stall_margin * v_stall.", low=1.0,
                               high=10.0, default=1.15, required=False),
        "max_rail_length": Number("m", "Longest rail the design may need.", **POSITIVE,
                                  high=1e4, required=False),
        "max_rope_tension": Number("N", "Largest rope tension S = n F / 2 the rope and "
                                   "pulleys may carry, from the start to the farthest point.",
                                   **POSITIVE, high=1e8, required=False),
        "max_trolley_deceleration": Number("g", "Limit on the trolley's deceleration after "
                                           "release, to the farthest point (3).", **POSITIVE,
                                           high=1e4, required=False),
    }, required=False),
    "optimise": Section("Design optimisation (catapult-opt optimise).", {
        "objective": Choice(tuple(OBJECTIVES), "What to optimise."),
        "variables": Custom("Design variables, each '<path>: {min: .., max: ..}' in the key's "
                            "own unit, the value given above being the first guess; paths: "
                            + ", ".join(DESIGN_VARIABLES) + ".",
                            "a mapping of path -> {min, max}", default={}),
        "intervals": Custom("Shooting intervals per phase, {"
                            + ", ".join(f"{k}: {n}" for k, n in zip(TRANSCRIBED_PHASES,
                                                                    _GRID.intervals))
                            + "}; refined by the verification when needed.",
                            "a mapping of phase -> integer >= 2", default={}),
        "substeps": Number("-", "RK4 steps per shooting interval.", low=1, high=50,
                           integer=True, default=_GRID.substeps, required=False),
        "verify_tolerance": Number("-", "Largest relative difference allowed between the "
                                   "NLP's figures and the simulation's.", low=1e-8,
                                   high=0.05, default=default(SearchSettings,
                                                              "verify_tolerance"),
                                   required=False),
        "scenario_objective": Choice(("nominal", "worst"), "With scenarios: the objective "
                                     "of the nominal scenario, or of the worst one (for "
                                     "minimise rail_length, the rail the longest launch "
                                     "needs).", default="nominal", required=False),
        "refinements": Number("-", "Times the shooting grid may be doubled when the "
                              "re-simulation does not confirm the NLP.", low=0, high=6,
                              integer=True, default=default(SearchSettings, "refinements"),
                              required=False),
        "max_iterations": Number("-", "IPOPT iterations per solve before it gives up.",
                                 low=10, high=10000, integer=True,
                                 default=default(IpoptSettings, "max_iterations"),
                                 required=False),
    }, required=False),
    "scenarios": Custom("Robust design: named cases, each overriding numeric keys of uav, "
                        "catapult, cords, environment or requirements in their own units, "
                        "e.g. {cold: {cords.force_scale: 1.05}, gusty: {environment.headwind: "
                        "-3}}; the problem as given is the scenario 'nominal'. optimise finds "
                        "one design meeting every requirement in every scenario.",
                        f"a mapping of name -> {{path: value}}, at most {MAX_SCENARIOS}",
                        required=False),
    "sweep": Section("A parameter sweep or design study (catapult-opt sweep).", {
        "vary": Custom("The swept keys, each '<path>: START:STOP:COUNT' (COUNT evenly spaced "
                       "values) or '<path>: [v1, v2, ...]', in the key's own unit; any numeric "
                       "key above, e.g. uav.mass (kg). The grid is their full factorial. Quote "
                       "a range: YAML reads some unquoted ones (1:30:00) as numbers.",
                       "a mapping of path -> range or list", required=True),
        "task": Choice(("optimise", "simulate"), "What each point does; default: optimise if "
                       "the file has an optimise section, else simulate.", required=False),
        "workers": Number("-", "Processes solving points in parallel.", low=1,
                          high=MAX_WORKERS, integer=True, default=1, required=False),
        "scheduler": Text("Address of a Dask scheduler to run the sweep on, such as "
                          "tcp://HOST:8786, instead of local workers (needs the dask extra)."),
        "plot": Section("The study's figure (catapult-opt sweep --plots).", {
            "x": Text("Column on the x axis: a swept path, 'required_release_speed' (m/s), "
                      "...; default: the first swept path."),
            "y": Text("Column on the y axis; default: the objective (optimise) or "
                      "'rail_length' (simulate)."),
            "series": Text("Column giving one curve per value; default: the second swept "
                           "path, if any."),
        }, required=False),
    }, required=False),
    "uncertainty": Custom("How inputs scatter (catapult-opt reliability): '<path>: "
                          "{normal: [mean, sd]}', {uniform: [lo, hi]}, {truncated_normal: "
                          "[mean, sd, lo, hi]} or {triangular: [lo, mode, hi]}, in the key's "
                          "own unit, for numeric keys of uav, catapult, cords and environment.",
                          "a mapping of path -> distribution"),
    "calibrate": Section("Calibration from launch records (catapult-opt calibrate; "
                         "docs/calibration.md).", {
        "parameters": Custom("The keys to fit, each '<path>: {min: .., max: ..}' in the key's "
                             "own unit, the value given above being the first guess: any "
                             "numeric key the equation of motion is linear in, e.g. "
                             "catapult.friction, cords.force_scale, uav.drag_coefficient, "
                             "catapult.slider_mass.", "a mapping of path -> {min, max}",
                             required=True),
        "runs": Custom("The launch records, each '<file.csv>: {<path>: value, ...}' with "
                       "that run's own values (its uav.mass, catapult.release_position, ...; "
                       "{} for none), files relative to the problem file; --data FILE "
                       "takes FILE instead, with the values of the entry of its name.",
                       "a mapping of file -> {path: value}", default={}),
        "noise": Section("Standard deviation of each channel's measurement noise; estimated "
                         "from each run's residuals when not given.", {
            "position": Number("m", "Of the position (travel) channel.", **POSITIVE,
                               required=False),
            "speed": Number("m/s", "Of the speed channel.", **POSITIVE, required=False),
            "acceleration": Number("m/s^2", "Of the acceleration channel.", **POSITIVE,
                                   required=False),
        }, required=False),
        "max_step": Number("s", "Longest RK4 step between the records' samples.", low=1e-5,
                           high=0.02, default=default(FitSettings, "max_step"),
                           required=False),
        "correlation_limit": Number("-", "Fitted parameters correlated beyond this are "
                                    "reported as not told apart by the records.", low=0.5,
                                    high=1.0, high_open=True,
                                    default=default(FitSettings, "correlation_limit"),
                                    required=False),
    }, required=False),
    "simulation": Section("Numerical settings of the event-driven simulation.", {
        "step": Number("s", "Output grid spacing (and event bracket).", low=1e-5, high=0.05,
                       default=default(SimulationSettings, "step"), required=False),
        "tolerance": Number("-", "CVODES relative and absolute tolerance.", low=1e-14,
                            high=1e-4, default=default(SimulationSettings, "tolerance"),
                            required=False),
        "max_time": Number("s", "Simulated time after which the simulation stops: a UAV "
                           "not released by then is a failed launch, a trolley not at rest "
                           "after the farthest point is reported as such.", low=0.1,
                           high=600.0,
                           default=default(SimulationSettings, "max_time"), required=False),
    }, required=False),
})


def walk(section: Section = SCHEMA, prefix: str = ""):
    """Yield ``(dotted path, spec)`` for every leaf key of the schema."""
    for key, spec in section.keys.items():
        path = f"{prefix}{key}"
        if isinstance(spec, Section):
            yield from walk(spec, path + ".")
        else:
            yield path, spec


def leaf_spec(path: str):
    """The schema entry of a dotted path (`KeyError` if there is none)."""
    node = SCHEMA
    for key in path.split("."):
        node = node.keys[key]
    return node


def reference_table() -> str:
    """The problem-file reference as a Markdown table."""
    rows = ["| key | unit | allowed | default | meaning |", "| --- | --- | --- | --- | --- |"]
    for path, spec in walk():
        default = "required" if spec.required else ("-" if spec.default is None
                                                    else f"{spec.default}")
        rows.append(f"| `{path}` | {spec.unit} | {spec.describe_range()} | {default} | "
                    f"{spec.doc} |")
    return "\n".join(rows)


#: shipped problems whose values are the compact table's typical values, in this order
TYPICAL_FROM = ("paper_example", "paper_min_rail")


def typical_values() -> dict:
    """Dotted path -> value in the shipped paper problems (the paper's example)."""
    from importlib import resources

    import yaml

    values: dict = {}

    def flatten(node, prefix=""):
        for key, value in node.items():
            path = f"{prefix}{key}"
            if isinstance(value, dict) and not isinstance(_spec(path), (Number, Text)) \
                    and path != "optimise.variables":
                flatten(value, path + ".")
            else:
                values.setdefault(path, value)

    for name in TYPICAL_FROM:
        text = resources.files("catapult_opt.problems").joinpath(f"{name}.yaml").read_text(
            encoding="utf-8")
        flatten(yaml.safe_load(text))
    return values


def _spec(path: str):
    try:
        return leaf_spec(path)
    except (KeyError, AttributeError):
        return None


def _typical(value) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k} {v['min']:g}..{v['max']:g}" if isinstance(v, dict) else f"{k}"
                         for k, v in value.items())
    return f"{value:g}" if isinstance(value, float) else str(value)


def compact_table() -> str:
    """The keys of the paper's example, with its values as typical ones, as Markdown."""
    rows = ["| key | unit | typical (the paper's example) | meaning |", "| --- | --- | --- | --- |"]
    for path, value in typical_values().items():
        spec = leaf_spec(path)
        meaning = re.split(r"\.\s+(?=[A-Z'])", spec.doc.split("; ")[0])[0].rstrip(".")
        if len(meaning) > 90:  # a long definition: its head only, the rest in docs/
            meaning = re.split(r"[:,]", meaning)[0]
        rows.append(f"| `{path}` | {spec.unit} | {_typical(value)} | {meaning} |")
    return "\n".join(rows)


#: (file, marker, table) kept generated: the README's compact table, the full one in docs/
GENERATED = (("README.md", "key-table", compact_table),
             ("docs/problem-files.md", "schema-table", reference_table))


def generated_part(text: str, marker: str) -> str:
    """The text between ``<!-- marker -->`` and ``<!-- /marker -->``."""
    start, end = f"<!-- {marker} -->\n", f"\n<!-- /{marker} -->"
    return text[text.index(start) + len(start):text.index(end)]


def update_readme(path: str = "README.md") -> None:
    """Rewrite the generated tables of the README and of docs/ (beside the README)."""
    from pathlib import Path

    root = Path(path).resolve().parent
    for name, marker, table in GENERATED:
        target = root / name
        text = target.read_text(encoding="utf-8")
        start, end = f"<!-- {marker} -->\n", f"<!-- /{marker} -->"
        head, rest = text.split(start, 1)
        _, tail = rest.split(end, 1)
        target.write_text(head + start + table() + "\n" + end + tail, encoding="utf-8")


if __name__ == "__main__":
    import sys

    if sys.argv[1:2] == ["--readme"]:
        update_readme(sys.argv[2] if len(sys.argv) > 2 else "README.md")
    else:
        print(reference_table())
