"""Linear elastic buckling of a stance's leg frame (issue 22, part 1).

The frame is the flexibility method's own structure (:mod:`legforce.beams.structure`): every support
leg a chain of the same Euler-Bernoulli segments, clamped at its hip to the rigid platform (or
to its module, where inter-module joints are compliant springs), its foot pinned on the terrain
(three translations held, or held by the terrain springs; rotations free). The platform's six
rigid-body motions (and the springs' rotations) are free: the frame may sway, as a robot's legs
do over their feet.

Each segment is divided into :data:`ELEMENTS_PER_SEGMENT` space-frame elements with the
standard elastic stiffness ``K_e`` (12 x 12, cubic Hermite bending, linear axial and torsion)
and the consistent geometric stiffness ``K_g`` of its axial force ``N`` (tension positive;
Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, section 15.3; McGuire, Gallagher
and Ziemian, *Matrix Structural Analysis*, 2nd ed., 2000, eq. 9.19 without the end-moment
terms), with the torsional term ``N I_p / A`` where the section is known. ``N = x . f`` is the
segment's axial force under the stance's foot force ``f`` (the legs' weight is not in the
structural model, as in :mod:`legforce.beams.internal`), constant along the segment.

The buckling load factor ``lambda`` is the least positive ``lambda`` with
``(K_e + lambda K_g) phi = 0``: every load of the stance times ``lambda`` makes the frame
neutrally stable (the linear, bifurcation estimate). It is found as the largest eigenvalue
``mu = 1 / lambda`` of ``-K_g phi = mu K_e phi`` (``K_e`` positive definite on a frame that is
not a mechanism); ``lambda = inf`` where no segment is compressed enough to have one.

Four cubic elements per segment put a pinned-pinned column's Euler load within 0.05 % above
the exact value (the tests check the closed forms of a pinned-pinned column and of a sway frame
of vertical legs, and an independent eigenvalue analysis with PyNite's matrices). An axially
rigid segment (``EA`` not given) gets an axial stiffness :data:`AXIAL_PENALTY` times its
element's bending stiffness ``12 EI / L^2``: the rigid limit to about 1e-6.

The rigid platform has its own second-order term: the forces on it (each leg's ``f_i`` at its
hip, the load at a point of its line of action) do work ``F . (theta x (theta x r)) / 2`` as
it turns by ``theta``, a geometric stiffness ``sum (r . F) I - sym(r F^T)`` on its rotations (a
load high above the hips lowers the factor, as an inverted pendulum). Left out where the caller
gives no load point, and on a platform of compliant modules (each module's term is not
modelled).

Not modelled: the end moments' share of ``K_g`` (lateral-torsional effects), and buckling of
the walls (:mod:`legforce.beams.modes` checks local wall buckling per section).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from legforce.beams.structure import (
    LegStructure,
    Segment,
    StanceStructure,
    skew,
    springs_world,
)
from legforce.core.errors import MechanismError
from legforce.core.threads import single_blas_thread

__all__ = [
    "AXIAL_PENALTY",
    "ELEMENTS_PER_SEGMENT",
    "FrameBuckling",
    "SegmentMode",
    "element_stiffness",
    "frame_buckling",
    "geometric_stiffness",
    "load_point",
]

#: space-frame elements per segment (module notes: 0.05 % on a pinned-pinned column)
ELEMENTS_PER_SEGMENT = 4
#: axial stiffness of an axially rigid element, times its bending stiffness 12 EI / L^2
AXIAL_PENALTY = 1e6
#: a segment whose share of the mode's strain energy is at least this is "in the mode"
MODE_SHARE_MIN = 0.05
#: segments named in a mode's location (the rest counted)
MODE_SHOWN = 4

#: decimals to which two segments' mode shares are the same share (see FrameBuckling.in_mode)
SHARE_DIGITS = 9
#: modes whose ``mu`` is within this (relative) of the largest are one mode cluster: their
#: shares are summed over the cluster (basis-independent), so that mirror-image sways whose
#: eigenvalues tie to rounding report the same shares on every machine
CLUSTER_RTOL = 1e-7


@dataclass(frozen=True)
class SegmentMode:
    """One segment in the frame's buckling analysis.

    Attributes
    ----------
    foot, segment
        The leg (foot name) and the segment's name.
    axial_N
        The segment's axial force in the stance [N] (tension positive).
    share
        Its share of the buckling mode's elastic strain energy [-] (the segments' shares sum
        to 1): where the mode bends.
    effective_length_m
        ``pi sqrt(E I_min / (lambda |N|))`` [m]: the length of a pinned-pinned column of the
        segment's least bending stiffness whose Euler load is the segment's force at the
        frame's buckling (``None``: not compressed, or no buckling).
    """

    foot: str
    segment: str
    axial_N: float
    share: float
    effective_length_m: float | None

    def to_dict(self) -> dict[str, object]:
        return {
            "foot": self.foot,
            "segment": self.segment,
            "axial_N": self.axial_N,
            "mode_share": self.share,
            "effective_length_m": self.effective_length_m,
        }


@dataclass(frozen=True)
class FrameBuckling:
    """The buckling analysis of a stance's leg frame.

    Attributes
    ----------
    factor
        The least positive buckling load factor ``lambda`` [-] (``inf``: no compression).
    segments
        Every support segment, legs in the structure's order.
    elements_per_segment
        The discretisation.
    """

    factor: float
    segments: tuple[SegmentMode, ...]
    elements_per_segment: int = ELEMENTS_PER_SEGMENT

    def in_mode(self, share: float = MODE_SHARE_MIN) -> list[SegmentMode]:
        """The segments that bend in the mode (share at least ``share``), most first; shares
        equal to :data:`SHARE_DIGITS` decimals (mirror-image legs, whose shares differ by
        rounding) keep the legs' order, so that the listing does not change with the last bits."""
        moving = [s for s in self.segments if s.share >= share]
        return sorted(moving, key=lambda s: -round(s.share, SHARE_DIGITS))

    def location(self) -> str:
        """``LF.lower 31 %, RF.lower 30 %, ...``: the :data:`MODE_SHOWN` segments that bend
        most (``-`` where there is no mode)."""
        if not math.isfinite(self.factor):
            return "-"
        moving = self.in_mode()
        shown = ", ".join(
            f"{s.foot}.{s.segment} {100 * s.share:.0f} %" for s in moving[:MODE_SHOWN]
        )
        more = len(moving) - MODE_SHOWN
        return shown + (f" and {more} more" if more > 0 else "")

    def to_dict(self) -> dict[str, object]:
        finite = math.isfinite(self.factor)
        return {
            "factor": self.factor if finite else None,
            "buckles": finite,
            "mode": self.location() if finite else None,
            "elements_per_segment": self.elements_per_segment,
            "segments": [s.to_dict() for s in self.segments],
        }


