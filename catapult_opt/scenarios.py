"""Named scenarios of a robust design: the problem-file ``scenarios`` section.

A scenario is a set of overrides of numeric keys (``cold: {cords.force_scale:
1.05}``) applied to the problem as given, which is itself the scenario
``nominal``.  One design must meet every requirement in every scenario: the
optimiser stacks one launch per scenario in its NLP and verifies each.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import excerpt
from .limits import MAX_SCENARIOS
from .schema import Number, _did_you_mean, is_finite_number, walk
from .vocabulary import DESIGN_VARIABLES

NOMINAL = "nominal"
#: the sections whose numeric keys a scenario may override
OVERRIDABLE = ("uav", "catapult", "cords", "environment", "requirements")


@dataclass(frozen=True)
class Scenario:
    """One named case: its overrides of problem-file keys, in their own units."""

    name: str
    overrides: dict


def overridable_paths() -> dict[str, Number]:
    """Every key a scenario may override, with its schema entry."""
    return {path: spec for path, spec in walk() if isinstance(spec, Number)
            and path.split(".")[0] in OVERRIDABLE}


def parse(section, values: dict, errors: list[str]) -> tuple[Scenario, ...]:
    """The scenarios of a validated problem's ``scenarios`` section (None: none).

    Checks what the section alone can say: names, keys, numbers; each
    scenario's problem is validated as a whole by the loader.
    """
    if section is None:
        return ()
    if not isinstance(section, dict) or not section:
        errors.append(f"scenarios = {excerpt(section)}: expected a mapping of scenario names to "
                      "overrides, e.g. cold: {cords.force_scale: 1.05}")
        return ()
    if len(section) > MAX_SCENARIOS:
        errors.append(f"scenarios: {len(section)} scenarios, more than the {MAX_SCENARIOS} a "
                      "robust design may have besides the nominal one (each adds a launch to "
                      "the NLP; docs/limits.md)")
        return ()
    paths = overridable_paths()
    free = set((values.get("optimise") or {}).get("variables") or {})
    out = []
    for name, overrides in section.items():
        where = f"scenarios.{name}"
        if not isinstance(name, str) or not name.strip() or name == NOMINAL:
            errors.append(f"{where}: expected a name other than {NOMINAL!r} (the problem as "
                          "given is the nominal scenario)")
            continue
        if not isinstance(overrides, dict) or not overrides:
            errors.append(f"{where} = {excerpt(overrides)}: expected a mapping of numeric keys to "
                          "values, e.g. {cords.force_scale: 0.95}")
            continue
        good = {}
        for path, value in overrides.items():
            key = f"{where}.{path}"
            if path in DESIGN_VARIABLES and path in free:
                errors.append(f"{key}: {path} is a design variable (optimise.variables), "
                              "shared by every scenario; a scenario cannot set it")
            elif path not in paths:
                hint = _did_you_mean(str(path), paths)
                errors.append(f"{key}: not a numeric key of {', '.join(OVERRIDABLE)}{hint}")
            elif not is_finite_number(value):
                errors.append(f"{key} = {excerpt(value)}: expected a finite number "
                              f"({paths[path].unit})")
            else:
                good[path] = value
        out.append(Scenario(str(name), good))
    return tuple(out)


def problems(problem) -> list[tuple[str, object]]:
    """``(name, Problem)`` of every scenario, the nominal one first.

    Each scenario's problem is the nominal one with its overrides applied and
    no scenarios of its own.
    """
    out = [(NOMINAL, problem)]
    if not problem.scenarios:
        return out
    base = problem.without_scenarios()
    return out + [(s.name, base.with_values(s.overrides)) for s in problem.scenarios]
