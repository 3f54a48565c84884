"""Flexibility (force) method on the legs' beam model (seed 001, eq. 9, seed-math 2.4).

1. Basic system: keep 6 of the 3n reaction components (contact-frame ``T1, T2, N`` per foot)
   that make the platform statically determinate, chosen by column-pivoted QR of the equilibrium
   matrix (the best-conditioned choice for the geometry at hand; ties, common on a plane, go to
   the lowest component index); the other ``3n - 6`` components are the redundants
   ``X_1 .. X_r``.
2. Load cases: ``S_0`` (the applied load, all ``X = 0``) and ``S_j`` (``X_j = 1``, no load); each
   gives the foot forces of the basic system and hence the moment diagrams ``M`` and ``m_j``
   along every segment, in the segment's local axes (torsion, bending about y and z), and the
   axial force where ``EA`` is given.
3. Mohr integrals ``delta_ij = sum_legs sum_segments int (m_xi m_xj / GI_x + m_yi m_yj / EI_y
   + m_zi m_zj / EI_z + n_i n_j / EA) ds`` and ``delta_i0`` likewise with ``M``, as
   ``sum_feet f_i^T C f_j`` with each foot's compliance ``C`` in closed form (exact for the
   linear diagrams, as Simpson's rule is: :func:`~legforce.beams.structure.foot_compliance`).
4. Canonical equations ``sum_j delta_ij X_j = -delta_i0`` (eq. 9); all reactions rebuilt
   from the basic system.

Steps 2 to 4 are one kernel batched over stances (:func:`load_cases`, :func:`mohr_of_cases`,
:func:`canonical_solve`): :func:`solve_flexibility` runs it on one stance, in contact-frame
components; :mod:`legforce.forces.batch` on many, in world components.

Compliant inter-module joints (optional; :mod:`legforce.robot.platform`): the platform is then a
chain
of rigid modules joined by rotational springs of stiffness ``k_J``. A spring is one more elastic
member of the structure; its complementary energy ``M_J^2 / (2 k_J)`` adds to the legs' and
eq. (9)'s coefficients (seed-math 2.4's Maxwell-Mohr integrals) gain
``delta_ij += sum_J m_i^J m_j^J / k_J``: the Mohr integral ``int m_i m_j / EI dx`` of a beam of
vanishing length ``l`` with ``EI / l = k_J`` bending only about the joint axis (every other
component rigid). ``m_i^J`` is the moment about joint J's axis, through its origin, of every
force on J's distal side in load case i: the reactions of the distal feet, plus in case 0 the
weight and external loads of the distal modules. The basic system and the redundant count
``3n - 6`` are unchanged (a spring transmits its moment, it is not a release).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import StanceStructure, skew
from legforce.core.errors import InputError, MechanismError, SingularFlexibilityError
from legforce.stance.contacts import ContactSet
from legforce.stance.load import StanceLoad

__all__ = [
    "BasicSystem",
    "applied_spring_moments",
    "basic_system",
    "canonical_solve",
    "load_cases",
    "mohr_matrices",
    "mohr_of_cases",
    "solve_flexibility",
    "spring_moments",
]

#: a 6x6 basic-system matrix whose reciprocal condition number falls below this is a mechanism
MECHANISM_RCOND = 1e-10
#: a flexibility matrix whose reciprocal condition number falls below this is singular
SINGULAR_RCOND = 1e-13
#: basic-system choice: reaction components whose remaining norms agree within this are tied
PIVOT_TIE_RTOL = 1e-9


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
    """(6, 3n) equilibrium matrix acting on contact-frame components: the column of foot i's
    component k is ``(R_i e_k, r_i x R_i e_k)`` with ``r_i`` the foot's arm about the reference
    (the world matrix of :func:`~legforce.stance.contacts.equilibrium_matrix` times the
    block-diagonal contact frames)."""
    frames = contacts.rotations  # (n, 3 world, 3 contact)
    moments = skew(contacts.points - load.reference) @ frames
    # (n, 6, 3) -> (6, n, 3) -> (6, 3n)
    return np.concatenate([frames, moments], axis=1).transpose(1, 0, 2).reshape(6, -1)


def load_cases(A: np.ndarray, wrench: np.ndarray, basic: np.ndarray) -> np.ndarray:
    """(N, 3n, 1 + r) the basic system's load cases: ``S_0`` (the applied load, ``X = 0``) in
    column 0 and ``S_j`` (``X_j = 1``) in column j, for N stances of (N, 6, 3n) equilibrium
    matrices ``A f + w = 0`` (any components: world or contact frames) and (N, 6) wrenches
    ``w``, the reaction components ``basic`` (6,) kept and the others redundant. The kernel of
    the one-stance and the batched method alike (the one-stance path is a batch of one)."""
    N, _, n3 = A.shape
    redundant = _complement(n3, basic)
    r = len(redundant)
    rhs = np.concatenate([wrench[:, :, None], A[:, :, redundant]], axis=2)  # (N, 6, 1 + r)
    solved = np.linalg.solve(A[:, :, basic], rhs)  # both cases' right-hand sides in one call
    cases = np.zeros((N, n3, 1 + r))
    cases[:, basic] = -solved
    cases[:, redundant, 1 + np.arange(r)] = 1.0
    return cases


def _complement(n: int, indices: np.ndarray) -> np.ndarray:
    """The sorted indices of ``range(n)`` not in ``indices`` (``np.setdiff1d`` without its
    sorting and uniqueness passes, which cost tens of microseconds)."""
    keep = np.ones(n, dtype=bool)
    keep[indices] = False
    return np.flatnonzero(keep)


def mohr_of_cases(cases: np.ndarray, compliance: np.ndarray) -> np.ndarray:
    """(N, 1 + r, 1 + r) Mohr integrals ``delta_ij = sum_feet f_i^T C f_j`` of the load cases
    (N, 3n, 1 + r) with the feet's (N, n, 3, 3) compliances in the cases' components (seed-math
    2.4: the closed-form integrals of :func:`~legforce.beams.structure.foot_compliance`)."""
    N, n3, c = cases.shape
    flexed = (compliance @ cases.reshape(N, n3 // 3, 3, c)).reshape(N, n3, c)
    return np.swapaxes(cases, 1, 2) @ flexed


def canonical_solve(
    cases: np.ndarray, mohr: np.ndarray, imposed: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The canonical equations ``delta X = -delta_0 (+ U^T d)`` (eq. 9) of N stances and their
    reactions: ``(X (N, r), reactions (N, 3n))`` in the cases' components; ``imposed`` (N, 3n)
    displacements of the footholds in the same components (:func:`solve_flexibility`)."""
    rhs = -mohr[:, 1:, 0]
    if imposed is not None:
        rhs = rhs + np.einsum("nkr,nk->nr", cases[:, :, 1:], imposed)
    x = np.linalg.solve(mohr[:, 1:, 1:], rhs[..., None])[..., 0]
    reactions = cases[:, :, 0] + (cases[:, :, 1:] @ x[..., None])[..., 0]
    return x, reactions