# -- element matrices ----------------------------------------------------------------------------
def element_stiffness(
    L: np.ndarray, EA: np.ndarray, EI_y: np.ndarray, EI_z: np.ndarray, GJ: np.ndarray
) -> np.ndarray:
    """(m, 12, 12) elastic stiffness of space-frame elements in their local axes.

    DOFs ``(u, v, w, theta_x, theta_y, theta_z)`` at each end; ``EI_y`` resists bending in the
    local x-z plane (deflection ``w``), ``EI_z`` in the x-y plane (deflection ``v``).
    """
    L = np.asarray(L, dtype=float)
    k = np.zeros((len(L), 12, 12))
    a, t = EA / L, GJ / L
    k[:, 0, 0] = k[:, 6, 6] = a
    k[:, 0, 6] = k[:, 6, 0] = -a
    k[:, 3, 3] = k[:, 9, 9] = t
    k[:, 3, 9] = k[:, 9, 3] = -t
    for EI, (v1, r1, v2, r2), sign in ((EI_z, (1, 5, 7, 11), 1.0), (EI_y, (2, 4, 8, 10), -1.0)):
        b = _bending(L)
        b[:, [0, 2], 1] *= sign
        b[:, [0, 2], 3] *= sign
        b[:, 1, [0, 2]] *= sign
        b[:, 3, [0, 2]] *= sign
        index = np.array([v1, r1, v2, r2])
        k[:, index[:, None], index[None, :]] += (EI / L**3)[:, None, None] * b
    return k


