"""Independent direct-stiffness analysis of a legged robot's stance as a 3-D frame.

This is a test helper: a reference to cross-check legforce's flexibility-method foot forces.
It deliberately imports nothing from ``legforce`` (only numpy), so that a shared mistake cannot
make both sides agree.

Model
-----
* Every leg segment is an Euler-Bernoulli space-frame element (12 DOF, no shear deformation,
  linear, small displacements) with the standard local stiffness matrix; node DOF order
  ``(u_x, u_y, u_z, theta_x, theta_y, theta_z)`` in world axes.
* Local axes of a segment: ``x`` from ``start`` to ``end``; ``y`` = the given ``y_axis`` (it must
  be a unit vector perpendicular to ``x`` to 1e-9; it is then re-orthonormalised against ``x``
  so that the local frame is orthonormal to round-off); ``z = x cross y``.
* ``EI_y`` is the bending stiffness for bending about local ``y``: a moment whose vector is
  along local ``y`` (it bends the segment in its local x-z plane, deflection along local ``z``).
  ``EI_z`` likewise about local ``z`` (deflection along local ``y``). ``GI_x`` is the torsional
  stiffness (moment along local ``x``), ``EA`` the axial stiffness.
* ``EA = None`` means axially rigid, treated exactly: the constraint ``x . (u_end - u_start) = 0``
  is eliminated by a null-space basis (no penalty), and the axial force is recovered as its
  Lagrange multiplier. The result is then the exact limit ``EA -> infinity``.
* The platform is rigid: one master node (at ``load["point"]``) with 6 DOF; every hip node (the
  first segment's ``start``) is slaved to it, ``u_hip = u_m + theta_m x (x_hip - x_m)``,
  ``theta_hip = theta_m``, by a transformation of the DOFs (not by stiff elements). The hip is a
  rigid (clamped) connection of the first segment to the platform.
* Optionally (``modules`` and ``springs`` in the structure) the platform is a chain of rigid
  modules instead, each a master node; a module's master is a *hinge* child of its parent's:
  the same rigid motion plus one small rotation per spring between them (a new unknown with its
  rotational stiffness ``k``), by the same kind of transformation; each hip is slaved to its
  module's master. The load is then given per module.
* Every foot (last segment's ``end``) is pinned: its three translations are fixed, its rotations
  are free, so it transmits no moment.
* Optionally a foothold is displaced (settlement, foothold error): the foot's fixed translations
  are prescribed, ``u = R d`` with ``d`` given in the contact frame (columns of ``R``: ``t1, t2,
  n``). Prescribed displacements are exact: the known DOFs are partitioned out and their
  ``K_fs u_s`` moved to the right-hand side (and to the right-hand side of the rigid-member
  constraints), no penalty.
* Optionally a foot stands on terrain springs (``terrain: {k_n, k_t}`` of a leg, with its contact
  frame): the foot node is then free and joined to a fixed ground node at the same point by a
  translational spring of stiffness ``R diag(k_t, k_t, k_n) R^T``; a foothold displacement moves
  the ground node.

Sign conventions of the results
-------------------------------
* ``reactions[foot]`` is the force of the ground ON the robot, in world axes [N]. Hence
  ``sum(R) + F = 0`` and ``sum((x_foot - p) x R) + M = 0`` for the load ``(p, F, M)``.
* ``platform_displacement`` is ``(u_x, u_y, u_z, theta_x, theta_y, theta_z)`` of the platform:
  the displacement of the platform point at ``load["point"]`` [m] and the platform's small
  rotation vector [rad], world axes.
* ``foot_displacements[foot]`` is the foot point's translation, world axes [m]: the foothold's
  ``R d`` for a pinned foot, less the terrain springs' compression on springs.
* ``residual`` is the Euclidean norm of the equilibrium residual (mixed N and N m): the global
  wrench balance of the six numbers above plus the out-of-balance forces at every free DOF.

Errors
------
``ValueError`` for a mechanism: the reduced stiffness (after the platform, support and
rigid-member constraints) scaled to unit diagonal has an eigenvalue below ``MECHANISM_TOL``
(1e-12), e.g. fewer than three feet or collinear feet; for redundant ``EA = None`` constraints
(their axial forces are then not unique, e.g. four axially rigid straight vertical legs); and for
malformed input (broken chain, non-perpendicular ``y_axis``, missing ``EA`` key, non-positive
stiffness, repeated foot name).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Beam",
    "FrameSolution",
    "beam_axes",
    "local_stiffness",
    "solve_frame",
    "solve_stance",
]

FloatArray = NDArray[np.float64]

#: Tolerance on ``|y| - 1`` and ``y . x`` of a given ``y_axis``.
AXIS_TOL = 1e-9
#: Smallest admissible eigenvalue of the Jacobi-scaled (unit-diagonal) reduced stiffness.
MECHANISM_TOL = 1e-12
#: Smallest admissible singular value of the row-normalised rigid-member constraint matrix.
CONSTRAINT_TOL = 1e-10


@dataclass(frozen=True)
class Beam:
    """A 12-DOF Euler-Bernoulli space-frame element between nodes ``i`` (start) and ``j`` (end).

    Parameters
    ----------
    i, j
        Node indices of the start and end; local ``x`` points from ``i`` to ``j``.
    EI_y, EI_z
        Bending stiffnesses about local ``y`` and local ``z`` [N m^2].
    GI_x
        Torsional stiffness [N m^2].
    EA
        Axial stiffness [N]; ``None`` for an axially rigid member (exact constraint).
    y_axis
        Local ``y`` axis in world coordinates: unit, perpendicular to ``x``.
    """

    i: int
    j: int
    EI_y: float
    EI_z: float
    GI_x: float
    EA: float | None
    y_axis: tuple[float, float, float]


@dataclass(frozen=True)
class FrameSolution:
    """Result of :func:`solve_frame`.

    Attributes
    ----------
    displacements
        ``(n_nodes, 6)`` nodal displacements and rotations, world axes.
    reactions
        ``(n_nodes, 6)`` support reactions (forces then moments, world axes) acting on the
        structure at the fixed DOFs; zero at every DOF that is not fixed.
    end_forces
        One ``(12,)`` vector per element: the forces and moments the nodes ``i`` then ``j``
        exert on the element, world axes (including the axial force of a rigid member).
    axial_forces
        Axial force of every element, tension positive [N].
    residual
        Norm of the out-of-balance generalised forces at the free (reduced) DOFs.
    spring_rotations
        Rotation of every hinge spring [rad], in the order of ``hinges`` and their springs.
    """

    displacements: FloatArray
    reactions: FloatArray
    end_forces: list[FloatArray]
    axial_forces: FloatArray
    residual: float
    spring_rotations: FloatArray = field(default_factory=lambda: np.zeros(0))


def _skew(v: FloatArray) -> FloatArray:
    """Matrix ``S`` with ``S @ w == np.cross(v, w)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def beam_axes(start: ArrayLike, end: ArrayLike, y_axis: ArrayLike) -> tuple[FloatArray, float]:
    """Rotation matrix from world to local axes, and the length.

    Parameters
    ----------
    start, end
        End points of the element, world coordinates [m].
    y_axis
        Local ``y`` axis; must be unit and perpendicular to ``end - start`` to ``AXIS_TOL``.

    Returns
    -------
    R : ndarray, shape (3, 3)
        Rows are the local ``x, y, z`` axes in world coordinates (``v_local = R @ v_world``).
    length : float
        Element length [m].

    Raises
    ------
    ValueError
        Zero length, or a ``y_axis`` that is not a unit vector perpendicular to ``x``.
    """
    d = np.asarray(end, dtype=float) - np.asarray(start, dtype=float)
    length = float(np.linalg.norm(d))
    if not np.isfinite(length) or length <= 0.0:
        raise ValueError(f"element of zero or non-finite length between {start} and {end}")
    x = d / length
    y = np.asarray(y_axis, dtype=float)
    if y.shape != (3,) or not np.all(np.isfinite(y)):
        raise ValueError(f"y_axis must be 3 finite numbers, got {y_axis!r}")
    if abs(np.linalg.norm(y) - 1.0) > AXIS_TOL or abs(y @ x) > AXIS_TOL:
        raise ValueError(
            f"y_axis {y.tolist()} is not a unit vector perpendicular to the element axis "
            f"{x.tolist()} (|y| - 1 = {np.linalg.norm(y) - 1.0:.3g}, y.x = {y @ x:.3g})"
        )
    y = y - (y @ x) * x
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    return np.vstack([x, y, z]), length


