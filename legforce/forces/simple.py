"""Two comparison methods: the pseudo-inverse (what other tools do) and the determinate tripod."""

from __future__ import annotations

import numpy as np

from legforce.core.errors import InputError, MechanismError
from legforce.stance.contacts import ContactSet, equilibrium_matrix
from legforce.stance.load import StanceLoad

__all__ = ["solve_determinate", "solve_least_norm"]


def solve_least_norm(
    contacts: ContactSet, load: StanceLoad
) -> tuple[np.ndarray, dict[str, object]]:
    """Minimum-norm forces ``f = -A^+ w``: equilibrium only, blind to stiffness and friction.

    This is the distribution of Pinocchio's static-contact example; it is here for comparison.
    """
    A = equilibrium_matrix(contacts.points, load.reference)
    singular = np.linalg.svd(A, compute_uv=False)
    if singular[-1] / singular[0] < 1e-10:
        raise MechanismError(f"support {', '.join(contacts.names)} is a mechanism (rank < 6)")
    forces = -np.linalg.pinv(A) @ load.wrench
    return forces.reshape(-1, 3), {"condition_number": float(singular[0] / singular[-1])}


def solve_determinate(
    contacts: ContactSet, load: StanceLoad
) -> tuple[np.ndarray, dict[str, object]]:
    """Three feet under a vertical load: the vertical reactions from Fz, Mx, My (statics alone).

    Raises
    ------
    InputError
        Not exactly three feet, or a load that is not vertical (horizontal force or a moment
        about the vertical), for which three point feet are not determinate.
    MechanismError
        The three feet are collinear (in plan view).
    """
    if len(contacts) != 3:
        raise InputError(
            f"the determinate method needs exactly 3 support feet, got {len(contacts)} "
            "(choose them with --support, or use flexibility)"
        )
    up = -load.gravity / np.linalg.norm(load.gravity)
    horizontal = load.force - load.force.dot(up) * up
    if (
        np.linalg.norm(horizontal) > 1e-9 * load.weight_N
        or abs(load.moment.dot(up)) > 1e-9 * load.weight_N
    ):
        raise InputError(
            "the determinate method needs a vertical load (no horizontal force or yaw moment)"
        )
    A = equilibrium_matrix(contacts.points, load.reference)
    columns = [3 * k + 2 for k in range(3)]  # z components
    rows = [2, 3, 4]  # Fz, Mx, My (vertical gravity: z is up)
    if not np.allclose(up, [0.0, 0.0, 1.0], atol=1e-12):
        raise InputError("the determinate method assumes gravity along -z")
    sub = A[np.ix_(rows, columns)]
    cond = float(np.linalg.cond(sub))
    if 1.0 / cond < 1e-10:
        raise MechanismError(f"feet {', '.join(contacts.names)} are collinear in plan view")
    vertical = np.linalg.solve(sub, -load.wrench[rows])
    forces = np.zeros((3, 3))
    forces[:, 2] = vertical
    return forces, {"condition_number": cond, "redundant_count": 0}