def _bending(L: np.ndarray) -> np.ndarray:
    """(m, 4, 4) ``[v1, r1, v2, r2]`` bending stiffness over ``EI / L^3``."""
    one = np.ones_like(L)
    return np.stack(
        [
            np.stack([12 * one, 6 * L, -12 * one, 6 * L], -1),
            np.stack([6 * L, 4 * L**2, -6 * L, 2 * L**2], -1),
            np.stack([-12 * one, -6 * L, 12 * one, -6 * L], -1),
            np.stack([6 * L, 2 * L**2, -6 * L, 4 * L**2], -1),
        ],
        -2,
    )


def geometric_stiffness(L: np.ndarray, N: np.ndarray, polar_over_area: np.ndarray) -> np.ndarray:
    """(m, 12, 12) consistent geometric stiffness of space-frame elements (local axes) under
    their axial forces ``N`` [N] (tension positive; module notes), with the torsional term
    ``N I_p / A / L`` (``polar_over_area`` ``I_p / A`` [m^2], 0 where unknown)."""
    L, N = np.asarray(L, dtype=float), np.asarray(N, dtype=float)
    k = np.zeros((len(L), 12, 12))
    for (v1, r1, v2, r2), sign in (((1, 5, 7, 11), 1.0), ((2, 4, 8, 10), -1.0)):
        one = np.ones_like(L)
        g = np.stack(
            [
                np.stack([6 / 5 * one, sign * L / 10, -6 / 5 * one, sign * L / 10], -1),
                np.stack([sign * L / 10, 2 * L**2 / 15, -sign * L / 10, -(L**2) / 30], -1),
                np.stack([-6 / 5 * one, -sign * L / 10, 6 / 5 * one, -sign * L / 10], -1),
                np.stack([sign * L / 10, -(L**2) / 30, -sign * L / 10, 2 * L**2 / 15], -1),
            ],
            -2,
        )
        index = np.array([v1, r1, v2, r2])
        k[:, index[:, None], index[None, :]] += (N / L)[:, None, None] * g
    torsion = N * polar_over_area / L
    k[:, 3, 3] += torsion
    k[:, 9, 9] += torsion
    k[:, 3, 9] -= torsion
    k[:, 9, 3] -= torsion
    return k


# -- the frame -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Elements:
    """The frame's elements as arrays (m elements) and their world nodes."""

    start: np.ndarray  # (m,) node index of each end
    end: np.ndarray
    rotation: np.ndarray  # (m, 3, 3) rows: local x, y, z in world
    k_e: np.ndarray  # (m, 12, 12) local
    k_g: np.ndarray  # (m, 12, 12) local, per the stance's axial forces
    segment: np.ndarray  # (m,) index into the segment list


def _segment_properties(segment: Segment, axial_N: float, parts: int) -> list[float]:
    """``L, EA, EI_y, EI_z, GJ, N, I_p / A`` of each of a segment's ``parts`` elements."""
    L = segment.length / parts
    if segment.EA is None:
        EA = AXIAL_PENALTY * 12.0 * max(segment.EI_y, segment.EI_z) / L**2
    else:
        EA = segment.EA
    section = segment.section
    polar = 0.0 if section is None else (section.I_y_m4 + section.I_z_m4) / section.A_m2
    return [L, EA, segment.EI_y, segment.EI_z, segment.GI_x, axial_N, polar]


def _leg_nodes(leg: LegStructure, parts: int) -> np.ndarray:
    """(k, 3) the leg's nodes from the hip to the foot [m]."""
    points = [leg.segments[0].start]
    for segment in leg.segments:
        for j in range(1, parts + 1):
            points.append(segment.start + (j / parts) * (segment.end - segment.start))
    return np.array(points)


def _transfer(structure: StanceStructure, hip: np.ndarray, module: str | None, reference):
    """(6, 6 + nc) motion of a hip node (translation, rotation) per platform DOF."""
    nc = len(structure.joints)
    out = np.zeros((6, 6 + nc))
    out[:3, :3] = np.eye(3)
    out[:3, 3:6] = -skew(hip - reference)
    out[3:, 3:6] = np.eye(3)
    for j, joint in enumerate(structure.joints):
        if module is not None and module in joint.distal_modules:
            out[:3, 6 + j] = np.cross(joint.axis, hip - joint.origin)
            out[3:, 6 + j] = joint.axis
    return out


