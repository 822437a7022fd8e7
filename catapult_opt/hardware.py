"""The launcher's hardware and its requirements, in SI units.

These dataclasses are what a problem file describes; `dynamics` turns them
into the numbers of the equation of motion.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .atmosphere import stall_speed
from .cords import CordModel


@dataclass(frozen=True)
class Uav:
    """The aircraft on the trolley.

    Attributes
    ----------
    mass : float
        Launch mass m_UAV in kg.
    thrust : float
        Propeller thrust T in N (T0, the static thrust, when ``thrust_zero_speed``
        is given).
    drag_coefficient, lift_coefficient : float
        C_x and C_z during the launch run, on ``reference_area``.
    reference_area : float
        Wing area A in m^2.
    stall_speed : float or None
        v_stall in m/s; if None it follows from ``max_lift_coefficient``.
    max_lift_coefficient : float or None
        C_L,max for the stall speed ``sqrt(2 m g / (rho A C_L,max))``.
    thrust_zero_speed : float or None
        v_S in m/s of the paper's eq. (20), ``T = T0 (1 - v/v_S)``.
    """

    mass: float
    thrust: float
    drag_coefficient: float
    lift_coefficient: float
    reference_area: float
    stall_speed: float | None = None
    max_lift_coefficient: float | None = None
    thrust_zero_speed: float | None = None


@dataclass(frozen=True)
class Catapult:
    """Rail, trolley, rope geometry and brake.

    Attributes
    ----------
    trolley_mass : float
        m_LT in kg.
    elevation : float
        Rail elevation alpha in degrees.
    friction : float
        Sliding friction coefficient mu of trolley and brake on the rail.
    pulley_offset : float
        d in m: distance of pulley (9) from the rail at position (1).
    brake_force : float
        F_BR in N: normal force of the friction brake after release.
    release_position : float
        x in m where the trolley opens (negative: past position (1)).
    slider_mass, travelling_pulley_mass : float
        kg moving with the slider (fidelity full, correction effective_mass).
    travelling_pulley_inertia, fixed_pulley_inertia : float
        kg m^2 of the travelling pulley (7) and of pulley (9) about their axles.
    travelling_pulley_radius, fixed_pulley_radius : float or None
        m, where the rope runs on those pulleys (needed with an inertia).
    rope_mass : float
        kg of the steel rope that runs, trolley to travelling pulley.
    """

    trolley_mass: float
    elevation: float
    friction: float
    pulley_offset: float
    brake_force: float
    release_position: float
    slider_mass: float = 0.0
    travelling_pulley_mass: float = 0.0
    travelling_pulley_inertia: float = 0.0
    travelling_pulley_radius: float | None = None
    fixed_pulley_inertia: float = 0.0
    fixed_pulley_radius: float | None = None
    rope_mass: float = 0.0


@dataclass(frozen=True)
class CordSet:
    """The double set of elastic cords.

    Attributes
    ----------
    count : int
        n, the number of cords.
    free_length : float
        b0 in m, a cord's unstretched length.
    stretch : float
        Start stretch as a fraction of b0 (0.8: 80 %).
    model : CordModel
        The cords' force-elongation curves.
    mass : float
        kg, all the cords together (fidelity full, correction effective_mass).
    pre_stretch : float
        Elongation at position (1) as a fraction of b0 (correction rope_geometry).
    force_scale : float
        Multiplies every cord's force, loading and unloading (temperature,
        ageing, batch scatter).
    mass_per_cord : float
        kg of one cord (instead of ``mass``): the cords' inertia then scales
        with the count, also when the count is a design variable.
    """

    count: int
    free_length: float
    stretch: float
    model: CordModel
    mass: float = 0.0
    pre_stretch: float = 0.0
    force_scale: float = 1.0
    mass_per_cord: float = 0.0


@dataclass(frozen=True)
class Environment:
    """Air and gravity.

    Attributes
    ----------
    air_density : float
        rho in kg/m^3.
    gravity : float
        g in m/s^2.
    altitude : float or None
        m above sea level when the density came from the ISA troposphere.
    temperature_offset : float
        K, ISA + dT, with ``altitude``.
    headwind : float
        m/s along the launch direction (negative: a tailwind); the release-speed
        requirement is on the airspeed, ground speed plus headwind.
    """

    air_density: float = 1.225
    gravity: float = 9.81
    altitude: float | None = None
    temperature_offset: float = 0.0
    headwind: float = 0.0


@dataclass(frozen=True)
class Requirements:
    """What a launch must achieve.

    Attributes
    ----------
    max_acceleration : float
        Limit on the trolley's acceleration in g while the UAV is aboard.
    stall_margin : float
        Release speed must be at least this times the stall speed.
    max_rail_length : float or None
        Longest rail in m the design may need.
    max_rope_tension : float or None
        Largest rope tension S in N the rope and pulleys may carry.
    max_trolley_deceleration : float or None
        Limit in g on the trolley's deceleration after release.
    """

    max_acceleration: float = 10.0
    stall_margin: float = 1.15
    max_rail_length: float | None = None
    max_rope_tension: float | None = None
    max_trolley_deceleration: float | None = None


@dataclass(frozen=True)
class Launcher:
    """Everything physical about one launch."""

    uav: Uav
    catapult: Catapult
    cords: CordSet
    environment: Environment

    def stall_speed(self) -> float:
        """v_stall in m/s: given, or from C_L,max, wing area, density and mass."""
        if self.uav.stall_speed is not None:
            return self.uav.stall_speed
        u, e = self.uav, self.environment
        return stall_speed(u.mass, e.gravity, e.air_density, u.reference_area,
                           u.max_lift_coefficient)

    def with_values(self, **changes: float) -> Launcher:
        """A copy with dotted-path fields changed, e.g. ``{"uav.mass": 160}``."""
        parts = {"uav": self.uav, "catapult": self.catapult, "cords": self.cords,
                 "environment": self.environment}
        for path, value in changes.items():
            group, field = path.split(".")
            parts[group] = replace(parts[group], **{field: value})
        return Launcher(**parts)
