"""The ``uncertainty`` section: how a problem's inputs scatter, and samples of them.

Each entry names a numeric input of ``uav``, ``catapult``, ``cords`` or
``environment`` by its dotted path and gives its distribution in the key's
own unit::

    uncertainty:
      cords.force_scale: {uniform: [0.95, 1.05]}      # cords +-5 %
      uav.mass: {normal: [175.0, 3.0]}                # kg: mean, standard deviation
      environment.headwind: {truncated_normal: [0.0, 2.0, -5.0, 5.0]}  # m/s: mean, sd, lo, hi
      catapult.friction: {triangular: [0.08, 0.1, 0.13]}              # lo, mode, hi

The inputs scatter independently.  Each input draws from its own stream of
random numbers, seeded by the run's seed and the input's path, so that the
samples of one input do not change when another is added or the order of the
entries changes.

A design variable of the ``optimise`` section may scatter too (a release
position set to a tolerance, a UAV whose mass varies with its payload): the
reliability check simulates the design as the file gives it, and the
distribution is about the values written in it, not about an optimum.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from .errors import excerpt
from .schema import Number, _did_you_mean, is_finite_number, leaf_spec, walk

#: the sections whose numeric inputs may scatter
SCATTERING = ("uav", "catapult", "cords", "environment")
#: a truncated normal whose interval holds less of the normal than this is refused
MIN_ACCEPTANCE = 1e-3


@dataclass(frozen=True)
class Kind:
    """A family of distributions: its name in a file and its parameters, in order."""

    name: str
    parameters: tuple[str, ...]

    @property
    def form(self) -> str:
        return f"{{{self.name}: [{', '.join(self.parameters)}]}}"


KINDS = {k.name: k for k in (
    Kind("normal", ("mean", "sd")),
    Kind("uniform", ("lo", "hi")),
    Kind("truncated_normal", ("mean", "sd", "lo", "hi")),
    Kind("triangular", ("lo", "mode", "hi")),
)}
FORMS = ", ".join(k.form for k in KINDS.values())


def _normal_cdf(z: float) -> float:
    return 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))


@dataclass(frozen=True)
class Distribution:
    """How one input scatters.

    Attributes
    ----------
    path : str
        The input's dotted problem-file path.
    kind : str
        A key of `KINDS`.
    values : tuple of float
        The parameters of `KINDS[kind]`, in the key's unit.
    unit : str
        The key's unit.
    """

    path: str
    kind: str
    values: tuple[float, ...]
    unit: str

    @property
    def named(self) -> dict:
        return dict(zip(KINDS[self.kind].parameters, self.values))

    @property
    def centre(self) -> float:
        """The mean (normal kinds), the middle (uniform) or the mode (triangular)."""
        v = self.named
        if self.kind == "uniform":
            return (v["lo"] + v["hi"]) / 2
        return v["mode"] if self.kind == "triangular" else v["mean"]

    def describe(self) -> str:
        """``"normal: mean 175, sd 3 kg"``."""
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"{self.kind}: " + ", ".join(f"{k} {v:g}" for k, v in self.named.items()) + unit

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent draws."""
        v = self.named
        if self.kind == "normal":
            return rng.normal(v["mean"], v["sd"], n)
        if self.kind == "uniform":
            return rng.uniform(v["lo"], v["hi"], n)
        if self.kind == "triangular":
            if v["lo"] == v["hi"]:
                return np.full(n, v["lo"])
            return rng.triangular(v["lo"], v["mode"], v["hi"], n)
        # truncated normal: by rejection, in blocks (the acceptance is at least MIN_ACCEPTANCE)
        if v["sd"] == 0:
            return np.full(n, v["mean"])
        out = np.empty(0)
        while out.size < n:
            draw = rng.normal(v["mean"], v["sd"], max(2 * (n - out.size), 64))
            out = np.concatenate([out, draw[(draw >= v["lo"]) & (draw <= v["hi"])]])
        return out[:n]


@dataclass(frozen=True)
class Uncertainty:
    """The validated ``uncertainty`` section: one `Distribution` per scattering input."""

    inputs: tuple[Distribution, ...]

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(d.path for d in self.inputs)

    def sample(self, n: int, seed: int) -> dict[str, np.ndarray]:
        """``n`` samples of every input, path -> array; the same for the same seed."""
        out = {}
        for d in self.inputs:
            stream = np.random.SeedSequence([int(seed), zlib.crc32(d.path.encode())])
            out[d.path] = d.sample(np.random.default_rng(stream), n)
        return out

    def to_dict(self) -> dict:
        return {d.path: {d.kind: list(d.values), "unit": d.unit} for d in self.inputs}


def scattering_keys() -> list[str]:
    """The dotted paths that may scatter: the non-integer numbers of `SCATTERING`."""
    return [path for path, spec in walk() if path.split(".")[0] in SCATTERING
            and isinstance(spec, Number) and not spec.integer]