def local_stiffness(
    length: float, EI_y: float, EI_z: float, GI_x: float, EA: float | None
) -> FloatArray:
    """Standard 12x12 local stiffness matrix of an Euler-Bernoulli space-frame element.

    Parameters
    ----------
    length
        Element length ``L`` [m].
    EI_y, EI_z, GI_x
        Bending stiffness about local ``y`` and ``z``, torsional stiffness [N m^2].
    EA
        Axial stiffness [N]; ``None`` leaves the axial terms zero (rigid member, handled by a
        constraint in :func:`solve_frame`).

    Returns
    -------
    ndarray, shape (12, 12)
        Local DOF order ``(u, v, w, theta_x, theta_y, theta_z)`` at ``i`` then at ``j``.
    """
    L = float(length)
    k = np.zeros((12, 12))
    if EA is not None:
        a = EA / L
        k[np.ix_([0, 6], [0, 6])] = [[a, -a], [-a, a]]
    t = GI_x / L
    k[np.ix_([3, 9], [3, 9])] = [[t, -t], [-t, t]]
    # Bending in the local x-y plane (about z): v and theta_z = dv/dx.
    c = EI_z / L**3
    k[np.ix_([1, 5, 7, 11], [1, 5, 7, 11])] = c * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    # Bending in the local x-z plane (about y): w and theta_y = -dw/dx.
    c = EI_y / L**3
    k[np.ix_([2, 4, 8, 10], [2, 4, 8, 10])] = c * np.array(
        [
            [12.0, -6 * L, -12.0, -6 * L],
            [-6 * L, 4 * L**2, 6 * L, 2 * L**2],
            [-12.0, 6 * L, 12.0, 6 * L],
            [-6 * L, 2 * L**2, 6 * L, 4 * L**2],
        ]
    )
    return k