def _condition(matrix: np.ndarray) -> float:
    """2-norm condition number (``np.linalg.cond`` without its checks; inf if singular)."""
    singular = np.linalg.svd(matrix, compute_uv=False)
    smallest = float(singular[-1])
    return float(singular[0]) / smallest if smallest > 0.0 else math.inf


def _pivoted_columns(A: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The first ``count`` pivots of A's QR factorisation with column pivoting, and ``|R_kk|``.

    Gram-Schmidt choosing at each step the column of largest remaining norm (Businger-Golub,
    as LAPACK's ``geqp3``), the remaining norms recomputed at every step: ``|R_kk|`` is the
    chosen column's remaining norm. Columns whose norms agree within ``PIVOT_TIE_RTOL`` are
    ties, which the geometry makes common (on a plane the last step often finds two feet's
    normal components equally independent): the first such column (lowest component index)
    is taken, the same on every machine, where ``geqp3`` is decided by the rounding of its
    downdated norms. In numpy: no scipy import on the solve path (scipy's import is about a
    third of a fresh ``legforce solve``).
    """
    work = np.array(A, dtype=float)
    pivots: list[int] = []
    diagonal: list[float] = []
    tie = (1.0 - PIVOT_TIE_RTOL) ** 2
    for k in range(count):
        squared = (work * work).sum(axis=0).tolist()  # 3n floats: Python's max, no ufuncs
        threshold = tie * max(squared)
        pivot = next((j for j, value in enumerate(squared) if value >= threshold), 0)
        norm = math.sqrt(squared[pivot])
        pivots.append(pivot)
        diagonal.append(norm)
        if norm == 0.0:  # rank deficient: the remaining diagonal is 0
            pivots += [pivot] * (count - k - 1)
            diagonal += [0.0] * (count - k - 1)
            break
        if k + 1 < count:  # remove the chosen direction (its own column drops to rounding)
            unit = work[:, pivot] / norm
            work -= np.multiply.outer(unit, unit @ work)
    return np.array(pivots), np.array(diagonal)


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
    return _basic_system_cases(contacts, load, redundants)[0]


def _basic_system_cases(
    contacts: ContactSet, load: StanceLoad, redundants: Sequence[str] | None
) -> tuple[BasicSystem, np.ndarray]:
    """:func:`basic_system` and its (3n, 1 + r) load cases ``[f0, unit_cases]``."""
    A = _equilibrium_contact(contacts, load)
    n3 = A.shape[1]
    if n3 >= 6:
        pivot, diagonal = _pivoted_columns(A, 6)
        rank_ratio = diagonal[5] / diagonal[0] if diagonal[0] > 0.0 else 0.0
    if n3 < 6 or rank_ratio < MECHANISM_RCOND:
        raise MechanismError(
            f"support {', '.join(contacts.names)} is a mechanism: the feet cannot resist every "
            "force and moment on the platform (collinear or too few feet)"
        )
    if redundants is None:
        basic = np.sort(pivot)
    else:
        names = contacts.component_names()
        chosen = [_component_index(names, r) for r in redundants]
        if len(set(chosen)) != len(chosen) or len(chosen) != n3 - 6:
            raise InputError(f"give {n3 - 6} distinct redundant components, got {list(redundants)}")
        basic = np.array(sorted(set(range(n3)) - set(chosen)))
    redundant = _complement(n3, basic)
    A_b = A[:, basic]
    condition = _condition(A_b)
    if 1.0 / condition < MECHANISM_RCOND:
        raise InputError(
            f"redundants {list(redundants or [])} leave a singular basic system "
            f"(condition {condition:.3g})"
        )
    cases = load_cases(A[None], np.asarray(load.wrench, dtype=float)[None], basic)[0]
    return BasicSystem(basic, redundant, cases[:, 0], cases[:, 1:], condition), cases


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
    """Mohr integrals ``int m_i m_j / EI`` between load cases (seed-math 2.4).

    ``delta_ij = sum_feet f_i^T C f_j``: ``f_i`` the world foot force of load case i and ``C``
    the foot's compliance (:meth:`~legforce.beams.structure.StanceStructure.compliance_blocks`:
    the Mohr integrals of its segments in closed form, torsion, bending, ``n N / EA`` where EA
    is given and the terrain springs where there are any), the same kernel as the batched
    method's.

    Parameters
    ----------
    structure
        The legs' beam model (legs in the order of ``contacts``).
    contacts
        The support contacts.
    cases
        (3n, c) contact-frame foot reactions of c load cases.

    Returns
    -------
    (c, c) matrix of ``delta_ij``.
    """
    R = contacts.rotations  # (n, 3 world, 3 contact)
    compliance = np.swapaxes(R, 1, 2) @ structure.compliance_blocks() @ R  # contact frames
    return mohr_of_cases(cases[None], compliance[None])[0]


def spring_moments(
    structure: StanceStructure, contacts: ContactSet, cases: np.ndarray
) -> np.ndarray:
    """(nc, c) moments of the feet's reactions about the compliant joints' axes [N m].

    ``m_i^J = a_J . sum_{f distal of J} (p_f - o_J) x f_f,i`` for the c load cases (columns of
    ``cases``, (3n, c) contact-frame reactions); zero rows for feet on J's proximal side.
    """
    n, c = len(contacts), cases.shape[1]
    forces = np.einsum("nij,njc->nic", contacts.rotations, cases.reshape(n, 3, c))  # world
    points = structure.foot_points()
    out = np.zeros((len(structure.joints), c))
    for k, joint in enumerate(structure.joints):
        distal = np.array([leg.module in joint.distal_modules for leg in structure.legs])
        arms = points[distal] - joint.origin
        moments = np.einsum("nij,njc->nic", skew(arms), forces[distal])  # (n_distal, 3, c)
        out[k] = joint.axis @ moments.sum(axis=0)
    return out


def applied_spring_moments(structure: StanceStructure, load: StanceLoad) -> np.ndarray:
    """(nc,) moments of the applied load on each joint's distal side about its axis [N m].

    Raises
    ------
    InputError
        The structure has compliant joints but the load was not split by module.
    """
    if structure.joints and not load.parts:
        raise InputError("compliant inter-module joints need the load split by module")
    return np.array(
        [
            sum(
                (joint.axis @ part.moment_about(joint.origin))
                for part in load.parts
                if part.module in joint.distal_modules
            )
            for joint in structure.joints
        ],
        dtype=float,
    )


def _spring_terms(
    structure: StanceStructure, contacts: ContactSet, load: StanceLoad, cases: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Spring moments ``m^J`` of the load cases (column 0 the applied load) and their Mohr terms
    ``sum_J m_i^J m_j^J / k_J``."""
    moments = spring_moments(structure, contacts, cases)
    moments[:, 0] += applied_spring_moments(structure, load)
    stiffness = np.array([j.stiffness_Nm_per_rad for j in structure.joints])
    return moments, (moments / stiffness[:, None]).T @ moments


def _sensitivity(unit_cases: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """(n, n) ``dN_i / dh_j`` [N/mm]: foot i's normal force per millimetre foot j stands low."""
    n = unit_cases.shape[0] // 3
    if delta.shape[0] == 0:
        return np.zeros((n, n))
    normal = unit_cases[2::3]  # (n, r) the normal components of the unit cases
    return -1e-3 * normal @ np.linalg.solve(delta, normal.T)


def _canonical(contacts: ContactSet, load: StanceLoad, structure: StanceStructure, redundants):
    """The basic system, its (3n, 1 + r) load cases, their (1 + r, 1 + r) Mohr integrals
    (spring terms added; ``delta = mohr[1:, 1:]``, ``delta_0 = mohr[1:, 0]``), ``delta``'s
    condition number and the springs' moments per case (``None`` on a rigid platform)."""
    system, cases = _basic_system_cases(contacts, load, redundants)
    spring_cases = None
    if structure.joints:
        spring_cases, spring_mohr = _spring_terms(structure, contacts, load, cases)
    if len(system.redundant) == 0:
        return system, cases, np.zeros((1, 1)), 1.0, spring_cases
    mohr = mohr_matrices(structure, contacts, cases)
    if structure.joints:
        mohr = mohr + spring_mohr
    delta_condition = _condition(mohr[1:, 1:])
    if not math.isfinite(delta_condition) or 1.0 / delta_condition < SINGULAR_RCOND:
        raise SingularFlexibilityError(
            f"the flexibility matrix of support {', '.join(contacts.names)} is singular "
            f"(condition {delta_condition:.3g}): some redundant reactions meet no compliance; "
            "give the legs' axial stiffness EA (or terrain compliance)"
        )
    return system, cases, mohr, delta_condition, spring_cases


def foothold_sensitivity(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    redundants: Sequence[str] | None = None,
) -> np.ndarray:
    """(3n, 3n) ``d f / d d``: the world foot forces [N] per metre of foothold displacement
    ``d`` (contact frames, ``t1, t2, n`` per foot), ``R U delta^-1 U^T`` (:func:`solve_flexibility`
    [I]); the forces are linear in ``d``, so ``f(d) = f(0) + S d`` exactly."""
    system, _, mohr, _, _ = _canonical(contacts, load, structure, redundants)
    delta = mohr[1:, 1:]
    n = len(contacts)
    if delta.shape[0] == 0:
        return np.zeros((3 * n, 3 * n))
    U = system.unit_cases
    contact = U @ np.linalg.solve(delta, U.T)  # (3n, 3n) contact-frame reactions per d
    blocks = contact.reshape(n, 3, 3 * n)
    return np.einsum("nij,njk->nik", contacts.rotations, blocks).reshape(3 * n, 3 * n)


def solve_flexibility(
    contacts: ContactSet,
    load: StanceLoad,
    structure: StanceStructure,
    redundants: Sequence[str] | None = None,
    imposed: np.ndarray | None = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Foot forces (n, 3) world [N] by the flexibility method, and diagnostics.

    ``imposed`` (n, 3): displacements of the footholds [m] in their contact frames (``t1, t2,
    n``; a foot standing 2 mm low is ``(0, 0, -0.002)``), the support settlements of the
    structure. The complementary energy ``1/2 f^T C f - sum_i f_i . d_i`` (the reactions' work
    through them) is stationary over the redundants where ``delta X = -delta_0 + U^T d``,
    ``U`` the reactions of the unit cases (every component, the basic system's included) [I].
    The diagnostics carry the sensitivity ``dN_i / dh_j`` [N/mm]: the change of foot i's
    normal force per millimetre foot j stands low along its normal (``U delta^-1 U^T``'s
    normal-normal block; symmetric by Maxwell-Betti).

    With compliant inter-module joints the spring terms ``sum_J m_i^J m_j^J / k_J`` are added
    to eq. (9)'s coefficients (module docstring) and the diagnostics give each spring's rotation
    ``M_J / k_J`` [rad] (``joint_rotations_rad``).

    Raises
    ------
    MechanismError
        The support set is a mechanism.
    SingularFlexibilityError
        The canonical equations are singular (e.g. axially rigid collinear legs: give ``EA``).
    """
    system, cases, mohr, delta_condition, spring_cases = _canonical(
        contacts, load, structure, redundants
    )
    r = len(system.redundant)
    names = contacts.component_names()
    delta = mohr[1:, 1:]
    if r == 0:
        x, reactions = np.zeros(0), system.f0
    else:
        displaced = None if imposed is None else np.asarray(imposed, dtype=float).reshape(1, -1)
        xs, found = canonical_solve(cases[None], mohr[None], displaced)
        x, reactions = xs[0], found[0]
    forces = contacts.to_world(reactions.reshape(-1, 3))
    diagnostics = {
        "redundant_count": r,
        "redundants": [names[i] for i in system.redundant.tolist()],
        "basic_system": [names[i] for i in system.basic.tolist()],
        "basic_condition_number": system.condition,
        "condition_number": delta_condition,
        "redundant_values": x.tolist(),
        "sensitivity_N_per_mm": _sensitivity(system.unit_cases, delta).tolist(),
    }
    if spring_cases is not None:
        moment_Nm = spring_cases[:, 0] + spring_cases[:, 1:] @ x
        diagnostics["joint_rotations_rad"] = {
            j.name: float(m / j.stiffness_Nm_per_rad)
            for j, m in zip(structure.joints, moment_Nm, strict=True)
        }
    return forces, diagnostics
