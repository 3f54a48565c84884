"""The friction law of wheels driven by speed-controlled motors of finite gain: several wheels
may roll at once, each tracking the commanded speed as closely as its load lets it [I]
(legforce's; issue 26, item 2).

Every wheel's motor holds its rim (relative to its link) at the commanded rim speed ``v`` with a
velocity loop of gain ``k_v`` [N m s/rad]: a torque ``tau_j = k_v (omega_cmd - omega_j)``, so its
rim runs ``R^2 tau_j / (R k_v) = F_j / c`` slower than commanded, ``c = k_v / R^2`` [N s/m], when
it transmits the friction ``F_j`` (a rigid contact in friction). The contact needs the rim speed
``b_j du/dt`` to roll (:func:`legforce.wmr.drive_law.rim_speeds`); rolling means ``v - F_j / c =
b_j du/dt``, so with ``w = (du/dt) / v`` (the motion per commanded rim travel, shared by the set)

    ``F_j = K (1 - b_j w)``,  ``K = c v = k_v v / R^2`` [N]

inside the cone; a wheel whose load would pass ``+-mu N_j`` slides there. Memoryless (a motor's
speed error is set by its torque, not by its history), linear in ``w``: the assignment of every
contact to roll, push or brake is solved as the tyre law's
(:func:`legforce.wmr.tyre_law.solve_assignments`, ``trial0 = K``, ``shares = -K b``). As ``K``
grows, the rolling wheels' ``b_j`` must agree and the law tends to the one-roller drive law; at
the MuJoCo model's gain (``k_v`` 200 N m s/rad, :data:`legforce.wmr.mjcf.ACTUATOR_KV`, at the
2 cm/s rim speed of :data:`legforce.wmr.mjcf.DEFAULT_RIM_SPEED_M_S`) ``K`` = 1600 N for R = 50 mm:
a rim 1 % slower than commanded carries 16 N. The gain is the simulation's (so the two compare
like with like), not a measured motor's: legforce's choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.wmr.contact_statics import ContactForces
from legforce.wmr.design import WmrDesign
from legforce.wmr.tyre_law import rolling, solve_assignments

__all__ = ["ServoState", "servo_gain_N", "solve_servo_forces"]


def servo_gain_N(design: WmrDesign, kv_Nms_per_rad: float | None = None,
                 rim_speed_m_s: float | None = None) -> float:  # fmt: skip
    """``K = k_v v / R^2`` [N] (module notes; defaults: the MuJoCo model's gain and speed)."""
    from legforce.wmr.mjcf import ACTUATOR_KV, DEFAULT_RIM_SPEED_M_S

    kv = ACTUATOR_KV if kv_Nms_per_rad is None else kv_Nms_per_rad
    v = DEFAULT_RIM_SPEED_M_S if rim_speed_m_s is None else rim_speed_m_s
    return float(kv * v / design.R**2)


@dataclass(frozen=True)
class ServoState:
    """The wheels of one pose under the servo law (contact order of the set).

    Attributes
    ----------
    status
        Per contact ``"roll"``, ``"push"`` or ``"brake"`` (as :class:`~legforce.wmr.tyre_law.
        TyreState`).
    speed_deficit
        (k,) each rolling rim's speed below the commanded one, ``F_j / K`` [-] (a fraction of
        the commanded rim speed; sliding contacts: their load's).
    motion_per_rim
        ``w``: the robot's motion per commanded rim travel [-].
    margin_N
        The stall margin [N] (as :attr:`TyreState.margin_N`).
    gain_N
        ``K`` [N].
    """

    status: tuple[str, ...]
    speed_deficit: np.ndarray
    motion_per_rim: float
    margin_N: float
    gain_N: float

    @property
    def rolling(self) -> tuple[int, ...]:
        return rolling(self.status)

    def to_dict(self) -> dict[str, object]:
        """The climb JSON's ``tyre`` block of a pose."""
        return {
            "status": list(self.status),
            "speed_deficit": [float(v) for v in self.speed_deficit],
            "motion_per_rim": self.motion_per_rim,
            "stall_margin_N": self.margin_N,
            "gain_N": self.gain_N,
        }


def solve_servo_forces(
    design: WmrDesign,
    points: np.ndarray,
    wheels: tuple[int, ...],
    normals: np.ndarray,
    stop: bool,
    mu: float,
    gain_N: float,
    speeds: np.ndarray,
    status0: tuple[str, ...] | None = None,
) -> ContactForces:
    """Equilibrium of the servo law at one pose (module notes): ``speeds`` the contacts' rim
    speeds ``b_j`` per unit of the set's motion, ``gain_N`` ``K``. ``law`` ``"servo"``; raises
    ``numpy.linalg.LinAlgError`` when no assignment has a regular equilibrium."""
    k = len(wheels)
    b = np.asarray(speeds, dtype=float)
    found = solve_assignments(
        design, points, wheels, normals, stop, mu, np.full(k, gain_N), -gain_N * b, status0
    )
    state = ServoState(
        found.status, found.friction_N / gain_N, found.shared, found.margin_N, float(gain_N)
    )
    return found.forces("servo", state)
