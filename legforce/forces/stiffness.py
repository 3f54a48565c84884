"""Displacement (stiffness) method: the same structure as the flexibility method, solved for the
6 rigid-body displacements of the platform. An independent cross-check of seed 001's force method.

Each leg's foot compliance ``C_i`` (Mohr integrals, :meth:`LegStructure.compliance`) gives its
stiffness ``K_i = C_i^-1``. A platform twist ``u = (t, theta)`` about the reference point moves
the hip of leg i rigidly, so the pinned foot is held by ``f_i = -K_i T_i u`` with
``T_i = [I, -skew(r_i)]``; platform equilibrium gives ``(sum T_i^T K_i T_i) u = w``.
"""

from __future__ import annotations

import numpy as np

from legforce.errors import MechanismError, SingularFlexibilityError
from legforce.forces.contacts import ContactSet
from legforce.forces.load import StanceLoad
from legforce.structure import StanceStructure, skew

__all__ = ["solve_stiffness"]

#: a leg compliance (or platform stiffness) with reciprocal condition below this is singular
_SINGULAR_RCOND = 1e-13


def solve_stiffness(
    contacts: ContactSet, load: StanceLoad, structure: StanceStructure
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the displacement method, and diagnostics."""
    compliances = structure.compliance_blocks()
    arms = contacts.points - load.reference
    K_platform = np.zeros((6, 6))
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
        K_platform += T.T @ K @ T
        transfers.append(T)
        leg_stiffness.append(K)
    cond_platform = float(np.linalg.cond(K_platform))
    if 1.0 / cond_platform < _SINGULAR_RCOND:
        raise MechanismError(
            f"support {', '.join(contacts.names)} is a mechanism: the platform stiffness is "
            f"singular (condition {cond_platform:.3g})"
        )
    displacement = np.linalg.solve(K_platform, load.wrench)
    forces = np.array(
        [-K @ T @ displacement for K, T in zip(leg_stiffness, transfers, strict=True)]
    )
    diagnostics = {
        "platform_displacement": displacement.tolist(),
        "condition_number": cond_platform,
        "redundant_count": 3 * len(contacts) - 6,
    }
    return forces, diagnostics