def _check_stiffness(name: str, value: float | None, allow_none: bool) -> None:
    if value is None and allow_none:
        return
    if value is None or not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")


def solve_frame(
    nodes: ArrayLike,
    elements: Sequence[Beam],
    fixed: Mapping[int, Sequence[int]],
    loads: Mapping[int, ArrayLike],
    rigid: Mapping[int, int] | None = None,
    hinges: Mapping[int, tuple[int, Sequence[tuple[ArrayLike, ArrayLike, float]]]] | None = None,
    prescribed: Mapping[int, ArrayLike] | None = None,
    translational_springs: Sequence[tuple[int, int, ArrayLike]] = (),
) -> FrameSolution:
    """Linear static analysis of a space frame by the direct stiffness method.

    Parameters
    ----------
    nodes
        ``(n, 3)`` node coordinates, world axes [m].
    elements
        The beams.
    fixed
        ``{node: dofs}``: the DOFs (0-2 translations, 3-5 rotations) held at zero.
    loads
        ``{node: (Fx, Fy, Fz, Mx, My, Mz)}`` external nodal forces and moments, world axes.
    rigid
        ``{slave: master}``: slave nodes rigidly attached to master nodes,
        ``u_s = u_m + theta_m x (x_s - x_m)``, ``theta_s = theta_m`` (eliminated by a
        transformation). A master must not itself be a slave; slaves must not be fixed.
        A master may be a hinge child.
    hinges
        ``{child: (parent, [(origin, axis, k), ...])}``: node ``child`` moves with node
        ``parent`` rigidly except for small rotations ``phi`` about the unit ``axis`` through
        ``origin`` of each spring (in series), ``u_c = u_p + theta_p x (x_c - x_p)
        + sum phi a x (x_c - o)``, ``theta_c = theta_p + sum phi a``; each ``phi`` is a new
        unknown with a rotational spring of stiffness ``k`` [N m/rad]. No springs: a rigid
        link. No loops; hinge nodes are neither fixed nor rigid slaves (reactions are recovered
        from the elements at the fixed nodes).
    prescribed
        ``{node: (u_x, u_y, u_z, theta_x, theta_y, theta_z)}``: enforced displacements of fixed
        DOFs (a settlement); non-zero only where the DOF is fixed. Exact: ``u = T q + u_s``
        with ``u_s`` the known displacements, the equations ``T^T K T q = T^T (F - K u_s)``
        (``K_fs u_s`` on the right-hand side), the rigid-member constraints
        ``C T q = -C u_s``.
    translational_springs
        ``[(i, j, K)]``: translational springs between nodes ``i`` and ``j`` with the symmetric
        positive definite (3, 3) stiffness ``K`` [N/m], world axes (force on ``j``:
        ``K (u_i - u_j)``).

    Returns
    -------
    FrameSolution

    Raises
    ------
    ValueError
        Bad input, a mechanism (singular reduced stiffness), or axially rigid members whose
        constraints are redundant (their axial forces are then not unique).
    """
    X = np.asarray(nodes, dtype=float)
    if X.ndim != 2 or X.shape[1] != 3 or not np.all(np.isfinite(X)):
        raise ValueError("nodes must be an (n, 3) array of finite coordinates")
    n = X.shape[0]
    ndof = 6 * n
    rigid = dict(rigid or {})

    def check_node(k: int, what: str) -> None:
        if not (isinstance(k, (int, np.integer)) and 0 <= k < n):
            raise ValueError(f"{what}: node {k!r} does not exist (0..{n - 1})")

    for s, m in rigid.items():
        check_node(s, "rigid slave")
        check_node(m, "rigid master")
        if m in rigid or s == m:
            raise ValueError(f"rigid link {s} -> {m}: a master cannot itself be a slave")
        if s in fixed:
            raise ValueError(f"node {s} is both a rigid slave and fixed")
    is_fixed = np.zeros(ndof, dtype=bool)
    for node, dofs in fixed.items():
        check_node(node, "fixed")
        for d in dofs:
            if d not in range(6):
                raise ValueError(f"fixed DOF {d!r} of node {node} is not in 0..5")
            is_fixed[6 * node + d] = True
    settled = np.zeros(ndof)  # u_s: the known displacements of the fixed DOFs
    for node, value in (prescribed or {}).items():
        check_node(node, "prescribed")
        d = np.asarray(value, dtype=float)
        if d.shape != (6,) or not np.all(np.isfinite(d)):
            raise ValueError(f"prescribed displacement of node {node} must be 6 finite numbers")
        free = ~is_fixed[6 * node : 6 * node + 6] & (d != 0.0)
        if np.any(free):
            raise ValueError(
                f"prescribed displacement of node {node}: DOFs {np.flatnonzero(free).tolist()} "
                "are not fixed"
            )
        settled[6 * node : 6 * node + 6] = d

    # Transformation u = T q: independent free DOFs, then one rotation per hinge spring.
    hinges = dict(hinges or {})
    for c, (pa, springs) in hinges.items():
        check_node(c, "hinge child")
        check_node(pa, "hinge parent")
        if c in rigid or c in fixed or pa in rigid or pa in fixed or c == pa:
            raise ValueError(f"hinge {pa} -> {c}: nodes must be distinct, free, non-slave masters")
        for _origin, axis, k in springs:
            _check_stiffness(f"hinge {pa} -> {c} spring stiffness", k, allow_none=False)
            if abs(np.linalg.norm(np.asarray(axis, dtype=float)) - 1.0) > AXIS_TOL:
                raise ValueError(f"hinge {pa} -> {c}: spring axis {axis!r} is not a unit vector")
    independent = [
        6 * k + d
        for k in range(n)
        if k not in rigid and k not in hinges
        for d in range(6)
        if not is_fixed[6 * k + d]
    ]
    col = {dof: c for c, dof in enumerate(independent)}
    spring_list = [spring for _, springs in hinges.values() for spring in springs]
    T = np.zeros((ndof, len(independent) + len(spring_list)))
    for dof, c in col.items():
        T[dof, c] = 1.0

    def rigid_block(offset: FloatArray) -> FloatArray:
        block = np.eye(6)
        block[:3, 3:] = -_skew(offset)  # theta x d = -d x theta
        return block

    first_col, start = {}, len(independent)
    for c, (_, springs) in hinges.items():  # the springs' columns, in the order of spring_list
        first_col[c] = start
        start += len(springs)
    pending = dict(hinges)
    while pending:  # parents before children
        ready = [c for c, (pa, _) in pending.items() if pa not in pending]
        if not ready:
            raise ValueError(f"hinges {sorted(pending)} form a loop")
        for c in ready:
            pa, springs = pending.pop(c)
            T[6 * c : 6 * c + 6] = rigid_block(X[c] - X[pa]) @ T[6 * pa : 6 * pa + 6]
            for spring_col, (origin, axis, _k) in enumerate(springs, start=first_col[c]):
                a = np.asarray(axis, dtype=float)
                T[6 * c : 6 * c + 3, spring_col] += np.cross(a, X[c] - np.asarray(origin, float))
                T[6 * c + 3 : 6 * c + 6, spring_col] += a
    for s, m in rigid.items():
        T[6 * s : 6 * s + 6] = rigid_block(X[s] - X[m]) @ T[6 * m : 6 * m + 6]
    spring_stiffness = np.zeros(T.shape[1])
    spring_stiffness[len(independent) :] = [k for _, _, k in spring_list]

    # Assembly.
    K = np.zeros((ndof, ndof))
    rows: list[FloatArray] = []
    rigid_index: list[int] = []
    transforms: list[FloatArray] = []
    stiffnesses: list[FloatArray] = []
    for e, b in enumerate(elements):
        check_node(b.i, f"element {e}")
        check_node(b.j, f"element {e}")
        if b.i == b.j:
            raise ValueError(f"element {e} starts and ends at node {b.i}")
        for name in ("EI_y", "EI_z", "GI_x"):
            _check_stiffness(f"element {e} {name}", getattr(b, name), allow_none=False)
        _check_stiffness(f"element {e} EA", b.EA, allow_none=True)
        R, length = beam_axes(X[b.i], X[b.j], b.y_axis)
        Te = np.kron(np.eye(4), R)
        kg = Te.T @ local_stiffness(length, b.EI_y, b.EI_z, b.GI_x, b.EA) @ Te
        idx = np.r_[6 * b.i : 6 * b.i + 6, 6 * b.j : 6 * b.j + 6]
        K[np.ix_(idx, idx)] += kg
        transforms.append(Te)
        stiffnesses.append(kg)
        if b.EA is None:
            c = np.zeros(ndof)
            c[6 * b.i : 6 * b.i + 3] = -R[0]
            c[6 * b.j : 6 * b.j + 3] = R[0]
            rows.append(c)
            rigid_index.append(e)

    for number, (i, j, stiffness) in enumerate(translational_springs):
        check_node(i, f"spring {number}")
        check_node(j, f"spring {number}")
        ks = np.asarray(stiffness, dtype=float)
        if (
            ks.shape != (3, 3)
            or not np.all(np.isfinite(ks))
            or not np.allclose(ks, ks.T, rtol=1e-12, atol=0.0)
            or np.linalg.eigvalsh(ks).min() <= 0.0
        ):
            raise ValueError(f"spring {number}: stiffness must be symmetric positive definite")
        for a, b, sign in ((i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)):
            K[6 * a : 6 * a + 3, 6 * b : 6 * b + 3] += sign * ks

    F = np.zeros(ndof)
    for node, f in loads.items():
        check_node(node, "load")
        f = np.asarray(f, dtype=float)
        if f.shape != (6,) or not np.all(np.isfinite(f)):
            raise ValueError(f"load at node {node} must be 6 finite numbers")
        F[6 * node : 6 * node + 6] += f

    Kq = T.T @ K @ T + np.diag(spring_stiffness)
    Fq = T.T @ (F - K @ settled)  # K_fs u_s to the right-hand side
    nq = Kq.shape[0]

    # Exact axial rigidity: q = N r with A N = 0.
    if rows:
        A = np.vstack(rows) @ T
        norms = np.linalg.norm(A, axis=1)
        if np.any(norms == 0.0):
            bad = [rigid_index[k] for k in np.flatnonzero(norms == 0.0)]
            raise ValueError(
                f"axially rigid elements {bad} are not deformable: force indeterminate"
            )
        U, sv, Vt = np.linalg.svd(A / norms[:, None])
        m = A.shape[0]
        if m > nq or sv.min() < CONSTRAINT_TOL:
            raise ValueError(
                "redundant axially rigid (EA = None) members: their axial forces are not unique "
                f"(smallest singular value {sv.min() if m <= nq else 0.0:.3g})"
            )
        N = Vt[m:].T
        # a particular solution of A q = -C u_s (the settled ends of rigid members)
        target = -(np.vstack(rows) @ settled) / norms
        q0 = Vt[:m].T @ ((U.T @ target) / sv)
    else:
        A = np.zeros((0, nq))
        N = np.eye(nq)
        q0 = np.zeros(nq)

    Kr = N.T @ Kq @ N
    Fr = N.T @ (Fq - Kq @ q0)
    if Kr.shape[0]:
        diag = np.diag(Kr).copy()
        if np.any(diag <= 0.0):
            raise ValueError("mechanism: some degree of freedom has no stiffness")
        s = 1.0 / np.sqrt(diag)
        lam_min = np.linalg.eigvalsh(s[:, None] * Kr * s[None, :]).min()
        if lam_min < MECHANISM_TOL:
            raise ValueError(
                "mechanism: the reduced stiffness matrix is singular "
                f"(smallest scaled eigenvalue {lam_min:.3g})"
            )
        r = np.linalg.solve(Kr, Fr)
    else:
        r = np.zeros(0)
    q = q0 + N @ r
    u = T @ q + settled

    # Axial forces of rigid members (Lagrange multipliers): A^T lam = Fq - Kq q.
    lam = np.linalg.lstsq(A.T, Fq - Kq @ q, rcond=None)[0] if rows else np.zeros(0)

    end_forces: list[FloatArray] = []
    axial = np.zeros(len(elements))
    internal = np.zeros(ndof)
    for e, b in enumerate(elements):
        idx = np.r_[6 * b.i : 6 * b.i + 6, 6 * b.j : 6 * b.j + 6]
        fe = stiffnesses[e] @ u[idx]
        end_forces.append(fe)
        internal[idx] += fe
    for i, j, stiffness in translational_springs:
        ks = np.asarray(stiffness, dtype=float)
        stretch = u[6 * i : 6 * i + 3] - u[6 * j : 6 * j + 3]
        internal[6 * i : 6 * i + 3] += ks @ stretch
        internal[6 * j : 6 * j + 3] -= ks @ stretch
    for k, e in enumerate(rigid_index):
        b = elements[e]
        idx = np.r_[6 * b.i : 6 * b.i + 6, 6 * b.j : 6 * b.j + 6]
        fc = rows[k][idx] * lam[k]
        end_forces[e] = end_forces[e] + fc
        internal[idx] += fc
    for e in range(len(elements)):
        axial[e] = (transforms[e] @ end_forces[e])[6]  # local x force at the end node j

    g = internal - F  # out of balance: the reactions at fixed DOFs, zero elsewhere
    reactions = np.where(is_fixed, g, 0.0).reshape(n, 6)
    residual = float(np.linalg.norm(T.T @ g + spring_stiffness * q))
    return FrameSolution(
        displacements=u.reshape(n, 6),
        reactions=reactions,
        end_forces=end_forces,
        axial_forces=axial,
        residual=residual,
        spring_rotations=q[len(independent) :].copy(),
    )