def _assemble(structure: StanceStructure, forces_world: np.ndarray, parts: int):
    """The reduced ``K_e``, ``K_g`` (dense, platform DOFs first) and the element data."""
    reference = _reference(structure)
    nc = len(structure.joints)
    columns = 6 + nc
    transfer_blocks = []
    starts, ends, rotations, properties, seg_index = [], [], [], [], []
    segments: list[tuple[LegStructure, Segment, float]] = []
    node = 0
    springs = []
    for leg, force in zip(structure.legs, forces_world, strict=True):
        nodes = _leg_nodes(leg, parts)
        first = node
        for k in range(len(nodes)):
            if k == 0:
                transfer_blocks.append(
                    ("hip", _transfer(structure, nodes[0], leg.module, reference))
                )
            elif k == len(nodes) - 1:
                free = leg.terrain is not None
                transfer_blocks.append(("foot_spring" if free else "foot", None))
                if free:
                    R = leg.contact_rotation
                    kt, kn = leg.terrain.k_t, leg.terrain.k_n  # type: ignore[union-attr]
                    springs.append((first + k, springs_world(R, (kt, kt, kn))))
            else:
                transfer_blocks.append(("free", None))
        for s, segment in enumerate(leg.segments):
            axial = float(segment.axes[0] @ force)
            segments.append((leg, segment, axial))
            a = first + s * parts
            starts.extend(range(a, a + parts))
            ends.extend(range(a + 1, a + parts + 1))
            rotations.extend([segment.axes] * parts)
            properties.extend([_segment_properties(segment, axial, parts)] * parts)
            seg_index.extend([len(segments) - 1] * parts)
        node += len(nodes)
    T = _transfer_matrix(transfer_blocks, columns)
    L, EA, EI_y, EI_z, GJ, N, polar = np.array(properties).T
    elements = _Elements(
        np.array(starts), np.array(ends), np.array(rotations),
        element_stiffness(L, EA, EI_y, EI_z, GJ), geometric_stiffness(L, N, polar),
        np.array(seg_index),
    )  # fmt: skip
    reduce = _Reduction(T)
    K_e = reduce(_global(elements, elements.k_e, node, springs))
    K_g = reduce(_global(elements, elements.k_g, node, []))
    K_e[np.arange(6, 6 + nc), np.arange(6, 6 + nc)] += [
        j.stiffness_Nm_per_rad for j in structure.joints
    ]
    return K_e, K_g, elements, segments, T


class _Reduction:
    """``G -> T^T G T`` for a transfer matrix ``T`` most of whose rows select one reduced DOF
    that no other row touches (the legs' nodes): those rows are copied, only the rest (the
    hips', a few dozen) multiplied, about a fifth of the two dense products' time."""

    def __init__(self, T: np.ndarray) -> None:
        nonzero = T != 0
        per_row, per_column = nonzero.sum(axis=1), nonzero.sum(axis=0)
        column = nonzero.argmax(axis=1)
        picked = T[np.arange(len(T)), column]
        select = (per_row == 1) & (picked == 1.0) & (per_column[column] == 1)
        self.rows, self.columns = np.flatnonzero(select), column[select]
        self.rest = np.flatnonzero(~select)
        self.T_rest = T[self.rest]
        self.size = T.shape[1]

    def __call__(self, G: np.ndarray) -> np.ndarray:
        GT = np.zeros((len(G), self.size))
        GT[:, self.columns] = G[:, self.rows]
        GT += G[:, self.rest] @ self.T_rest
        out = np.zeros((self.size, self.size))
        out[self.columns] = GT[self.rows]
        out += self.T_rest.T @ GT[self.rest]
        return out


