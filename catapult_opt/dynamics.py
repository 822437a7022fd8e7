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

Fidelity ``full`` applies the corrections of `CORRECTIONS`, each switchable
(``full[rope_geometry,mirror]`` names the ones that are on; ``full`` is all
of them, ``full[]`` none, which is the paper's model exactly):

    rope_geometry   x1 = (r - d)/2 + e_pre b0 instead of x/2; start x0 from it
    hysteresis      loading curve while the cords stretch (x v > 0), unloading
                    while they contract, instead of by the sign of x
    rope_friction   -mu S sin(beta) sign(v), S = Fe/2: opposes the motion
    mirror          for x < 0 the cord force is the mirror, -n G1(x1)
    thrust_decay    T = T0 (1 - |v|/v_S), eq. (20), when v_S is given
    effective_mass  slider, pulleys, rope and cords: M(x) x'' + M'(x) v^2/2 = F
    atmosphere      rho from the ISA troposphere at environment.altitude
                    (applied when the problem is loaded; see `problem`)

The cords can only pull: their tension n F(x1) is a polynomial of the
elongation, and x1 >= e_pre b0 >= 0 for every x under the rope geometry
(r >= d), and x1 = |x|/2 >= 0 under the mirror, so it is never evaluated at
a negative (slack) elongation; `problem` rejects e_pre < 0 and cord curves
that are negative on their range.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from .hardware import Launcher
from .vocabulary import DESIGN_VARIABLES

#: Names of the numeric parameters, in the order of the parameter vector.
PARAMETERS = (
    "cord_count",        # n, -
    "free_length",       # b0, m
    "stretch",           # start stretch, fraction of b0
    "load_a1", "load_a2", "load_a3",          # loading curve, N/m^k, of the measured cord
    "unload_a1", "unload_a2", "unload_a3",    # unloading curve, N/m^k, of the measured cord
    "reference_length",  # m, free length of the cord the curves were measured on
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
    "force_scale",       # -, multiplies every cord's force (temperature, ageing, scatter)
    "headwind",          # m/s along the launch (negative: a tailwind); the air's speed is +x
    # used by fidelity full only (zero leaves the paper's model unchanged)
    "pre_stretch",       # e_pre, cords' elongation at position (1), fraction of b0
    "thrust_decay",      # 1/v_S, s/m; 0: constant thrust
    "slider_speed_mass", # kg moving at the slider's speed: slider, pulley, cords/3, I/R^2
    "rope_speed_mass",   # kg moving at the rope's speed: running rope, I/R^2 of pulley 9
    "mass_per_cord",     # kg of one cord; n of them count n m / 3 at the slider's speed
)
INDEX = {name: i for i, name in enumerate(PARAMETERS)}

#: Names of the force components returned by `forces`, each in N along +x.
FORCES = ("cords", "rope_friction", "thrust", "gravity", "rail_friction",
          "lift_friction", "drag", "brake")

#: The corrections of fidelity ``full``, each switchable on its own.
CORRECTIONS = ("rope_geometry", "hysteresis", "rope_friction", "mirror", "thrust_decay",
               "effective_mass", "atmosphere")


def fidelity_name(base: str, corrections=CORRECTIONS) -> str:
    """The canonical fidelity string: ``paper``, ``full`` or ``full[a,b]``.

    A string keeps fidelities hashable and printable, so simulators and NLPs
    are cached per set of corrections with no change to their code.
    """
    if base == "paper":
        return "paper"
    on = [c for c in CORRECTIONS if c in set(corrections)]
    return "full" if len(on) == len(CORRECTIONS) else f"full[{','.join(on)}]"


@cache
def corrections_of(fidelity: str) -> frozenset:
    """The corrections a fidelity string switches on (``paper``: none)."""
    if fidelity == "paper":
        return frozenset()
    if fidelity == "full":
        return frozenset(CORRECTIONS)
    if fidelity.startswith("full[") and fidelity.endswith("]"):
        names = [c for c in fidelity[5:-1].split(",") if c]
        unknown = set(names) - set(CORRECTIONS)
        if not unknown:
            return frozenset(names)
    raise ValueError(f"unknown fidelity {fidelity!r}; expected 'paper', 'full' or "
                     f"'full[...]' with corrections from {CORRECTIONS}")


def _on(fidelity: str, correction: str) -> bool:
    return correction in corrections_of(fidelity)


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
        if _on(fidelity, "hysteresis"):
            # the elongation grows with |x|, so it grows while x and v share a sign
            return "loading" if self.side * self.direction > 0 else "unloading"
        # The paper picks the branch by the sign of x, eq. (29).
        return "unloading" if self.side > 0 else "loading"


def side_of(x: float) -> int:
    """The `Mode.side` of a position: +1 behind pulley (9) (position (1) included), else -1."""
    return 1 if x >= 0 else -1


def parameter_values(launcher: Launcher) -> np.ndarray:
    """The parameter vector of a launcher, in SI units (elevation in rad)."""
    u, c, k, e = launcher.uav, launcher.catapult, launcher.cords, launcher.environment
    values = {
        "cord_count": k.count, "free_length": k.free_length, "stretch": k.stretch,
        "reference_length": k.model.reference_length,
        "uav_mass": u.mass, "trolley_mass": c.trolley_mass, "brake_force": c.brake_force,
        "friction": c.friction,
        "elevation": DESIGN_VARIABLES["catapult.elevation"].to_si(c.elevation),
        "thrust": u.thrust,
        "drag_coefficient": u.drag_coefficient, "lift_coefficient": u.lift_coefficient,
        "reference_area": u.reference_area, "air_density": e.air_density,
        "pulley_offset": c.pulley_offset, "gravity": e.gravity,
        "release_position": c.release_position,
        "force_scale": k.force_scale, "headwind": e.headwind,
        "pre_stretch": k.pre_stretch,
        "thrust_decay": 0.0 if u.thrust_zero_speed is None else 1.0 / u.thrust_zero_speed,
        # a pulley of inertia I whose rim runs at speed w stores I/R^2 w^2 / 2:
        # the travelling pulley's rim runs at the slider's speed relative to its
        # axle, pulley (9)'s at the rope's; a cord fixed at one end stores a third
        # of its mass at its free end's speed
        "slider_speed_mass": (c.slider_mass + c.travelling_pulley_mass + k.mass / 3
                              + _rotor(c.travelling_pulley_inertia, c.travelling_pulley_radius)),
        "rope_speed_mass": c.rope_mass + _rotor(c.fixed_pulley_inertia, c.fixed_pulley_radius),
        "mass_per_cord": k.mass_per_cord,
    }
    for branch, prefix in (("loading", "load"), ("unloading", "unload")):
        for i, a in enumerate(getattr(k.model, branch).coefficients, start=1):
            values[f"{prefix}_a{i}"] = a
    return np.array([float(values[name]) for name in PARAMETERS])


def _rotor(inertia: float, radius: float | None) -> float:
    """I / R^2 in kg: a pulley's inertia as a mass at its rim's speed."""
    return 0.0 if inertia == 0.0 else inertia / radius**2


class Params:
    """Named access to a parameter vector (numeric or symbolic)."""

    def __init__(self, vector):
        self.vector = vector

    def __getattr__(self, name: str):
        return self.vector[INDEX[name]]


def start_position(p: Params, fidelity: str):
    """x0 in m: where the trolley starts, with the cords at the start stretch.

    The 2:1 reeving moves the trolley twice as far as the slider, eq. (12);
    under the rope geometry the rope length sqrt(x^2 + d^2) - d is what
    the slider's travel doubles, counted from the pre-stretch at x = 0.
    """
    if _on(fidelity, "rope_geometry"):
        d = p.pulley_offset
        return ca.sqrt((2 * (p.stretch - p.pre_stretch) * p.free_length + d) ** 2 - d**2)
    return 2 * p.stretch * p.free_length


def moving_mass(p: Params, mode: Mode):
    """Mass in kg of the trolley (and the UAV while aboard), at the trolley's speed."""
    return p.uav_mass + p.trolley_mass if mode.aboard else p.trolley_mass


def rope_speed_ratio_squared(x, p: Params, fidelity: str):
    """(rope speed / trolley speed)^2 and its derivative in x (1/m).

    The rope runs at dr/dt = (x / r) v under the rope geometry, at |v| with
    the paper's x1 = x/2.
    """
    if not _on(fidelity, "rope_geometry"):
        return 1.0, 0.0
    d2 = p.pulley_offset**2
    r2 = x**2 + d2
    return x**2 / r2, 2 * x * d2 / r2**2


def effective_mass(x, p: Params, mode: Mode, fidelity: str):
    """M(x) and M'(x): kinetic energy = M(x) v^2 / 2, in kg and kg/m.

    The slider, the travelling pulley and the cords move at half the rope's
    speed (the 2:1 reeving), so their masses count a quarter.  The cords given
    per cord count n m / 3 (a third at their free end's speed), symbolic in
    n, so that a free cord count carries its cords' inertia with it.
    """
    m = moving_mass(p, mode)
    if not _on(fidelity, "effective_mass"):
        return m, 0.0
    q2, dq2 = rope_speed_ratio_squared(x, p, fidelity)
    slider = p.slider_speed_mass + p.cord_count * p.mass_per_cord / 3
    machine = slider / 4 + p.rope_speed_mass
    return m + machine * q2, machine * dq2


def elongation(x, p: Params, mode: Mode, fidelity: str):
    """x1 in m: one cord's elongation, >= 0 for every x (see the module notes)."""
    if _on(fidelity, "rope_geometry"):
        d = p.pulley_offset
        return (ca.sqrt(x**2 + d**2) - d) / 2 + p.pre_stretch * p.free_length
    return mode.side * x / 2  # |x|/2, eq. (12): the slider moves half as far


def cord_force(x, p: Params, mode: Mode, fidelity: str):
    """Fe in N: total force of the n cords on the slider, signed as eq. (29).

    Positive for x > 0.  For x < 0 the mirror is ``-n G1(x1)``; the paper's
    printed polynomial instead evaluates the curve at the signed elongation
    -x1, so its x1^2 term keeps its sign.
    """
    prefix = "load" if mode.branch(fidelity) == "loading" else "unload"
    a1, a2, a3 = (getattr(p, f"{prefix}_a{i}") for i in (1, 2, 3))

    def curve(e):
        # a cord of free length b0 at elongation e is at the strain of the measured
        # cord (reference length L) at e L / b0: its curve is the measured one scaled
        m = e * (p.reference_length / p.free_length)
        return p.force_scale * p.cord_count * (m * (a1 + m * (a2 + m * a3)))

    if not (_on(fidelity, "rope_geometry") or _on(fidelity, "mirror")):
        return curve(x / 2)  # the paper, eq. (12) and (35), as printed
    x1 = elongation(x, p, mode, fidelity)
    if _on(fidelity, "mirror"):
        return mode.side * curve(x1)
    return curve(mode.side * x1)


def cord_tension(x, p: Params, mode: Mode, fidelity: str):
    """n F(x1) in N: the cords' pull on the slider, the rope tension S times two."""
    return mode.side * cord_force(x, p, mode, fidelity)


def friction_forces(fidelity: str) -> tuple[str, ...]:
    """The forces of `FORCES` that are friction: they change sign with the motion.

    The paper's rope-normal term has no sign(v) and so is not among them
    unless the rope_friction correction is on.
    """
    names = ("rail_friction", "lift_friction", "brake")
    return (*names, "rope_friction") if _on(fidelity, "rope_friction") else names


#: the loads on the structure that `loads` returns, with their units
LOADS = {"cord_tension": "N", "rope_tension": "N", "pulley_load": "N", "brake_power": "W",
         "slider_speed": "m/s"}


def loads(x, v, p: Params, mode: Mode, fidelity: str) -> dict:
    """The loads on the structure in one state (see `LOADS`), from the motion's own forces.

    - ``cord_tension``: n F(x1), the double set's pull on its anchor and on the
      slider; the travelling pulley (7) carries it, its two rope legs side by side;
    - ``rope_tension``: S = n F(x1) / 2, eq. (24);
    - ``pulley_load``: the resultant of the rope's two legs on pulley (9),
      S |u_trolley + u_slider| = S sqrt(2 + 2 x / r), the leg to the slider
      taken parallel to the rail (2 S at the start, the rope doubled back);
    - ``brake_power``: the power the brake absorbs, -F_brake v, W;
    - ``slider_speed``: half the rope's speed (2:1 reeving), m/s.
    """
    r = ca.sqrt(x**2 + p.pulley_offset**2)
    tension = cord_tension(x, p, mode, fidelity)
    q2, _ = rope_speed_ratio_squared(x, p, fidelity)
    return {"cord_tension": tension, "rope_tension": tension / 2,
            "pulley_load": tension / 2 * ca.sqrt(2 + 2 * x / r),
            "brake_power": -forces(x, v, p, mode, fidelity)["brake"] * v,
            "slider_speed": ca.sqrt(q2) * ca.fabs(v) / 2}


def forces(x, v, p: Params, mode: Mode, fidelity: str) -> dict:
    """Each force on the trolley in N along +x, by name (see `FORCES`)."""
    s = mode.direction
    r = ca.sqrt(x**2 + p.pulley_offset**2)
    fe = cord_force(x, p, mode, fidelity)
    mass = moving_mass(p, mode)
    # the air's velocity relative to the UAV, along +x: the headwind blows toward +x, so
    # a launch (v < 0) meets it at w - v = w + |v|, the airspeed along the launch
    air = p.headwind - v
    half_rho_area = p.air_density * p.reference_area / 2
    aboard = 1.0 if mode.aboard else 0.0
    if _on(fidelity, "rope_friction"):
        # the normal component S sin(beta) = S d / r presses the trolley on the
        # rail; its friction opposes the motion
        rope_friction = -s * p.friction * p.pulley_offset / (2 * r) * mode.side * fe
    else:
        # the paper's mu d Fe / (2 r) term: no sign(v), so it can help the motion
        rope_friction = -p.friction * p.pulley_offset / (2 * r) * fe
    thrust = p.thrust
    if _on(fidelity, "thrust_decay"):
        thrust = p.thrust * (1 - air * p.thrust_decay)  # eq. (20), on the airspeed
    return {
        # S = Fe/2 along the rope, its rail component S cos(beta), eq. (24), (32)
        "cords": -mode.side * x / (2 * r) * fe,
        "rope_friction": rope_friction,
        "thrust": -aboard * thrust,
        "gravity": mass * p.gravity * ca.sin(p.elevation),
        "rail_friction": -s * p.friction * mass * p.gravity * ca.cos(p.elevation),
        # lift unloads the rail, so it lowers the friction force
        "lift_friction": aboard * s * p.friction * p.lift_coefficient * half_rho_area * air**2,
        # along the relative air velocity: rho A Cx (w - v) |w - v| / 2 (against the
        # launch once the UAV outruns a tailwind)
        "drag": aboard * p.drag_coefficient * half_rho_area * air * ca.fabs(air),
        "brake": -(1.0 - aboard) * s * p.friction * p.brake_force,
    }


def acceleration(x, v, p: Params, mode: Mode, fidelity: str):
    """x'' in m/s^2, from Lagrange's equation M(x) x'' + M'(x) v^2 / 2 = sum F.

    With constant M (the paper) this is Newton's M x'' = sum F.
    """
    m, dm = effective_mass(x, p, mode, fidelity)
    return (sum(forces(x, v, p, mode, fidelity).values()) - dm * v**2 / 2) / m


def kinetic_energy(x, v, p: Params, mode: Mode, fidelity: str) -> tuple:
    """Kinetic energy in J of (trolley and UAV, the rest of the machine)."""
    m, _ = effective_mass(x, p, mode, fidelity)
    own = moving_mass(p, mode)
    return own * v**2 / 2, (m - own) * v**2 / 2


_BLOCKS = (16, 128)  # states per call of `Dynamics.rhs_at`: a short run, a long one


class Dynamics:
    """CasADi functions of one fidelity, built once per mode and cached.

    ``rhs(mode)`` maps ``(y, p)`` with ``y = [x, v]`` to ``[v, a]``;
    ``power(mode)`` maps ``(y, p)`` to the power of each force in W (F v),
    in the order of `FORCES`.
    """

    def __init__(self, fidelity: str = "paper"):
        corrections_of(fidelity)  # raises ValueError for an unknown fidelity
        self.fidelity = fidelity
        self._y = ca.SX.sym("y", 2)
        self._p = ca.SX.sym("p", len(PARAMETERS))
        self._cache: dict = {}

    def _build(self, mode: Mode, kind: str) -> ca.Function:
        """One of the mode's functions, built on first use: "rhs", "power", "loads", "forces"
        or "terms"."""
        key = (mode, kind)
        if key not in self._cache:
            x, v = self._y[0], self._y[1]
            p = Params(self._p)
            if kind == "rhs":
                out = ca.vertcat(v, acceleration(x, v, p, mode, self.fidelity))
            elif kind == "loads":
                load = loads(x, v, p, mode, self.fidelity)
                out = ca.vertcat(*[load[name] for name in LOADS])
            elif kind == "terms":
                f = forces(x, v, p, mode, self.fidelity)
                m, dm = effective_mass(x, p, mode, self.fidelity)
                out = ca.vertcat(*[f[name] for name in FORCES], m, -dm * v**2 / 2)
            else:
                f = forces(x, v, p, mode, self.fidelity)
                out = ca.vertcat(*[f[name] * (v if kind == "power" else 1) for name in FORCES])
            self._cache[key] = ca.Function(kind, [self._y, self._p], [out])
        return self._cache[key]

    def rhs(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> [v, a]`` for one mode."""
        return self._build(mode, "rhs")

    def power(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> F_i v`` for every force of `FORCES`, in W."""
        return self._build(mode, "power")

    def loads(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> `` each load of `LOADS`, in that order, for one mode."""
        return self._build(mode, "loads")

    def forces(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> `` each force of `FORCES` on the trolley in N, for one mode."""
        return self._build(mode, "forces")

    def force_terms(self, mode: Mode) -> ca.Function:
        """``[x, v], p -> [F_i for FORCES..., M(x), -M'(x) v^2 / 2]`` for one mode.

        What the acceleration is made of, in N and kg:
        x'' = (sum F_i - M'(x) v^2 / 2) / M(x).
        """
        return self._build(mode, "terms")

    def rhs_at(self, mode: Mode, y: np.ndarray, p: np.ndarray, what: str = "rhs"
               ) -> np.ndarray:
        """``[v, a]`` (2 x N) at the N states ``y`` (2 x N), all in one mode.

        ``what="loads"`` gives the loads of `LOADS` instead (one row each).
        Evaluated in blocks of fixed widths, one mapped function per mode and
        width, so that no function is built per call.
        """
        function = self.rhs(mode) if what == "rhs" else self.loads(mode)
        n = y.shape[1]
        out = np.empty((function.size1_out(0), n))
        for i in range(0, n, _BLOCKS[-1]):
            block = y[:, i:i + _BLOCKS[-1]]
            width = block.shape[1]
            size = next(b for b in _BLOCKS if b >= width)
            key = ("map", what, mode, size)
            if key not in self._cache:
                self._cache[key] = function.map(size)
            if width < size:  # pad the last block with copies of its first state
                block = np.hstack([block, np.repeat(block[:, :1], size - width, axis=1)])
            out[:, i:i + width] = np.asarray(self._cache[key](block, p))[:, :width]
        return out

    def static_balance(self, x: float, p: np.ndarray, aboard: bool) -> tuple[float, float]:
        """At rest at ``x``: the net driving force and the friction that can hold it, in N.

        Friction terms change sign with the direction of motion and the others
        do not, so the mean over both directions is the driving force and half
        the difference is the largest static friction force.  Under the
        hysteresis correction the cord force, too, depends on the way the
        trolley would move (loading or unloading curve); the half difference
        then adds the hysteresis band, in which a cord at rest can sit, to
        the friction: the trolley stays put unless the force of the mode it
        would move in points that way.
        """
        side = side_of(x)
        y = np.array([x, 0.0])
        total = {}
        for s in (1, -1):
            mode = Mode(aboard, side, s)
            a = float(self.rhs(mode)(y, p)[1])
            m, _ = effective_mass(x, Params(p), mode, self.fidelity)
            total[s] = a * float(m)  # at rest the M'(x) v^2 term vanishes
        return (total[1] + total[-1]) / 2, (total[-1] - total[1]) / 2
