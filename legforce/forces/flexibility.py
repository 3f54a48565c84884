"""Flexibility (force) method on the legs' beam model (seed 001, eq. 9, seed-math 2.4).

1. Basic system: keep 6 of the 3n reaction components (contact-frame ``T1, T2, N`` per foot)
   that make the platform statically determinate, chosen by column-pivoted QR of the equilibrium
   matrix (the best-conditioned choice for the geometry at hand); the other ``3n - 6`` components
   are the redundants ``X_1 .. X_r``.
2. Load cases: ``S_0`` (the applied load, all ``X = 0``) and ``S_j`` (``X_j = 1``, no load); each
   gives the foot forces of the basic system and hence the moment diagrams ``M`` and ``m_j``
   along every segment, in the segment's local axes (torsion, bending about y and z), and the
   axial force where ``EA`` is given.
3. Mohr integrals by Simpson's rule (exact for linear diagrams):
   ``delta_ij = sum_legs sum_segments int (m_xi m_xj / GI_x + m_yi m_yj / EI_y
   + m_zi m_zj / EI_z + n_i n_j / EA) ds`` and ``delta_i0`` likewise with ``M``.
4. Canonical equations ``sum_j delta_ij X_j = -delta_i0`` (eq. 9); all reactions rebuilt
   from the basic system.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from legforce.errors import InputError, MechanismError, SingularFlexibilityError
from legforce.forces.contacts import ContactSet, equilibrium_matrix
from legforce.forces.load import StanceLoad
from legforce.structure import StanceStructure, skew

__all__ = ["BasicSystem", "basic_system", "mohr_matrices", "solve_flexibility"]

#: a 6x6 basic-system matrix whose reciprocal condition number falls below this is a mechanism
MECHANISM_RCOND = 1e-10
#: a flexibility matrix whose reciprocal condition number falls below this is singular
SINGULAR_RCOND = 1e-13


@dataclass(frozen=True)
class BasicSystem:
    """The statically determinate basic system and its redundants.

    Attributes
    ----------
    basic, redundant
        Indices into the 3n contact-frame reaction components.
    f0
        (3n,) reactions of load case ``S_0`` (applied load, ``X = 0``).
    unit_cases
        (3n, r) reactions of the load cases ``S_j`` (``X_j = 1``); column j.
    condition
        Condition number of the basic-system matrix.
    """

    basic: np.ndarray
    redundant: np.ndarray
    f0: np.ndarray
    unit_cases: np.ndarray
    condition: float


def _equilibrium_contact(contacts: ContactSet, load: StanceLoad) -> np.ndarray:
    """(6, 3n) equilibrium matrix acting on contact-frame components."""
    A_world = equilibrium_matrix(contacts.points, load.reference)
    blocks = scipy.linalg.block_diag(*contacts.rotations)
    return A_world @ blocks


def basic_system(
    contacts: ContactSet,
    load: StanceLoad,
    redundants: Sequence[str] | None = None,
) -> BasicSystem:
    """Choose the basic system (or use the given redundant components, e.g. ``["LF.N", ...]``).

    Raises
    ------
    MechanismError
        The feet cannot hold the platform in every direction (rank < 6, e.g. collinear feet).
    InputError
        Given redundants that are unknown, repeated, or that leave a singular basic system.
    """
    A = _equilibrium_contact(contacts, load)
    n3 = A.shape[1]
    names = contacts.component_names()
    _, R, pivot = scipy.linalg.qr(A, pivoting=True, mode="economic")
    rank_ratio = abs(R[5, 5]) / abs(R[0, 0]) if n3 >= 6 else 0.0
    if n3 < 6 or rank_ratio < MECHANISM_RCOND:
        raise MechanismError(
            f"support {', '.join(contacts.names)} is a mechanism: the feet cannot resist every "
            "force and moment on the platform (collinear or too few feet)"
        )
    if redundants is None:
        basic = np.sort(pivot[:6])
    else:
        chosen = [_component_index(names, r) for r in redundants]
        if len(set(chosen)) != len(chosen) or len(chosen) != n3 - 6:
            raise InputError(f"give {n3 - 6} distinct redundant components, got {list(redundants)}")
        basic = np.array(sorted(set(range(n3)) - set(chosen)))
    redundant = np.array(sorted(set(range(n3)) - set(basic.tolist())), dtype=int)
    A_b = A[:, basic]
    condition = float(np.linalg.cond(A_b))
    if 1.0 / condition < MECHANISM_RCOND:
        raise InputError(
            f"redundants {list(redundants or [])} leave a singular basic system "
            f"(condition {condition:.3g})"
        )
    lu = scipy.linalg.lu_factor(A_b)
    f0 = np.zeros(n3)
    f0[basic] = -scipy.linalg.lu_solve(lu, load.wrench)
    unit_cases = np.zeros((n3, len(redundant)))
    unit_cases[basic] = -scipy.linalg.lu_solve(lu, A[:, redundant])
    unit_cases[redundant, np.arange(len(redundant))] = 1.0
    return BasicSystem(basic, redundant, f0, unit_cases, condition)


def _component_index(names: list[str], component: str) -> int:
    try:
        return names.index(component)
    except ValueError:
        raise InputError(
            f"unknown reaction component {component!r} (expected one of: {', '.join(names)})"
        ) from None


def mohr_matrices(
    structure: StanceStructure, contacts: ContactSet, cases: np.ndarray
) -> np.ndarray:
    """Mohr integrals ``int m_i m_j / EI`` between load cases, by Simpson's rule.

    For every segment the moment diagrams of the load cases are evaluated in the segment's
    local axes (torsion ``m_x``, bending ``m_y``, ``m_z``) at its two ends and its middle, and
    ``int M m ds = L/6 (M_a m_a + 4 M_m m_m + M_b m_b)`` (exact for linear diagrams,
    seed-math 2.4) is summed over segments and legs, with ``n N / EA`` where EA is given and
    the terrain springs where there are any.

    Parameters
    ----------
    structure
        The legs' beam model (legs in the order of ``contacts``; same segment count per leg).
    contacts
        The support contacts.
    cases
        (3n, c) contact-frame foot reactions of c load cases.

    Returns
    -------
    (c, c) matrix of ``delta_ij``.
    """
    n, c = len(contacts), cases.shape[1]
    forces = np.einsum("nij,njc->nic", contacts.rotations, cases.reshape(n, 3, c))  # world
    segments = [leg.segments for leg in structure.legs]
    starts = np.array([[s.start for s in legs] for legs in segments])  # (n, s, 3)
    ends = np.array([[s.end for s in legs] for legs in segments])
    axes = np.array([[s.axes for s in legs] for legs in segments])  # (n, s, 3, 3)
    lengths = np.linalg.norm(ends - starts, axis=-1)  # (n, s)
    stiffness = np.array([[[s.GI_x, s.EI_y, s.EI_z] for s in legs] for legs in segments])
    stations = np.stack([starts, 0.5 * (starts + ends), ends], axis=2)  # (n, s, 3, 3)
    arms = structure.foot_points()[:, None, None, :] - stations
    # local moment components at each station for each load case: a_k . (arm x f)
    moments = np.einsum("nskj,nstjl,nlc->nstkc", axes, skew(arms), forces)  # (n, s, st, 3, c)
    weights = lengths[:, :, None] * np.array([1.0, 4.0, 1.0]) / 6.0  # (n, s, st)
    scaled = moments * (weights[..., None, None] / stiffness[:, :, None, :, None])
    total = np.einsum("nstkc,nstkd->cd", scaled, moments)
    axial_flex = np.array(
        [[0.0 if s.EA is None else 1.0 / s.EA for s in legs] for legs in segments]
    )
    axial = (
        np.einsum("nsj,njc->nsc", axes[:, :, 0], forces) * np.sqrt(axial_flex * lengths)[..., None]
    )
    total += np.einsum("nsc,nsd->cd", axial, axial)
    for leg, f_leg in zip(structure.legs, forces, strict=True):  # terrain springs
        if leg.terrain is not None:
            local = leg.contact_rotation.T @ f_leg
            springs = np.array([leg.terrain.k_t, leg.terrain.k_t, leg.terrain.k_n])
            total += (local / springs[:, None]).T @ local
    return total


def solve_flexibility(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    redundants: Sequence[str] | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the flexibility method, and diagnostics.

    Raises
    ------
    MechanismError
        The support set is a mechanism.
    SingularFlexibilityError
        The canonical equations are singular (e.g. axially rigid collinear legs: give ``EA``).
    """
    system = basic_system(contacts, load, redundants)
    r = len(system.redundant)
    names = contacts.component_names()
    if r == 0:
        delta = np.zeros((0, 0))
        x = np.zeros(0)
        delta_condition = 1.0
    else:
        cases = np.column_stack([system.f0, system.unit_cases])
        mohr = mohr_matrices(structure, contacts, cases)
        delta, delta_0 = mohr[1:, 1:], mohr[1:, 0]
        delta_condition = float(np.linalg.cond(delta))
        if not np.isfinite(delta_condition) or 1.0 / delta_condition < SINGULAR_RCOND:
            raise SingularFlexibilityError(
                f"the flexibility matrix of support {', '.join(contacts.names)} is singular "
                f"(condition {delta_condition:.3g}): some redundant reactions meet no compliance; "
                "give the legs' axial stiffness EA (or terrain compliance)"
            )
        x = np.linalg.solve(delta, -delta_0)
    reactions = system.f0 + system.unit_cases @ x
    forces = contacts.to_world(reactions.reshape(-1, 3))
    diagnostics = {
        "redundant_count": r,
        "redundants": [names[i] for i in system.redundant],
        "basic_system": [names[i] for i in system.basic],
        "basic_condition_number": system.condition,
        "condition_number": delta_condition,
        "redundant_values": x.tolist(),
    }
    return forces, diagnostics