def parse(node, full_only: dict, fidelity: str, errors: list[str]) -> Uncertainty | None:
    """The ``uncertainty`` section from its file value; faults go to ``errors``.

    Parameters
    ----------
    node : object
        The section as read from the file ({} for an empty one).
    full_only : dict
        Inputs used only by fidelity full (path -> correction): they cannot
        scatter under fidelity paper.
    fidelity : str
        The problem's fidelity.
    errors : list of str
        Receives one message per fault, each naming its key.
    """
    keys = scattering_keys()
    if not isinstance(node, dict) or not node:
        errors.append(f"uncertainty = {excerpt(node)}: empty section; expected at least one input, "
                      f"as <path>: {{normal: [mean, sd]}} (forms: {FORMS}), e.g. "
                      "uav.mass: {normal: [175.0, 3.0]}")
        return None
    inputs = []
    for path, spec in node.items():
        where = f"uncertainty.{path}"
        path = str(path)
        if path not in keys:
            errors.append(_not_scattering(where, path, keys))
            continue
        if fidelity == "paper" and path in full_only:
            errors.append(f"{where}: {path} is used only by fidelity full (correction "
                          f"{full_only[path]}); set fidelity: full, or remove it")
            continue
        dist = _distribution(where, path, spec, errors)
        if dist is not None:
            inputs.append(dist)
    return Uncertainty(tuple(inputs)) if len(inputs) == len(node) else None


def _not_scattering(where: str, path: str, keys: list[str]) -> str:
    try:
        spec = leaf_spec(path)
    except (KeyError, AttributeError):
        hint = _did_you_mean(path, keys)
        return (f"{where}: unknown key{hint}; expected a numeric input of "
                f"{', '.join(SCATTERING)}, such as {', '.join(keys[:4])}, ...")
    if isinstance(spec, Number) and spec.integer:
        return (f"{where}: {path} is an integer and cannot scatter continuously; give "
                "it its value in the file and scatter a continuous input instead")
    return (f"{where}: {path} is not an input that can scatter; expected a numeric key "
            f"of {', '.join(SCATTERING)}")


def _distribution(where: str, path: str, spec, errors: list[str]) -> Distribution | None:
    leaf = leaf_spec(path)
    unit = leaf.unit
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in KINDS:
        hint = ""
        if isinstance(spec, dict) and len(spec) == 1:
            hint = _did_you_mean(str(next(iter(spec))), KINDS)
        errors.append(f"{where} = {excerpt(spec)}: expected one distribution{hint}, one of {FORMS} "
                      f"(in {unit})")
        return None
    name, values = next(iter(spec.items()))
    kind = KINDS[name]
    where = f"{where}.{name}"
    if (not isinstance(values, list) or len(values) != len(kind.parameters) or not all(
            is_finite_number(x) for x in values)):
        errors.append(f"{where} = {excerpt(values)}: expected [{', '.join(kind.parameters)}], "
                      f"{len(kind.parameters)} finite numbers (in {unit})")
        return None
    dist = Distribution(path, name, tuple(float(x) for x in values), unit)
    v = dist.named
    before = len(errors)
    if v.get("sd", 0.0) < 0:
        errors.append(f"{where}: sd = {v['sd']!r} is negative; expected a standard "
                      f"deviation >= 0 ({unit})")
    if "lo" in v and v["lo"] > v["hi"]:
        errors.append(f"{where}: lo = {v['lo']!r} is above hi = {v['hi']!r}")
    elif name == "triangular" and not v["lo"] <= v["mode"] <= v["hi"]:
        errors.append(f"{where}: mode = {v['mode']!r} is outside [lo, hi] = "
                      f"[{v['lo']!r}, {v['hi']!r}]")
    elif name == "truncated_normal" and len(errors) == before:
        if v["sd"] == 0 and not v["lo"] <= v["mean"] <= v["hi"]:
            errors.append(f"{where}: with sd = 0 the mean {v['mean']!r} must lie in [lo, hi]")
        elif v["sd"] > 0:
            kept = (_normal_cdf((v["hi"] - v["mean"]) / v["sd"])
                    - _normal_cdf((v["lo"] - v["mean"]) / v["sd"]))
            if kept < MIN_ACCEPTANCE:
                errors.append(f"{where}: [lo, hi] = [{v['lo']!r}, {v['hi']!r}] holds only "
                              f"{kept:.1e} of the normal (mean {v['mean']!r}, sd "
                              f"{v['sd']!r}); expected an interval nearer the mean")
    if len(errors) > before:
        return None
    problem = leaf.check(dist.centre)
    if problem:
        errors.append(f"{where}: its centre {dist.centre!r} is not a valid value of {path}: "
                      f"{problem}")
        return None
    return dist