def _vec3(value: object, what: str) -> FloatArray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    return v


def _rotation(value: object, what: str) -> FloatArray:
    R = np.asarray(value, dtype=float)
    if (
        R.shape != (3, 3)
        or not np.all(np.isfinite(R))
        or np.abs(R.T @ R - np.eye(3)).max() > AXIS_TOL
        or np.linalg.det(R) < 0.0
    ):
        raise ValueError(f"{what} must be a (3, 3) rotation (orthonormal, right handed)")
    return R


def _module_loads(load: dict, p: FloatArray, module_node: dict[str, int]) -> dict[int, FloatArray]:
    """Nodal loads at the module masters (all at ``p``) from ``load["parts"]``."""
    loads: dict[int, FloatArray] = {}
    for k, part in enumerate(load["parts"]):
        module = part["module"]
        if module not in module_node:
            raise ValueError(f"load parts[{k}]: unknown module {module!r}")
        f = _vec3(part["force"], f"load parts[{k}].force")
        x = _vec3(part["point"], f"load parts[{k}].point")
        m = _vec3(part.get("moment", [0.0, 0.0, 0.0]), f"load parts[{k}].moment")
        node = module_node[module]
        loads[node] = loads.get(node, np.zeros(6)) + np.r_[f, m + np.cross(x - p, f)]
    return loads


