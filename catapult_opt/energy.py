"""Work-energy audit of the launch, the paper's eq. (43)-(59).

Every term is the work a force does on the trolley along the simulated
trajectory from the start to release, so the balance

    A_C + A_T = E_KF + E_KM + A_g + A_mu1 + A_mu2 + A_mu3 + A_Rx

closes up to the integrator's error; its residual measures that error.
E_KM, the kinetic energy of the slider, pulleys, rope and cords at release,
is zero in the paper's model (assumptions 2 and 3); the efficiency counts
E_KF only, what the trolley and the UAV carry.
Losses are reported positive when they take energy out of the launch.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from .dynamics import FORCES
from .simulation import Trajectory

#: the forces that put energy into the launch (the rest take it out)
SUPPLIED = ("cords", "thrust")


def supplied_by(by_force: Mapping):
    """A_C + A_T: the work (or power) of the supplying forces, from values by force name."""
    return sum(by_force[name] for name in SUPPLIED)


def efficiency_of(kinetic, supplied_work):
    """eta = E_KF / (A_C + A_T), eq. (59): numbers or CasADi expressions."""
    return kinetic / supplied_work


@dataclass(frozen=True)
class EnergyAudit:
    """Energy terms in J, from the start (v = 0) to release.

    Attributes
    ----------
    cords : float
        A_C, work of the cords' rope pull on the trolley, eq. (44).
    thrust : float
        A_T, work of the propeller thrust, eq. (45).
    kinetic : float
        E_KF, kinetic energy of trolley and UAV at release, eq. (46).
    gravity : float
        A_g, work against gravity, eq. (47).
    friction_rail : float
        A_mu1, rail friction from the weight, eq. (49).
    friction_lift : float
        A_mu2, the friction the lift saves (negative), eq. (50)-(52).
    friction_rope : float
        A_mu3, friction from the rope's normal component as the model has it.
    drag : float
        A_Rx, work against drag, eq. (57).
    kinetic_machine : float
        E_KM, kinetic energy of the rest of the machine at release (fidelity
        full, effective masses).
    """

    cords: float
    thrust: float
    kinetic: float
    gravity: float
    friction_rail: float
    friction_lift: float
    friction_rope: float
    drag: float
    kinetic_machine: float = 0.0

    @property
    def friction(self) -> float:
        """A_mu = A_mu1 + A_mu2 + A_mu3, eq. (48), in J."""
        return self.friction_rail + self.friction_lift + self.friction_rope

    @property
    def supplied(self) -> float:
        """A_C + A_T in J: what the cords and the propeller put in."""
        return supplied_by(vars(self))

    @property
    def residual(self) -> float:
        """Supplied minus (kinetic + losses) in J, eq. (58)."""
        return self.supplied - (self.kinetic + self.kinetic_machine + self.gravity
                                + self.friction + self.drag)

    @property
    def efficiency(self) -> float:
        """eta = E_KF / (A_C + A_T), eq. (59)."""
        return efficiency_of(self.kinetic, self.supplied)

    def to_dict(self) -> dict[str, float]:
        """All terms, the friction total, the residual and its ratio to the supply."""
        d = asdict(self)
        d.update(friction=self.friction, residual=self.residual,
                 residual_relative=self.residual / self.supplied)
        return d


def audit(trajectory: Trajectory, release_mass: float,
          machine_kinetic: float = 0.0) -> EnergyAudit:
    """The energy audit up to release of a simulated launch.

    Parameters
    ----------
    trajectory : Trajectory
        A simulation that reached release.
    release_mass : float
        Mass in kg moving at release (UAV plus trolley).
    machine_kinetic : float
        E_KM in J, kinetic energy of the rest of the machine at release.
    """
    release = trajectory.event("release")
    j = int(np.nonzero(trajectory.t == release["t"])[0][0])
    work = dict(zip(FORCES, trajectory.work[j]))
    return EnergyAudit(
        cords=work["cords"],
        thrust=work["thrust"],
        kinetic=release_mass * release["v"] ** 2 / 2,
        gravity=-work["gravity"],
        friction_rail=-work["rail_friction"],
        friction_lift=-work["lift_friction"],
        friction_rope=-work["rope_friction"],
        drag=-work["drag"],
        kinetic_machine=machine_kinetic,
    )