def _transfer_matrix(blocks, columns: int) -> np.ndarray:
    """(6 nodes, ndof) map from the reduced DOFs to every node's six DOFs (dense: a few
    hundred rows, and no scipy.sparse to import)."""
    rows, cols, vals = [], [], []
    ndof = columns
    for n, (kind, block) in enumerate(blocks):
        base = 6 * n
        if kind == "hip":
            r, c = np.nonzero(block)
            rows.extend(base + r)
            cols.extend(c)
            vals.extend(block[r, c])
            continue
        local = range(3, 6) if kind == "foot" else range(6)
        for i in local:
            rows.append(base + i)
            cols.append(ndof)
            vals.append(1.0)
            ndof += 1
    out = np.zeros((6 * len(blocks), ndof))
    out[np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)] = vals
    return out


def _lambda(elements: _Elements) -> np.ndarray:
    """(m, 12, 12) world to local: the elements' axes four times on the diagonal."""
    Lambda = np.zeros((len(elements.rotation), 12, 12))
    for b in range(4):
        Lambda[:, 3 * b : 3 * b + 3, 3 * b : 3 * b + 3] = elements.rotation
    return Lambda


def _global(elements: _Elements, local: np.ndarray, nodes: int, springs) -> np.ndarray:
    """The unreduced (6 nodes)^2 matrix of the elements' ``local`` matrices (and springs)."""
    Lambda = _lambda(elements)
    world = Lambda.transpose(0, 2, 1) @ local @ Lambda
    dofs = np.concatenate(
        [6 * elements.start[:, None] + np.arange(6), 6 * elements.end[:, None] + np.arange(6)],
        axis=1,
    )
    rows = np.broadcast_to(dofs[:, :, None], world.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], world.shape).ravel()
    vals = world.ravel()
    for n, k in springs:
        r, c = np.meshgrid(6 * n + np.arange(3), 6 * n + np.arange(3), indexing="ij")
        rows = np.concatenate([rows, r.ravel()])
        cols = np.concatenate([cols, c.ravel()])
        vals = np.concatenate([vals, k.ravel()])
    size = 6 * nodes
    flat = np.bincount(rows * size + cols, weights=vals, minlength=size * size)
    return flat.reshape(size, size)


@single_blas_thread()
def frame_buckling(
    structure: StanceStructure,
    forces_world: np.ndarray,
    load_point: np.ndarray | None = None,
    elements_per_segment: int = ELEMENTS_PER_SEGMENT,
) -> FrameBuckling:
    """The buckling load factor of the stance's leg frame and where its mode bends (module
    notes).

    Parameters
    ----------
    structure
        The stance's structure (:func:`legforce.beams.structure.build_structure`).
    forces_world
        (n, 3) terrain forces on the support feet, world [N], legs in the structure's order.
    load_point
        (3,) a point on the line of action of the load the feet carry [m] (:func:`load_point`
        of a :class:`~legforce.stance.load.StanceLoad`): the rigid platform's own second-order
        term (module notes) needs it; ``None`` leaves that term out.
    elements_per_segment
        Elements per segment.

    Raises
    ------
    MechanismError
        The frame's elastic stiffness is singular (fewer than three feet, or collinear ones).
    """
    forces_world = np.asarray(forces_world, dtype=float).reshape(len(structure.legs), 3)
    K_e, K_g, elements, segments, T = _assemble(structure, forces_world, elements_per_segment)
    if load_point is not None and not structure.joints:
        K_g[3:6, 3:6] += _platform_term(
            structure, forces_world, np.asarray(load_point, dtype=float)
        )
    scale = np.sqrt(np.abs(np.diag(K_e)))  # unit diagonal: the platform's and the legs' DOFs
    scale[scale == 0] = 1.0
    unit = np.outer(scale, scale)
    K_e = 0.5 * (K_e + K_e.T) / unit
    K_g = 0.5 * (K_g + K_g.T) / unit
    L = _elastic_factor(K_e, structure)
    if all(axial >= 0 for *_, axial in segments):  # no compression: no buckling
        largest, phi = 0.0, np.zeros((K_e.shape[0], 1))
    else:
        largest, phi = _largest_mu(L, K_g)
    factor = 1.0 / largest if largest > _rounding(K_g) else math.inf
    modes = T @ (phi / scale[:, None])
    shares = _shares(elements, modes, len(segments)) if math.isfinite(factor) else None
    return FrameBuckling(
        factor=factor,
        segments=tuple(
            SegmentMode(
                foot=leg.foot,
                segment=segment.name,
                axial_N=axial,
                share=0.0 if shares is None else float(shares[k]),
                effective_length_m=_effective_length(segment, axial, factor),
            )
            for k, (leg, segment, axial) in enumerate(segments)
        ),
        elements_per_segment=elements_per_segment,
    )


