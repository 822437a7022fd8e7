"""Air density and stall speed.

Both functions accept floats or CasADi expressions, so the optimiser can make
the stall speed grow with a free UAV mass.
"""

from __future__ import annotations

# ISA troposphere constants
SEA_LEVEL_TEMPERATURE = 288.15   # K
SEA_LEVEL_PRESSURE = 101325.0    # Pa
LAPSE_RATE = 0.0065              # K/m
GAS_CONSTANT = 287.05287         # J/(kg K), dry air
STANDARD_GRAVITY = 9.80665       # m/s^2, the ISA's own
TROPOPAUSE = 11000.0             # m


def isa_density(altitude: float, temperature_offset: float = 0.0) -> float:
    """Air density in kg/m^3 in the ISA troposphere.

    Parameters
    ----------
    altitude : float
        Geopotential altitude in m, 0 to 11000.
    temperature_offset : float
        Deviation from the ISA temperature in K (ISA+dT); the pressure
        follows the standard profile.
    """
    if not 0.0 <= altitude <= TROPOPAUSE:
        raise ValueError(f"altitude {altitude} m is outside the troposphere (0-11000 m)")
    t_isa = SEA_LEVEL_TEMPERATURE - LAPSE_RATE * altitude
    exponent = STANDARD_GRAVITY / (GAS_CONSTANT * LAPSE_RATE)
    pressure = SEA_LEVEL_PRESSURE * (t_isa / SEA_LEVEL_TEMPERATURE) ** exponent
    return pressure / (GAS_CONSTANT * (t_isa + temperature_offset))


def stall_speed(mass, gravity, air_density, wing_area, max_lift_coefficient):
    """v_stall = sqrt(2 m g / (rho A C_L,max)) in m/s."""
    return (2 * mass * gravity / (air_density * wing_area * max_lift_coefficient)) ** 0.5
