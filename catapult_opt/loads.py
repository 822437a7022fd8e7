"""The loads the structure must carry, from a simulated launch.

Every figure comes from `dynamics.loads` and `dynamics.Dynamics.static_balance`,
evaluated on the simulation's samples in each sample's own mode: the same
force expressions that drive the motion.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .dynamics import FORCES, friction_forces
from .phases import LAUNCH
from .simulation import Trajectory

#: figure -> (unit, label), in the order reported
LOAD_FIGURES = {
    "hold_back_load": ("N", "hold-back (safety pin) load at the start"),
    "peak_cord_tension": ("N", "peak cord tension, all cords (anchor and slider)"),
    "peak_rope_tension": ("N", "peak rope tension S"),
    "peak_pulley_load": ("N", "peak load on pulley (9)"),
    "peak_brake_power": ("W", "peak brake power"),
    "brake_energy": ("J", "brake energy"),
    "peak_trolley_deceleration_g": ("g", "peak trolley deceleration after release"),
    "peak_slider_speed": ("m/s", "peak slider speed"),
}


@dataclass(frozen=True)
class StructuralLoads:
    """The loads of one launch, to the end of its simulation (``until``).

    Attributes
    ----------
    hold_back_load : float
        N: the force the safety pin holds before the launch: cords, thrust,
        gravity (and the air, in a wind) along the rail in the launch's mode,
        with no help from friction.
    peak_cord_tension : float
        N: n F(x1), the double set's largest pull on its anchor and on the
        slider (and the travelling pulley (7), which carries both rope legs).
    peak_rope_tension : float
        N: S = n F(x1) / 2, eq. (24).
    peak_pulley_load : float
        N: the largest resultant of the rope's two legs on pulley (9).
    peak_brake_power, brake_energy : float
        W and J the friction brake absorbs after release.
    peak_trolley_deceleration_g : float
        g: the trolley's largest |acceleration| once the UAV has gone.
    peak_slider_speed : float
        m/s.
    until : str
        ``"rest"`` or the last event the simulation reached (``"farthest"``).
    """

    hold_back_load: float
    peak_cord_tension: float
    peak_rope_tension: float
    peak_pulley_load: float
    peak_brake_power: float
    brake_energy: float
    peak_trolley_deceleration_g: float
    peak_slider_speed: float
    until: str

    def to_dict(self) -> dict:
        return asdict(self)


def structural_loads(trajectory: Trajectory) -> StructuralLoads:
    """The loads of a simulated launch (see `StructuralLoads`)."""
    values = trajectory.loads()
    dynamics = trajectory._dynamics
    # the pin holds the trolley at the start in the launch's mode (the cords on the
    # curve the launch starts on), with no help from friction
    at_rest = np.asarray(dynamics.forces(LAUNCH.mode)([trajectory.start_position, 0.0],
                                                     trajectory.parameters)).ravel()
    friction = friction_forces(dynamics.fidelity)
    drive = sum(f for name, f in zip(FORCES, at_rest) if name not in friction)
    after = ~trajectory.aboard
    decel = (float(np.max(np.abs(trajectory.a[after]))) / trajectory.gravity
             if after.any() else float("nan"))
    last = trajectory.events[-1]["kind"] if trajectory.events else "start"
    return StructuralLoads(
        hold_back_load=max(-drive, 0.0),
        peak_cord_tension=float(np.max(values["cord_tension"])),
        peak_rope_tension=float(np.max(values["rope_tension"])),
        peak_pulley_load=float(np.max(values["pulley_load"])),
        peak_brake_power=float(np.max(values["brake_power"])),
        brake_energy=float(-trajectory.work[-1, FORCES.index("brake")]),
        peak_trolley_deceleration_g=decel,
        peak_slider_speed=float(np.max(values["slider_speed"])),
        until=last)
