"""Displacement (stiffness) method: the same structure as the flexibility method, solved for the
6 rigid-body displacements of the platform. An independent cross-check of seed 001's force method.

Each leg's foot compliance ``C_i`` (Mohr integrals, :meth:`LegStructure.compliance`) gives its
stiffness ``K_i = C_i^-1``. A platform twist ``u = (t, theta)`` about the reference point moves
the hip of leg i rigidly, so the pinned foot is held by ``f_i = -K_i T_i u`` with
``T_i = [I, -skew(r_i)]``; platform equilibrium gives ``(sum T_i^T K_i T_i) u = w``.

Compliant inter-module joints (:mod:`legforce.robot.platform`): the platform DOFs become the base
twist plus the springs' rotations ``phi``, ``u = (t, theta, phi)``. A leg's hip, hence its
pinned foot, moves by ``B_i u`` with ``B_i = [T_i, G_i]`` and ``G_i`` the compliant joints'
columns of the foot's Pinocchio frame Jacobian; the springs add ``diag(0_6, k)`` and the
applied load its generalised forces ``Q`` on ``phi`` (Pinocchio centre-of-mass and joint
Jacobians): ``(sum B_i^T K_i B_i + diag(0, k)) u = (w, Q)``, ``f_i = -K_i B_i u``.
"""

from __future__ import annotations

import numpy as np

from legforce.beams.structure import StanceStructure, skew
from legforce.core.errors import InputError, MechanismError, SingularFlexibilityError
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = ["solve_stiffness"]

#: a leg compliance (or platform stiffness) with reciprocal condition below this is singular
_SINGULAR_RCOND = 1e-13


def solve_stiffness(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    imposed: np.ndarray | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the displacement method, and diagnostics.

    ``imposed`` (n, 3): the footholds' displacements [m] in their contact frames (see
    :func:`~legforce.forces.flexibility.solve_flexibility`): the pinned foot ``i`` then holds
    the leg by ``f_i = K_i (d_i - B_i u)`` and the platform's equations gain
    ``sum B_i^T K_i d_i`` on their right-hand side.

    With compliant inter-module joints the diagnostics give each spring's rotation
    ``joint_rotations_rad`` (module docstring).
    """
    compliances = structure.compliance_blocks()
    arms = contacts.points - load.reference
    nc = len(structure.joints)
    K_platform = np.zeros((6 + nc, 6 + nc))
    transfers, leg_stiffness = [], []
    for name, C, arm in zip(contacts.names, compliances, arms, strict=True):
        cond = np.linalg.cond(C)
        if not np.isfinite(cond) or 1.0 / cond < _SINGULAR_RCOND:
            raise SingularFlexibilityError(
                f"leg {name} has a singular foot compliance (condition {cond:.3g}): it is rigid "
                "in some direction; give its axial stiffness EA (or terrain compliance)"
            )
        K = np.linalg.inv(C)
        K = 0.5 * (K + K.T)
        T = np.hstack([np.eye(3), -skew(arm)])
        if nc:
            T = np.hstack([T, structure.foot_joint_columns[len(transfers)]])
        K_platform += T.T @ K @ T
        transfers.append(T)
        leg_stiffness.append(K)
    K_platform[6:, 6:] += np.diag([j.stiffness_Nm_per_rad for j in structure.joints])
    cond_platform = float(np.linalg.cond(K_platform))
    if 1.0 / cond_platform < _SINGULAR_RCOND:
        raise MechanismError(
            f"support {', '.join(contacts.names)} is a mechanism: the platform stiffness is "
            f"singular (condition {cond_platform:.3g})"
        )
    if nc and load.joint_force_Nm.shape != (nc,):
        raise InputError("compliant inter-module joints need the load's generalised forces")
    settle = np.zeros((len(contacts), 3))
    if imposed is not None:
        settle = np.einsum("nij,nj->ni", contacts.rotations, np.asarray(imposed, dtype=float))
    rhs = np.concatenate([load.wrench, load.joint_force_Nm])
    for K, T, d in zip(leg_stiffness, transfers, settle, strict=True):
        rhs = rhs + T.T @ (K @ d)
    displacement = np.linalg.solve(K_platform, rhs)
    forces = np.array(
        [
            K @ (d - T @ displacement)
            for K, T, d in zip(leg_stiffness, transfers, settle, strict=True)
        ]
    )
    diagnostics = {
        "platform_displacement": displacement.tolist(),
        "condition_number": cond_platform,
        "redundant_count": 3 * len(contacts) - 6,
    }
    if nc:
        diagnostics["platform_displacement"] = displacement[:6].tolist()
        diagnostics["joint_rotations_rad"] = {
            j.name: float(phi) for j, phi in zip(structure.joints, displacement[6:], strict=True)
        }
    return forces, diagnostics