def _platform_term(
    structure: StanceStructure, forces_world: np.ndarray, load_point: np.ndarray
) -> np.ndarray:
    """The rigid platform's geometric stiffness on its rotation DOFs: the second-order work of
    the forces on it, the legs' ``f_i`` at the hips and the load ``-sum f_i`` at
    ``load_point``, under a rotation ``theta`` (each point moving by
    ``theta x (theta x r) / 2``): ``sum_k (r_k . F_k) I - sym(r_k F_k^T)`` (module notes),
    (3, 3) on the platform's rotations."""
    reference = _reference(structure)
    points = [leg.segments[0].start for leg in structure.legs] + [load_point]
    forces = [*forces_world, -forces_world.sum(axis=0)]
    block = np.zeros((3, 3))
    for point, force in zip(points, forces, strict=True):
        r = point - reference
        outer = np.outer(r, force)
        block += (r @ force) * np.eye(3) - 0.5 * (outer + outer.T)
    return block


def load_point(load) -> np.ndarray:
    """(3,) the point of the load's central axis nearest its reference [m]: the load force
    acts along that axis (a couple along the force is left out), ``reference + F x M / |F|^2``
    for a :class:`~legforce.stance.load.StanceLoad` (force ``F``, moment ``M`` about its
    reference, the centre of mass)."""
    force, moment = np.asarray(load.force, dtype=float), np.asarray(load.moment, dtype=float)
    square = float(force @ force)
    reference = np.asarray(load.reference, dtype=float)
    return reference if square == 0 else reference + np.cross(force, moment) / square


def _reference(structure: StanceStructure) -> np.ndarray:
    """The platform's reference point: the hips' centroid."""
    return np.mean([leg.segments[0].start for leg in structure.legs], axis=0)


def _rounding(K_g: np.ndarray) -> float:
    """The least ``mu`` (of the unit-diagonal problem) taken for a buckling mode: below it
    ``mu`` is the rounding of a geometric stiffness with no compression that matters."""
    return 1e-10 * max(float(abs(K_g).max()), 1e-300)


#: a pivot of the unit-diagonal elastic stiffness below this (relative) is a mechanism
_MECHANISM_PIVOT = 1e-13


def _elastic_factor(K_e: np.ndarray, structure: StanceStructure) -> np.ndarray:
    """The Cholesky factor ``L`` of the unit-diagonal ``K_e = L L^T``; :class:`MechanismError`
    where ``K_e`` is singular or nearly so (the factor's pivots)."""
    try:
        L = np.linalg.cholesky(K_e)
    except np.linalg.LinAlgError:
        L = None
    pivots = None if L is None else np.diag(L) ** 2
    if pivots is None or pivots.min() < _MECHANISM_PIVOT * pivots.max():
        raise MechanismError(
            f"support {', '.join(structure.feet)}: the leg frame is a mechanism (its elastic "
            "stiffness is singular): no buckling analysis"
        )
    return L


def _largest_mu(L: np.ndarray, K_g: np.ndarray) -> tuple[float, np.ndarray]:
    """The largest ``mu`` of ``-K_g phi = mu K_e phi`` (``K_e = L L^T``, :func:`_elastic_factor`)
    and its modes: (ndof, c) ``phi`` with ``phi^T K_e phi = I``, a basis of the modes whose
    ``mu`` is within :data:`CLUSTER_RTOL` of the largest (one column unless modes tie, as a
    symmetric frame's mirror-image sways do).

    By the Cholesky reduction LAPACK's symmetric-definite solvers make, in numpy: ``C = L^-1
    (-K_g) L^-T``, its eigenvalues (``eigvalsh``) and the cluster's vectors ``V`` by inverse
    iteration, ``phi = L^-T V``. Exact to rounding, where Lanczos (ARPACK) on the sparse
    matrices was seen to stop 1e-5 short on a pair of nearly equal sway modes. The DOFs keep
    their order, the platform's first: factored legs first, the platform's Schur complement
    cancels to about 1e-11 of its diagonal (the legs' axial penalty) and the factor loses six
    digits. About 6 ms for a tripod's 213 DOFs on one BLAS thread, where LAPACK's ``sygvx``
    (one eigenpair) through scipy.linalg takes about 2.4 ms, but importing scipy.linalg costs
    about 0.15 s of CPU, a sixth of a CLI start (measured on this project's machine,
    2026-12-25)."""
    L_inv = _lower_inverse(L)
    C = L_inv @ -K_g @ L_inv.T
    C = 0.5 * (C + C.T)
    values = np.linalg.eigvalsh(C)
    mu = float(values[-1])
    cluster = int(np.count_nonzero(values >= mu - CLUSTER_RTOL * max(abs(mu), 1e-300)))
    return mu, L_inv.T @ _inverse_iteration(C, mu, cluster)


