"""The contact set of a stance and its equilibrium matrix (seed 001, eq. 8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from legforce.core.errors import InputError
from legforce.stance.placement import Placement

__all__ = ["ContactSet", "contact_set", "equilibrium_matrix"]


@dataclass(frozen=True)
class ContactSet:
    """Support contacts: points, frames and friction coefficients.

    Attributes
    ----------
    names
        Foot names.
    points
        (n, 3) contact points, world [m].
    rotations
        (n, 3, 3) contact frames, columns ``t1, t2, n`` (contact to world).
    mu
        (n,) friction coefficients [-].
    """

    names: tuple[str, ...]
    points: np.ndarray
    rotations: np.ndarray
    mu: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.names)
        if (
            self.points.shape != (n, 3)
            or self.rotations.shape != (n, 3, 3)
            or self.mu.shape != (n,)
        ):
            raise InputError(
                f"contact set of {n} feet needs (n, 3) points, (n, 3, 3) frames, (n,) mu"
            )
        if not np.all(self.mu > 0):  # NaN fails too
            bad = [
                f"{name} (mu = {m:g})"
                for name, m in zip(self.names, self.mu, strict=True)
                if not m > 0
            ]
            raise InputError(f"friction coefficients must be > 0: {', '.join(bad)}")

    @property
    def normals(self) -> np.ndarray:
        """(n, 3) outward unit normals."""
        return self.rotations[:, :, 2]

    def __len__(self) -> int:
        return len(self.names)

    def component_names(self) -> list[str]:
        """Names of the 3n reaction components in contact-frame order: ``LF.T1, LF.T2, LF.N``..."""
        return [f"{name}.{axis}" for name in self.names for axis in ("T1", "T2", "N")]

    def to_world(self, forces_contact: np.ndarray) -> np.ndarray:
        """(n, 3) world forces from (n, 3) contact-frame components ``(T1, T2, N)``."""
        return np.einsum("nij,nj->ni", self.rotations, forces_contact)

    def to_contact(self, forces_world: np.ndarray) -> np.ndarray:
        """(n, 3) contact-frame components ``(T1, T2, N)`` of (n, 3) world forces."""
        return np.einsum("nji,nj->ni", self.rotations, forces_world)


def contact_set(placement: Placement) -> ContactSet:
    """The support contacts of ``placement`` (foot points on the surface)."""
    feet = placement.support_contacts
    return ContactSet(
        names=tuple(f.name for f in feet),
        points=np.array([f.position for f in feet]),
        rotations=np.array([f.contact.rotation for f in feet]),
        mu=np.array([f.mu for f in feet]),
    )


def equilibrium_matrix(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(6, 3n) matrix ``A`` of the platform equilibrium ``A f + w = 0`` (seed 001, eq. 8).

    ``f`` stacks the foot forces (force of the terrain on the robot, world axes) and ``w`` the
    applied wrench about ``reference``: rows 0-2 sum the forces, rows 3-5 their moments.
    """
    r = np.asarray(points, dtype=float) - reference
    A = np.zeros((6, 3 * len(r)))
    A[0, 0::3] = A[1, 1::3] = A[2, 2::3] = 1.0
    # moment rows: r x f = (r_y f_z - r_z f_y, r_z f_x - r_x f_z, r_x f_y - r_y f_x)
    A[3, 1::3], A[3, 2::3] = -r[:, 2], r[:, 1]
    A[4, 0::3], A[4, 2::3] = r[:, 2], -r[:, 0]
    A[5, 0::3], A[5, 1::3] = -r[:, 1], r[:, 0]
    return A
