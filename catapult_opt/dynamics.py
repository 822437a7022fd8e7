"""The equation of motion of the reeved bungee catapult, as CasADi expressions.

This is the one place where the physics lives.  Position x (m) is measured
along the rail from position (1), where the trolley passes pulley (9); the
trolley starts at x0 > 0 and launches toward negative x, so launch velocities
are negative.  Every force below is the force on the trolley along +x, in N.

The motion is piecewise smooth: the cord branch, the sign of the friction
forces and the moving mass switch at x = 0, at every turning point and at
release.  A `Mode` fixes all of them, so each mode's right-hand side is one
smooth expression with no ``if_else`` and no ``sign``.

Fidelity ``paper`` is the paper's eq. (32)/(35) as printed:

    M x'' = -(|x| + mu d) / (2 r) Fe(x) - T + M g sin(alpha)
            - mu M g cos(alpha) s + mu Cz rho A v^2 / 2 s - s Cx rho A v^2 / 2
            - mu F_BR s                                   (after release)

with r = sqrt(x^2 + d^2), s = sign(v), Fe(x) = n F1(x/2) on the lower
(unloading) curve for x > 0 and n G1(x/2) on the upper (loading) curve for
x < 0, eq. (29); the paper's drag term, written +Cx rho A v^2/(2M), equals the
one here whenever the UAV is aboard (v < 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .hardware import Launcher

#: Names of the numeric parameters, in the order of the parameter vector.
PARAMETERS = (
    "cord_count",        # n, -
    "free_length",       # b0, m
    "stretch",           # start stretch, fraction of b0
    "load_a1", "load_a2", "load_a3",          # loading curve, N/m^k (per cord)
    "unload_a1", "unload_a2", "unload_a3",    # unloading curve, N/m^k (per cord)
    "uav_mass",          # m_UAV, kg
    "trolley_mass",      # m_LT, kg
    "brake_force",       # F_BR, N
    "friction",          # mu, -
    "elevation",         # alpha, rad
    "thrust",            # T, N
    "drag_coefficient",  # Cx, -
    "lift_coefficient",  # Cz, -
    "reference_area",    # A, m^2
    "air_density",       # rho, kg/m^3
    "pulley_offset",     # d, m
    "gravity",           # g, m/s^2
    "release_position",  # x at release, m
)
INDEX = {name: i for i, name in enumerate(PARAMETERS)}

#: Names of the force components returned by `forces`, each in N along +x.
FORCES = ("cords", "rope_friction", "thrust", "gravity", "rail_friction",
          "lift_friction", "drag", "brake")

FIDELITIES = ("paper",)


@dataclass(frozen=True)
class Mode:
    """What is fixed between two events.

    Attributes
    ----------
    aboard : bool
        The UAV is still on the trolley (before release).
    side : int
        +1 while x > 0 (behind pulley 9), -1 while x < 0.
    direction : int
        Sign of the velocity: -1 toward launch, +1 back.
    """

    aboard: bool
    side: int
    direction: int

    def branch(self, fidelity: str) -> str:
        """Which cord curve acts: ``"loading"`` or ``"unloading"``."""
        # The paper picks the branch by the sign of x, eq. (29).
        return "unloading" if self.side > 0 else "loading"


def parameter_values(launcher: Launcher) -> np.ndarray:
    """The parameter vector of a launcher, in SI units (elevation in rad)."""
    u, c, k, e = launcher.uav, launcher.catapult, launcher.cords, launcher.environment
    curves = k.model.scaled_coefficients(k.free_length)
    values = {
        "cord_count": k.count, "free_length": k.free_length, "stretch": k.stretch,
        "uav_mass": u.mass, "trolley_mass": c.trolley_mass, "brake_force": c.brake_force,
        "friction": c.friction, "elevation": np.radians(c.elevation), "thrust": u.thrust,
        "drag_coefficient": u.drag_coefficient, "lift_coefficient": u.lift_coefficient,
        "reference_area": u.reference_area, "air_density": e.air_density,
        "pulley_offset": c.pulley_offset, "gravity": e.gravity,
        "release_position": c.release_position,
    }
    for branch, prefix in (("loading", "load"), ("unloading", "unload")):
        for i, a in enumerate(curves[branch], start=1):
            values[f"{prefix}_a{i}"] = a
    return np.array([float(values[name]) for name in PARAMETERS])


class Params:
    """Named access to a parameter vector (numeric or symbolic)."""

    def __init__(self, vector):
        self.vector = vector

    def __getattr__(self, name: str):
        return self.vector[INDEX[name]]


def start_position(p: Params, fidelity: str):
    """x0 in m: where the trolley starts, with the cords at the start stretch.

    The 2:1 reeving moves the trolley twice as far as the slider, eq. (12).
    """
    return 2 * p.stretch * p.free_length


def moving_mass(p: Params, mode: Mode):
    """Mass in kg accelerated with the trolley."""
    return p.uav_mass + p.trolley_mass if mode.aboard else p.trolley_mass


def cord_force(x, p: Params, mode: Mode, fidelity: str):
    """Fe in N: total force of the n cords on the slider, signed as eq. (29)."""
    prefix = "load" if mode.branch(fidelity) == "loading" else "unload"
    a1, a2, a3 = (getattr(p, f"{prefix}_a{i}") for i in (1, 2, 3))
    x1 = x / 2  # eq. (12): the slider moves half as far as the trolley
    return p.cord_count * (a1 * x1 + a2 * x1**2 + a3 * x1**3)


def forces(x, v, p: Params, mode: Mode, fidelity: str) -> dict:
    """Each force on the trolley in N along +x, by name (see `FORCES`)."""
    s = mode.direction
    r = ca.sqrt(x**2 + p.pulley_offset**2)
    fe = cord_force(x, p, mode, fidelity)
    mass = moving_mass(p, mode)
    dynamic_pressure_area = p.air_density * p.reference_area * v**2 / 2
    aboard = 1.0 if mode.aboard else 0.0
    return {
        # S = Fe/2 along the rope, its rail component S cos(beta), eq. (24), (32)
        "cords": -mode.side * x / (2 * r) * fe,
        # the paper's mu d Fe / (2 r) term: no sign(v), so it can help the motion
        "rope_friction": -p.friction * p.pulley_offset / (2 * r) * fe,
        "thrust": -aboard * p.thrust,
        "gravity": mass * p.gravity * ca.sin(p.elevation),
        "rail_friction": -s * p.friction * mass * p.gravity * ca.cos(p.elevation),
        # lift unloads the rail, so it lowers the friction force
        "lift_friction": aboard * s * p.friction * p.lift_coefficient * dynamic_pressure_area,
        "drag": -aboard * s * p.drag_coefficient * dynamic_pressure_area,
        "brake": -(1.0 - aboard) * s * p.friction * p.brake_force,
    }


def acceleration(x, v, p: Params, mode: Mode, fidelity: str):
    """x'' in m/s^2."""
    return sum(forces(x, v, p, mode, fidelity).values()) / moving_mass(p, mode)


class Dynamics:
    """CasADi functions of one fidelity, built once per mode and cached.

    ``rhs(mode)`` maps ``(y, p)`` with ``y = [x, v]`` to ``[v, a]``;
    ``power(mode)`` maps ``(y, p)`` to the power of each force in W (F v),
    in the order of `FORCES`.
    """

    def __init__(self, fidelity: str = "paper"):
        if fidelity not in FIDELITIES:
            raise ValueError(f"unknown fidelity {fidelity!r}; expected one of {FIDELITIES}")
        self.fidelity = fidelity
        self._y = ca.SX.sym("y", 2)
        self._p = ca.SX.sym("p", len(PARAMETERS))
        self._cache: dict = {}

    def _build(self, mode: Mode) -> tuple[ca.Function, ca.Function]:
        if mode not in self._cache:
            x, v = self._y[0], self._y[1]
            p = Params(self._p)
            f = forces(x, v, p, mode, self.fidelity)
            a = sum(f.values()) / moving_mass(p, mode)
            rhs = ca.Function("rhs", [self._y, self._p], [ca.vertcat(v, a)])
            power = ca.Function("power", [self._y, self._p],
                                [ca.vertcat(*[f[name] * v for name in FORCES])])
            self._cache[mode] = (rhs, power)
        return self._cache[mode]

    def rhs(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> [v, a]`` for one mode."""
        return self._build(mode)[0]

    def power(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> F_i v`` for every force of `FORCES`, in W."""
        return self._build(mode)[1]

    def static_balance(self, x: float, p: np.ndarray, aboard: bool) -> tuple[float, float]:
        """At rest at ``x``: the net driving force and the friction that can hold it, in N.

        Friction terms change sign with the direction of motion and the others
        do not, so the mean over both directions is the driving force and half
        the difference is the largest static friction force.
        """
        side = 1 if x >= 0 else -1
        y = np.array([x, 0.0])
        total = {}
        for s in (1, -1):
            mode = Mode(aboard, side, s)
            a = float(self.rhs(mode)(y, p)[1])
            total[s] = a * float(moving_mass(Params(p), mode))
        return (total[1] + total[-1]) / 2, (total[-1] - total[1]) / 2
