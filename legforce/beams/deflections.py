"""Deflections of a stance's structure (issue 11, deliverable 3): each foot's displacement
relative to its hip, the platform's rigid-body motion, and the terrain springs' share.

Under its foot force ``f_i`` (the terrain's force on the foot, world) a leg clamped at its hip
deflects its foot by ``C_i f_i`` relative to the hip carried rigidly by the platform, ``C_i``
the leg's foot compliance (the Mohr integrals of :mod:`legforce.beams.structure`, the terrain
springs' ``R diag(1/k_t, 1/k_t, 1/k_n) R^T`` included, reported apart). The foot stays on its
foothold (displaced by ``d_i``, a foothold error, else fixed), so the platform's motion ``u``
(translation of the load's reference point and small rotation; with compliant inter-module
joints also their rotations) satisfies ``B_i u + C_i f_i = d_i`` for every foot, the
displacement method's kinematics (:mod:`legforce.forces.stiffness`). It is solved here in least
squares from any method's forces: the residual says how far those forces are from being the
structure's (zero, to rounding, for the flexibility and stiffness methods; a QP's or the
least-norm forces are in equilibrium but not compatible with the legs' elasticity).
"""

from __future__ import annotations

import numpy as np

from legforce.beams.structure import (
    StanceStructure,
    segments_compliance,
    skew,
    terrain_compliances,
)
from legforce.stance.contacts import ContactSet

__all__ = ["deflections"]


def deflections(
    structure: StanceStructure,
    contacts: ContactSet,
    forces_world: np.ndarray,
    reference: np.ndarray,
    imposed: np.ndarray | None = None,
) -> dict[str, object]:
    """The JSON block of the deflections (module notes); ``imposed`` (n, 3) the footholds'
    displacements in their contact frames [m]."""
    index = {leg.foot: k for k, leg in enumerate(structure.legs)}
    legs_C = segments_compliance(structure.legs)
    terrain_C = terrain_compliances(structure.legs)
    n = len(contacts)
    settle = np.zeros((n, 3))
    if imposed is not None:
        settle = np.einsum("nij,nj->ni", contacts.rotations, np.asarray(imposed, dtype=float))
    feet: dict[str, object] = {}
    rows, rhs = [], []
    for k, name in enumerate(contacts.names):
        j = index[name]
        force = np.asarray(forces_world[k], dtype=float)
        legs_only = legs_C[j] @ force
        terrain = None if structure.legs[j].terrain is None else terrain_C[j] @ force
        total = legs_only if terrain is None else legs_only + terrain
        feet[name] = {
            "leg_m": legs_only.tolist(),
            "terrain_m": None if terrain is None else terrain.tolist(),
            "total_m": total.tolist(),
        }
        T = np.hstack([np.eye(3), -skew(contacts.points[k] - reference)])
        if structure.joints:
            T = np.hstack([T, structure.foot_joint_columns[k]])
        rows.append(T)
        rhs.append(settle[k] - total)
    A, b = np.vstack(rows), np.concatenate(rhs)
    motion, *_ = np.linalg.lstsq(A, b, rcond=None)
    residual = float(np.linalg.norm(A @ motion - b, np.inf))
    platform: dict[str, object] = {
        "reference_m": np.asarray(reference, dtype=float).tolist(),
        "translation_m": motion[:3].tolist(),
        "rotation_rad": motion[3:6].tolist(),
    }
    if structure.joints:
        platform["joint_rotations_rad"] = {
            j.name: float(phi) for j, phi in zip(structure.joints, motion[6:], strict=True)
        }
    return {
        "units": {"leg_m": "m", "terrain_m": "m", "translation_m": "m", "rotation_rad": "rad"},
        "feet": feet,
        "platform": platform,
        "compatibility_residual_m": residual,
    }
