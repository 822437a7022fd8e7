"""Physics warnings: a launch the model computes but that lies outside its range.

The model is the paper's, set up and checked on its example (a 0.25 m pulley
offset on an 8 m stroke, a 15 deg rail, 30 m/s).  Some inputs take it where
its simplifications no longer hold, and some results say so themselves (an
efficiency above 1 is energy created).  Each such case is a `ModelWarning`
naming the key or figure, printed in the reports and the JSON, and an error
under ``--strict``.  The thresholds are the module's constants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import Params, corrections_of, start_position
from .vocabulary import radians_to_degrees

#: deg, the rail elevations of the paper's catapult ("alpha = 7..20 deg")
ELEVATION_RANGE = (7.0, 20.0)
#: the pulley offset d against the stroke x0 beyond which the paper's elongation x/2 is off
#: by more than 5 % ((sqrt(x0^2 + d^2) - d) / 2 against x0 / 2; the paper's example: 3 %)
OFFSET_RATIO = 0.05
#: the gain of the paper's rope-friction term (no sign(v)) as a share of A_C + A_T beyond
#: which it is no longer a small slip (the paper's example: 0.67 %)
ROPE_FRICTION_GAIN = 0.01
#: m/s, release speeds beyond 1.5 x the paper's 30 m/s: its quasi-static cord curves and
#: massless cords and slider (assumptions 2 and 3) are untested there
RELEASE_SPEED = 45.0
#: the energy balance's residual, as a share of A_C + A_T, above which the audit does not
#: close: 100 x the CVODES tolerance (it closes to a few times it), at least 1e-6
RESIDUAL_FACTOR, RESIDUAL_FLOOR = 100.0, 1e-6


@dataclass(frozen=True)
class ModelWarning:
    """A launch outside the model's range.

    Attributes
    ----------
    key : str
        The problem-file key or the figure concerned (``catapult.pulley_offset``,
        ``efficiency``).
    value : float
        Its value, in its unit.
    message : str
        What is wrong, and what to do about it.
    unit : str
        The value's unit.
    """

    key: str
    value: float
    message: str
    unit: str = "-"

    def __str__(self) -> str:
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"{self.key} = {self.value:.4g}{unit}: {self.message}"

    def to_dict(self) -> dict:
        return {"key": self.key, "value": self.value, "unit": self.unit,
                "message": self.message}


def input_warnings(fidelity: str, p: np.ndarray) -> list[ModelWarning]:
    """Warnings from the inputs alone: the parameter vector ``p`` of a design."""
    on = corrections_of(fidelity)
    params = Params(p)
    out = []
    elevation = radians_to_degrees(float(params.elevation))
    lo, hi = ELEVATION_RANGE
    if not lo <= elevation <= hi:
        out.append(ModelWarning("catapult.elevation", elevation, (
            f"outside {lo:g}-{hi:g} deg, the elevations of the paper's catapult, where its "
            "model was set up"), "deg"))
    if "rope_geometry" not in on:
        d, x0 = float(params.pulley_offset), float(start_position(params, fidelity))
        if d > OFFSET_RATIO * x0:
            out.append(ModelWarning("catapult.pulley_offset", d, (
                f"{d / x0:.0%} of the stroke x0 = {x0:.3g} m (more than "
                f"{OFFSET_RATIO:.0%}): the paper's elongation x/2 ignores the rope's angle, "
                "and its rope-friction term (no sign(v)) then pushes the trolley along; "
                "use fidelity full (rope_geometry, rope_friction)"), "m"))
    return out


def result_warnings(fidelity: str, p: np.ndarray, energy, release_speed: float,
                    headwind: float, tolerance: float) -> list[ModelWarning]:
    """Warnings from a simulated launch: its energy audit and its release speed."""
    on = corrections_of(fidelity)
    params = Params(p)
    out = []
    if energy is not None:
        supplied = energy.supplied
        if energy.efficiency > 1:
            out.append(ModelWarning("efficiency", energy.efficiency, (
                "above 1: the launch gets more kinetic energy than the cords and the thrust "
                "supply, so the model has left its range (see the other warnings)")))
        gain = -energy.friction_rope / supplied if supplied > 0 else 0.0
        if "rope_friction" not in on and gain > ROPE_FRICTION_GAIN:
            out.append(ModelWarning("energy.friction_rope", energy.friction_rope, (
                f"the paper's rope-friction term -mu d Fe / (2 r), which carries no "
                f"sign(v), supplies {gain:.1%} of A_C + A_T (more than "
                f"{ROPE_FRICTION_GAIN:.0%}); use fidelity full (rope_friction)"), "J"))
        limit = max(RESIDUAL_FLOOR, RESIDUAL_FACTOR * tolerance)
        residual = abs(energy.residual) / supplied if supplied > 0 else 0.0
        if residual > limit:
            out.append(ModelWarning("energy.residual_relative", residual, (
                f"the energy balance does not close (more than {limit:.1g} of A_C + A_T): "
                "the integration is not accurate; tighten simulation.tolerance or "
                "simulation.step")))
    if release_speed > RELEASE_SPEED:
        out.append(ModelWarning("release.speed", release_speed, (
            f"beyond {RELEASE_SPEED:g} m/s (1.5 x the paper's 30 m/s): its quasi-static "
            "cord curves and massless cords and slider are untested there"), "m/s"))
    decay = float(params.thrust_decay)
    if "thrust_decay" in on and decay > 0 and (release_speed + headwind) * decay > 1:
        out.append(ModelWarning("uav.thrust_zero_speed", 1 / decay, (
            f"below the release airspeed {release_speed + headwind:.3g} m/s: eq. (20) "
            "then makes the thrust negative, a drag it was not fitted for"), "m/s"))
    return out