#: below this order :func:`_lower_inverse` hands the block to LAPACK's general inverse
_DIRECT_INVERSE_ORDER = 96


def _lower_inverse(L: np.ndarray) -> np.ndarray:
    """The inverse of the lower-triangular ``L``, by halves: ``[[A, 0], [B, D]]^-1 = [[A^-1, 0],
    [-D^-1 B A^-1, D^-1]]``, recursively. The same numbers as ``np.linalg.inv`` to rounding,
    in about a third of its time on a 420-DOF hexapod frame (numpy has no triangular inverse;
    scipy's import costs more than the whole solve)."""
    n = len(L)
    if n <= _DIRECT_INVERSE_ORDER:
        return np.linalg.inv(L)
    half = n // 2
    upper, lower = _lower_inverse(L[:half, :half]), _lower_inverse(L[half:, half:])
    out = np.zeros_like(L)
    out[:half, :half] = upper
    out[half:, half:] = lower
    out[half:, :half] = -(lower @ (L[half:, :half] @ upper))
    return out


def _inverse_iteration(C: np.ndarray, mu: float, count: int, steps: int = 2) -> np.ndarray:
    """(n, count) orthonormal vectors spanning the eigenvectors of the symmetric ``C`` for its
    ``count`` largest eigenvalues, the largest ``mu`` and those tied with it (LAPACK's
    ``stein`` idea, by blocks: solves with ``C - sigma I``, ``sigma`` just above ``mu``; each
    step shrinks the rest against the cluster by the gap to the next eigenvalue over ``sigma -
    mu``, about 1e-10 of the spectrum: two steps leave rounding). A fixed start with no exact
    zero component, the same on every machine."""
    n = len(C)
    sigma = mu + 1e-10 * max(abs(mu), float(np.abs(C).max()), 1e-300)
    shifted = C - sigma * np.eye(n)
    V = np.cos(np.outer(np.arange(n) + 1.0, np.arange(count) + 1.0))
    for _ in range(steps):
        V, _ = np.linalg.qr(np.linalg.solve(shifted, V))
    return V


def _shares(elements: _Elements, modes: np.ndarray, count: int) -> np.ndarray:
    """Each segment's share of the elastic strain energy of the (ndof, c) ``modes`` (a
    ``K_e``-orthonormal basis of the mode cluster, :func:`_largest_mu`): summed over the
    cluster, the trace of its projector on each segment, whatever basis the solver gave."""
    Lambda = _lambda(elements)
    dofs = np.concatenate(
        [6 * elements.start[:, None] + np.arange(6), 6 * elements.end[:, None] + np.arange(6)],
        axis=1,
    )
    local = np.einsum("mij,mjc->mic", Lambda, modes[dofs])
    energy = np.einsum("mic,mij,mjc->m", local, elements.k_e, local)
    per_segment = np.bincount(elements.segment, weights=np.maximum(energy, 0.0), minlength=count)
    total = per_segment.sum()
    return per_segment / total if total > 0 else per_segment


def _effective_length(segment: Segment, axial_N: float, factor: float) -> float | None:
    """``pi sqrt(EI_min / (lambda |N|))`` for a compressed segment (class notes)."""
    if not (math.isfinite(factor) and axial_N < 0):
        return None
    return math.pi * math.sqrt(min(segment.EI_y, segment.EI_z) / (factor * -axial_N))