def _module_hinges(
    structure: dict, module_node: dict[str, int]
) -> dict[int, tuple[int, list[tuple[FloatArray, FloatArray, float]]]]:
    """Hinges between consecutive module masters: the springs from each module to its parent."""
    parents = {m["name"]: m["parent"] for m in structure["modules"]}
    hinges: dict[int, tuple[int, list[tuple[FloatArray, FloatArray, float]]]] = {}
    for name, parent in parents.items():
        if parent is not None:
            if parent not in module_node:
                raise ValueError(f"module {name}: unknown parent {parent!r}")
            hinges[module_node[name]] = (module_node[parent], [])
    for k, spring in enumerate(structure.get("springs", [])):
        child, parent = spring["child"], spring["parent"]
        if child not in parents or parents[child] != parent:
            raise ValueError(f"springs[{k}] joins {parent} -> {child}, not a module and its parent")
        axis = _vec3(spring["axis"], f"springs[{k}].axis")
        origin = _vec3(spring["origin"], f"springs[{k}].origin")
        hinges[module_node[child]][1].append((origin, axis, float(spring["stiffness_Nm_per_rad"])))
    return hinges


def solve_stance(
    structure: dict,
    load: dict,
    contact_frames: Mapping[str, ArrayLike] | None = None,
    foothold_errors: Mapping[str, ArrayLike] | None = None,
) -> dict:
    """Foot reactions of a stance: legs clamped to a platform, feet pinned to the ground
    (directly, or through terrain springs), footholds optionally displaced.

    The platform is one rigid body, or, when ``structure`` has ``modules``, rigid modules (one
    master node each) joined by the rotational ``springs`` between a module and its parent
    (hinges of :func:`solve_frame`; a module with no spring to its parent is rigidly linked to
    it). Each leg's hip is clamped to the master of its ``module``.

    Parameters
    ----------
    structure
        ``{"legs": [{"foot": name, "segments": [{"start", "end", "EI_y", "EI_z", "GI_x",
        "EA", "y_axis"}, ...], "module": name (with modules)}, ...], "modules": [{"name",
        "parent"}, ...] (optional), "springs": [{"parent", "child", "origin", "axis",
        "stiffness_Nm_per_rad"}, ...] (optional)}`` in world coordinates; the segments of a leg
        form a chain from the hip (first ``start``) to the foot (last ``end``); a leg's
        ``"terrain": {"k_n", "k_t"}`` [N/m] puts its foot on terrain springs (normal and
        tangential, in its contact frame). See the module docstring for the conventions.
    contact_frames
        ``{foot: (3, 3)}`` contact frame to world, columns ``t1, t2, n`` (orthonormal, right
        handed): needed for the feet on terrain springs and those with a foothold error.
    foothold_errors
        ``{foot: (t1, t2, n)}`` displacement of the foothold in its contact frame [m] (e.g.
        ``(0, 0, -0.002)``: the ground under the foot 2 mm lower), enforced exactly.
    load
        ``{"point": [x, y, z], "force": [Fx, Fy, Fz], "moment": [Mx, My, Mz]}``: the total
        external wrench on the platform, moment about ``point``; with modules also ``"parts":
        [{"module", "point", "force", "moment"}, ...]``, the same load split by module (then
        the parts are applied and the total is only the check of the residual).

    Returns
    -------
    dict
        ``{"reactions": {foot: [Rx, Ry, Rz]}, "residual": float, "member_end_forces": {foot:
        [12 numbers per segment, hip to foot: the forces then moments nodes i and j exert on
        it, world axes]},
        "platform_displacement": [ux, uy, uz, theta_x, theta_y, theta_z],
        "spring_rotations": {spring name: rad}, "foot_displacements": {foot: [ux, uy, uz]}}``;
        reactions are the forces of the ground on the robot; the displacement is the first
        module's.

    Raises
    ------
    ValueError
        Malformed structure (broken chain, bad axes or stiffnesses, repeated foot names, a leg
        on an unknown module, loads not split by module), a mechanism, or redundant axially
        rigid members.
    """
    p = _vec3(load["point"], "load point")
    force = _vec3(load["force"], "load force")
    moment = _vec3(load["moment"], "load moment")
    legs = structure["legs"]
    if not legs:
        raise ValueError("structure has no legs")
    modules = [m["name"] for m in structure.get("modules", [])] or [None]
    if modules != [None] and "parts" not in load:
        raise ValueError("a platform of modules needs the load split by module (load parts)")

    points: list[FloatArray] = [p] * len(modules)  # one master per module, at the load point
    module_node = {name: k for k, name in enumerate(modules)}
    elements: list[Beam] = []
    rigid: dict[int, int] = {}
    fixed: dict[int, list[int]] = {}
    feet: dict[str, int] = {}  # the node whose reaction is the foot's (foot or ground node)
    foot_nodes: dict[str, int] = {}
    leg_elements: dict[str, list[int]] = {}
    frames = {
        str(k): _rotation(v, f"contact frame of {k}") for k, v in (contact_frames or {}).items()
    }
    errors = {
        str(k): _vec3(v, f"foothold error of {k}") for k, v in (foothold_errors or {}).items()
    }
    names = {str(leg["foot"]) for leg in legs}
    for what, given in (("contact frame", frames), ("foothold error", errors)):
        unknown = sorted(set(given) - names)
        if unknown:
            raise ValueError(f"{what} of feet {unknown}, which are not in the structure")
    prescribed: dict[int, FloatArray] = {}
    terrain_springs: list[tuple[int, int, FloatArray]] = []
    for leg_no, leg in enumerate(legs):
        name = str(leg["foot"])
        if name in feet:
            raise ValueError(f"foot {name!r} appears twice")
        if leg.get("module") not in module_node:
            raise ValueError(f"leg {leg_no} ({name}) is on unknown module {leg.get('module')!r}")
        segments = leg["segments"]
        if not segments:
            raise ValueError(f"leg {leg_no} ({name}) has no segments")
        hip = _vec3(segments[0]["start"], f"legs[{leg_no}].segments[0].start")
        points.append(hip)
        rigid[len(points) - 1] = module_node[leg.get("module")]
        prev = hip
        for k, seg in enumerate(segments):
            where = f"legs[{leg_no}].segments[{k}]"
            start = _vec3(seg["start"], f"{where}.start")
            end = _vec3(seg["end"], f"{where}.end")
            scale = max(1.0, float(np.linalg.norm(start)))
            if np.linalg.norm(start - prev) > 1e-9 * scale:
                raise ValueError(f"{where}.start {start.tolist()} is not the previous end")
            i = len(points) - 1
            points.append(end)
            if "EA" not in seg:
                raise ValueError(f"{where}.EA missing (give null for an axially rigid segment)")
            ea = seg["EA"]
            leg_elements.setdefault(name, []).append(len(elements))
            elements.append(
                Beam(
                    i=i,
                    j=i + 1,
                    EI_y=float(seg["EI_y"]),
                    EI_z=float(seg["EI_z"]),
                    GI_x=float(seg["GI_x"]),
                    EA=None if ea is None else float(ea),
                    y_axis=tuple(_vec3(seg["y_axis"], f"{where}.y_axis").tolist()),
                )
            )
            prev = end
        foot_nodes[name] = support = len(points) - 1
        needs_frame = leg.get("terrain") is not None or name in errors
        if needs_frame and name not in frames:
            raise ValueError(f"leg {leg_no} ({name}): terrain springs and a foothold error need "
                             "its contact frame (contact_frames)")  # fmt: skip
        if leg.get("terrain") is not None:  # a ground node, joined to the foot by the springs
            k_n, k_t = float(leg["terrain"]["k_n"]), float(leg["terrain"]["k_t"])
            _check_stiffness(f"leg {leg_no} ({name}) terrain k_n", k_n, allow_none=False)
            _check_stiffness(f"leg {leg_no} ({name}) terrain k_t", k_t, allow_none=False)
            R = frames[name]
            points.append(end)
            support = len(points) - 1
            terrain_springs.append((foot_nodes[name], support, R @ np.diag([k_t, k_t, k_n]) @ R.T))
            fixed[support] = [0, 1, 2, 3, 4, 5]
        else:
            fixed[support] = [0, 1, 2]
        feet[name] = support
        if name in errors:
            prescribed[support] = np.r_[frames[name] @ errors[name], 0.0, 0.0, 0.0]

    if modules == [None]:
        loads, hinges = {0: np.r_[force, moment]}, {}
    else:
        loads = _module_loads(load, p, module_node)
        hinges = _module_hinges(structure, module_node)
    sol = solve_frame(
        np.array(points),
        elements,
        fixed,
        loads,
        rigid=rigid,
        hinges=hinges,
        prescribed=prescribed,
        translational_springs=terrain_springs,
    )
    reactions = {name: sol.reactions[node, :3].copy() for name, node in feet.items()}
    total_force = force + sum(reactions.values())
    total_moment = moment + sum(np.cross(points[feet[f]] - p, r) for f, r in reactions.items())
    residual = float(np.sqrt(total_force @ total_force + total_moment @ total_moment))
    residual = float(np.hypot(residual, sol.residual))
    ordered = [  # solve_frame's order: by hinge (module), then the springs of that hinge
        s["name"]
        for name in modules[1:]
        for s in structure.get("springs", [])
        if s["child"] == name
    ]
    return {
        "reactions": {name: r.tolist() for name, r in reactions.items()},
        "residual": residual,
        "platform_displacement": sol.displacements[0].tolist(),
        "spring_rotations": dict(zip(ordered, sol.spring_rotations.tolist(), strict=True)),
        "foot_displacements": {
            name: sol.displacements[node, :3].tolist() for name, node in foot_nodes.items()
        },
        "member_end_forces": {
            name: [sol.end_forces[e].tolist() for e in indices]
            for name, indices in leg_elements.items()
        },
    }
