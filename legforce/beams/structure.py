"""Leg structural model: each support leg a chain of Euler-Bernoulli beams (seed 001, section 4).

Each support leg is a chain of straight beam segments between consecutive joint origins
(hip, knee, ankle) and the foot, with the section stiffnesses of the description. The platform
is rigid (inter-module joints locked), unless the description gives inter-module joints a
rotational ``stiffness``: it is then a chain of rigid modules joined by those rotational springs
(:mod:`legforce.robot.platform`), each leg clamped to its module. The foot is pinned on the terrain
(3
reactions, no moment), optionally through terrain springs.

Local segment axes (architecture.md): x from the proximal to the distal end, y the axis of the
segment's proximal joint made perpendicular to x, z = x cross y. ``EI_y`` resists the moment
component along y, ``EI_z`` along z, ``GI_x`` the torsion along x, ``EA`` (optional, else
axially rigid) the axial force.

The foot compliance of a leg is the matrix ``C`` with ``delta = f_a^T C f_b`` the Maxwell-Mohr
integral of the moment (and axial) diagrams of two foot forces ``f_a``, ``f_b`` (seed 001,
eq. 9's delta_ij, seed-math 2.4). A foot force ``f`` at ``p`` gives the moment
``M(s) = (p - s) x f`` at a section point ``s``: linear along each straight segment, so the
integrals have a closed form (:func:`foot_compliance`, equal to Simpson's rule on them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from legforce.core.errors import InputError
from legforce.core.limits import TERRAIN_STIFFNESS_MAX_N_M, TERRAIN_STIFFNESS_MIN_N_M
from legforce.core.vec import cross3, skew
from legforce.robot.joints import joint_motion
from legforce.robot.model import ZERO_SEGMENT_M
from legforce.robot.platform import (
    CompliantJoint,
    compliant_joints,
    foot_joint_columns,
    foot_modules,
)
from legforce.sections.materials import Material
from legforce.sections.shapes import Section
from legforce.stance.placement import Placement

__all__ = [
    "LegStructure",
    "Segment",
    "StanceStructure",
    "TerrainCompliance",
    "build_structure",
    "foot_compliance",
    "leg_flexibilities",
    "legs_compliance",
    "segment_name",
    "segments_compliance",
    "skew",
    "springs_world",
    "terrain_compliances",
    "terrain_diagonals",
]


@dataclass(frozen=True)
class Segment:
    """A straight leg segment (Euler-Bernoulli beam), world coordinates.

    Attributes
    ----------
    name
        ``upper``, ``middle``, ``lower`` (or ``segment<k>`` for URDF legs).
    start, end
        (3,) proximal and distal end [m].
    y_axis
        (3,) unit local y (proximal joint axis made perpendicular to x).
    EI_y, EI_z, GI_x
        Bending and torsional stiffnesses [N m^2].
    EA
        Axial stiffness [N], ``None`` for axially rigid.
    section, material
        The section by shape and its material (:mod:`legforce.beams`), when the description
        gives them (stresses need both), else ``None``.
    """

    name: str
    start: np.ndarray
    end: np.ndarray
    y_axis: np.ndarray
    EI_y: float
    EI_z: float
    GI_x: float
    EA: float | None
    section: Section | None = None
    material: Material | None = None

    @cached_property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @cached_property
    def axes(self) -> np.ndarray:
        """(3, 3) rows: local x, y, z in world coordinates."""
        x = (self.end - self.start) / self.length
        return np.array([x, self.y_axis, cross3(x, self.y_axis)])

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "start": self.start.tolist(),
            "end": self.end.tolist(),
            "EI_y": self.EI_y,
            "EI_z": self.EI_z,
            "GI_x": self.GI_x,
            "EA": self.EA,
            "y_axis": self.y_axis.tolist(),
            **({"section": self.section.to_dict()} if self.section is not None else {}),
            **({"material": self.material.to_dict()} if self.material is not None else {}),
        }


@dataclass(frozen=True)
class TerrainCompliance:
    """Terrain springs at a contact: normal ``k_n`` and tangential ``k_t`` stiffness [N/m]."""

    k_n: float
    k_t: float

    def __post_init__(self) -> None:
        low, high = TERRAIN_STIFFNESS_MIN_N_M, TERRAIN_STIFFNESS_MAX_N_M
        if not all(low <= k <= high for k in (self.k_n, self.k_t)):  # NaN fails too
            raise InputError(
                f"terrain stiffness must be in [{low:g}, {high:g}] N/m (legforce.core.limits), got "
                f"k_n = {self.k_n:g}, k_t = {self.k_t:g}"
            )


@dataclass(frozen=True)
class LegStructure:
    """A support leg: segments hip to foot, the foot point and its contact frame.

    Attributes
    ----------
    foot
        Foot name.
    segments
        Segments from the hip to the foot.
    foot_point
        (3,) foot point, world [m] (the distal end of the last segment).
    contact_rotation
        (3, 3) contact frame to world, columns ``t1, t2, n``.
    terrain
        Optional terrain springs at the contact.
    module
        The module the hip is clamped to, where inter-module joints are compliant (else
        ``None``: one rigid platform).
    """

    foot: str
    segments: tuple[Segment, ...]
    foot_point: np.ndarray
    contact_rotation: np.ndarray
    terrain: TerrainCompliance | None = None
    module: str | None = None

    def compliance(self) -> np.ndarray:
        """(3, 3) foot compliance [m/N] relative to the rigid platform (Mohr integrals,
        :func:`foot_compliance`), terrain springs included."""
        return legs_compliance((self,))[0]

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "foot": self.foot,
            "foot_point": self.foot_point.tolist(),
            "segments": [s.to_dict() for s in self.segments],
        }
        if self.terrain is not None:
            out["terrain"] = {"k_n": self.terrain.k_n, "k_t": self.terrain.k_t}
        if self.module is not None:
            out["module"] = self.module
        return out


@dataclass(frozen=True)
class StanceStructure:
    """The hyperstatic structure of a stance: a platform on its support legs.

    Attributes
    ----------
    legs
        The support legs.
    joints
        The compliant inter-module joints (empty: one rigid platform, the seed's model).
    modules
        Module names front to rear where ``joints`` is not empty (else empty).
    foot_joint_columns
        (n, 3, nc) foot-point motion per unit rotation of each compliant joint [m/rad]
        (Pinocchio frame Jacobians), for the displacement method.
    """

    legs: tuple[LegStructure, ...]
    extras: dict[str, object] = field(default_factory=dict)
    joints: tuple[CompliantJoint, ...] = ()
    modules: tuple[str, ...] = ()
    foot_joint_columns: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 0)))

    @property
    def feet(self) -> tuple[str, ...]:
        return tuple(leg.foot for leg in self.legs)

    def foot_points(self) -> np.ndarray:
        """(n, 3) foot points [m]."""
        return np.array([leg.foot_point for leg in self.legs])

    def compliance_blocks(self) -> np.ndarray:
        """(n, 3, 3) foot compliance matrices [m/N] (:func:`legs_compliance`)."""
        return legs_compliance(self.legs)

    def to_dict(self) -> dict[str, object]:
        legs = [leg.to_dict() for leg in self.legs]
        if not self.joints:
            return {"platform": "rigid", "feet": "pinned", "legs": legs}
        return {
            "platform": "rigid modules joined by rotational springs",
            "feet": "pinned",
            "modules": [
                {"name": m, "parent": self.modules[k - 1] if k else None}
                for k, m in enumerate(self.modules)
            ],
            "springs": [j.to_dict() for j in self.joints],
            "legs": legs,
        }


def foot_compliance(
    start: np.ndarray,
    end: np.ndarray,
    y_axis: np.ndarray,
    foot_point: np.ndarray,
    flexibility: np.ndarray,
    axial: np.ndarray,
) -> np.ndarray:
    """Foot compliances in world axes [m/N] of legs of segments: the Mohr integrals in closed
    form (seed-math 2.4), the one kernel of every foot compliance (one leg, one stance, a batch
    of stances).

    A foot force ``f`` at ``p`` gives the local moment ``m_k(xi) = a_k . ((p - s(xi)) x f)
    = (a_k x (p - s(xi))) . f`` at ``s(xi) = start + xi x``, so with ``r = p - start``:
    torsion ``u_x = x x r`` is constant, bending about y ``y x r + xi z`` and about z
    ``z x r - xi y`` are linear in ``xi``. The integral ``int u u^T d xi / S_k`` over the
    segment is ``[u0 v] Q [u0 v]^T`` with ``Q = [[L, L^2/2], [L^2/2, L^3/3]] / S_k``
    (``u = u0 + xi v``): exactly what Simpson's rule gives for these linear diagrams. Factoring
    ``Q`` (Cholesky) writes each leg's compliance as ``E^T E`` with six vectors per segment
    (torsion, two per bending axis, axial ``sqrt(L / EA) x``).

    Parameters
    ----------
    start, end, y_axis
        (3, s, ...) component-major: each segment's ends [m] and unit local y axis, the
        segments of a leg along the second axis, any legs and stances after it.
    foot_point
        (3, 1, ...) the legs' foot points [m].
    flexibility
        (s, ..., 3) ``1/GI_x, 1/EI_y, 1/EI_z`` [1/(N m^2)] (0: a padding segment).
    axial
        (s, ...) ``1/EA`` [1/N] (0 for axially rigid).

    Returns
    -------
    (..., 3, 3) each leg's foot compliance (the segments summed).
    """
    axis_vector = end - start
    L = np.sqrt((axis_vector * axis_vector).sum(axis=0))  # (s, ...)
    x = axis_vector / L
    z = cross3(x, y_axis)
    arm = foot_point - start
    sqrt_L = np.sqrt(L)
    # Cholesky of [[L, L^2/2], [L^2/2, L^3/3]]: [[sqrt L, 0], [sqrt(L) L/2, L sqrt(L/12)]]
    tail = L * np.sqrt(L / 12.0)
    half_L = 0.5 * L
    root = np.sqrt(flexibility)
    scale = root[..., 0], root[..., 1], root[..., 2]  # torsion, bending about y, about z
    # the three local axes' u0 = a x r at once: (3 components, 3 axes, s, ...)
    u0 = cross3(np.array([x, y_axis, z]).swapaxes(0, 1), arm[:, None])
    vectors = [
        scale[0] * sqrt_L * u0[:, 0],
        scale[1] * sqrt_L * (u0[:, 1] + half_L * z),
        scale[1] * tail * z,
        scale[2] * sqrt_L * (u0[:, 2] - half_L * y_axis),
        -scale[2] * tail * y_axis,
        np.sqrt(axial * L) * x,
    ]
    stacked = np.concatenate(vectors, axis=1)  # (3, 6 s, ...)
    return np.einsum("ik...,jk...->...ij", stacked, stacked)  # E^T E, symmetric to the bit


def springs_world(rotations: np.ndarray, diagonal: np.ndarray) -> np.ndarray:
    """(..., 3, 3) ``R diag(d) R^T``: springs (compliances or stiffnesses) ``d`` (..., 3) along
    the contact axes ``t1, t2, n`` of the frames ``R`` (..., 3, 3; columns the axes), in world
    axes."""
    R = np.asarray(rotations, dtype=float)
    return (R * np.asarray(diagonal, dtype=float)[..., None, :]) @ np.swapaxes(R, -1, -2)


def terrain_diagonals(legs: tuple[LegStructure, ...]) -> np.ndarray:
    """(n, 3) the legs' terrain compliances ``1/k_t, 1/k_t, 1/k_n`` [m/N] (0: rigid ground)."""
    return np.array([
        (0.0, 0.0, 0.0) if leg.terrain is None
        else (1 / leg.terrain.k_t, 1 / leg.terrain.k_t, 1 / leg.terrain.k_n)
        for leg in legs
    ])  # fmt: skip


def leg_flexibilities(legs: tuple[LegStructure, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(n, s, 3)`` ``1/GI_x, 1/EI_y, 1/EI_z`` [1/(N m^2)] and ``(n, s)`` ``1/EA`` [1/N] (0 for
    axially rigid) of the legs' segments, a leg of fewer segments padded with zeros."""
    count = max(len(leg.segments) for leg in legs)
    flexibility, axial = [], []
    for leg in legs:
        for seg in leg.segments:
            flexibility.append((1 / seg.GI_x, 1 / seg.EI_y, 1 / seg.EI_z))
            axial.append(0.0 if seg.EA is None else 1 / seg.EA)
        pad = count - len(leg.segments)
        flexibility += [(0.0, 0.0, 0.0)] * pad
        axial += [0.0] * pad
    n = len(legs)
    return np.array(flexibility).reshape(n, count, 3), np.array(axial).reshape(n, count)


def _leg_arrays(legs: tuple[LegStructure, ...]) -> tuple[np.ndarray, ...]:
    """:func:`foot_compliance`'s arguments for ``legs`` (component-major, (3, s, n)); a leg of
    fewer segments is padded with unit segments at its foot of no flexibility (they add
    exactly 0)."""
    flexibility, axial = leg_flexibilities(legs)
    count = flexibility.shape[1]
    starts, ends, y_axes = [], [], []
    for leg in legs:
        for seg in leg.segments:
            starts.append(seg.start)
            ends.append(seg.end)
            y_axes.append(seg.y_axis)
        for _ in range(count - len(leg.segments)):
            starts.append(leg.foot_point)
            ends.append(leg.foot_point + np.array([1.0, 0.0, 0.0]))
            y_axes.append((0.0, 1.0, 0.0))
    n = len(legs)
    start, end, y_axis = (
        np.array(v).reshape(n, count, 3).transpose(2, 1, 0) for v in (starts, ends, y_axes)
    )
    feet = np.array([leg.foot_point for leg in legs]).T[:, None]  # (3, 1, n)
    return start, end, y_axis, feet, np.swapaxes(flexibility, 0, 1), axial.T


def segments_compliance(legs: tuple[LegStructure, ...]) -> np.ndarray:
    """(n, 3, 3) the legs' own foot compliances [m/N] relative to the rigid platform (the Mohr
    integrals of their segments, :func:`foot_compliance`), without the terrain springs."""
    return foot_compliance(*_leg_arrays(legs))


def terrain_compliances(legs: tuple[LegStructure, ...]) -> np.ndarray:
    """(n, 3, 3) the terrain springs' compliances under the legs' feet [m/N], world axes (0 on
    rigid ground)."""
    frames = np.array([leg.contact_rotation for leg in legs])
    return springs_world(frames, terrain_diagonals(legs))


def legs_compliance(legs: tuple[LegStructure, ...]) -> np.ndarray:
    """(n, 3, 3) the legs' foot compliances [m/N] relative to the rigid platform, terrain
    springs included (:func:`segments_compliance` + :func:`terrain_compliances`)."""
    compliance = segments_compliance(legs)
    if any(leg.terrain is not None for leg in legs):  # rigid ground adds nothing
        compliance = compliance + terrain_compliances(legs)
    return compliance


def y_axes(joint_axis: np.ndarray, x_axis: np.ndarray, distal_axis: np.ndarray) -> np.ndarray:
    """(..., 3) unit local y axes of segments along unit ``x_axis`` (..., 3): the first
    candidate (the proximal ``joint_axis``, the ``distal_axis``, world z, world x) not parallel
    to the segment (more than 1e-6 of it left), made perpendicular to it."""
    candidates = (
        joint_axis,
        distal_axis,
        np.broadcast_to([0.0, 0.0, 1.0], x_axis.shape),
        np.broadcast_to([1.0, 0.0, 0.0], x_axis.shape),
    )
    y, done = None, None
    for c in candidates:
        v = c - (c * x_axis).sum(axis=-1, keepdims=True) * x_axis
        size = np.sqrt((v * v).sum(axis=-1))
        take = size > 1e-6
        if y is None:
            if take.all():  # the usual case: every joint axis is across its segment
                return v / size[..., None]
            y, done = np.zeros_like(x_axis), np.zeros(x_axis.shape[:-1], dtype=bool)
        take &= ~done
        y[take] = v[take] / size[take, None]
        done |= take
        if done.all():
            break
    return y


def segment_name(robot, k: int) -> str:
    """The name of segment ``k`` (from the hip) of a leg of ``robot``: ``upper``, ``middle``,
    ``lower`` on a modular robot's three segments, else ``segment<k>``."""
    modular = getattr(robot.spec, "kind", "") == "modular"
    return ("upper", "middle", "lower")[k] if modular and k < 3 else f"segment{k}"


def build_structure(
    placement: Placement,
    terrain: dict[str, TerrainCompliance] | TerrainCompliance | None = None,
) -> StanceStructure:
    """The beam model of ``placement``'s support legs.

    Parameters
    ----------
    placement
        A placed stance.
    terrain
        Terrain springs, one for all contacts or per foot name (default: rigid terrain).

    Raises
    ------
    InputError
        A support leg has no beam sections in its description, or no segment of nonzero length
        (a zero-length segment, two joint origins at one point, carries no beam: it is merged
        with its neighbours).
    """
    robot = placement.robot
    contacts = placement.support_contacts
    feet = [robot.foot(contact.name) for contact in contacts]
    for foot in feet:
        if len(foot.sections) != len(foot.leg_joints):
            raise InputError(
                f"robot {robot.name}: leg {foot.name} has no beam sections "
                f"(give legs[...].segments in the description)"
            )
    # every support leg's joints in one list (S joints): segment k of a leg runs from its joint
    # k to joint k + 1 (the foot after the last), its distal axis that of joint k + 1 (its
    # own: the last); the foot points follow the joints in ``points``
    joint_ids: list[int] = []
    end_rows: list[int] = []
    distal_rows: list[int] = []
    count = sum(len(foot.leg_joints) for foot in feet)
    for i, foot in enumerate(feet):
        first = len(joint_ids)
        joint_ids += robot.leg_joint_ids[foot.name]
        last = len(joint_ids) - 1
        end_rows += [*range(first + 1, last + 1), count + i]
        distal_rows += [*range(first + 1, last + 1), last]
    for joint_id in joint_ids:
        if joint_id not in robot.joint_motions:
            _joint_motion_axis(robot, joint_id)  # raises: not a 1-DOF joint
    with robot.scratch_data() as data:
        pin.forwardKinematics(robot.model, data, placement.q)
        oMi = data.oMi
        placements = np.array([oMi[j].homogeneous for j in joint_ids])  # (S, 4, 4)
    local = robot.joint_axes[1][np.array(joint_ids) - 2]  # actuated joints from id 2
    axes = (placements[:, :3, :3] @ local[:, :, None])[:, :, 0]  # world, (S, 3)
    foot_points = np.array([contact.position for contact in contacts])  # (n, 3)
    rotations = [contact.contact.rotation for contact in contacts]
    starts = placements[:, :3, 3]
    ends = np.concatenate([starts, foot_points])[end_rows]
    vectors = ends - starts
    lengths = np.sqrt(np.einsum("si,si->s", vectors, vectors))
    real = lengths >= ZERO_SEGMENT_M  # a zero-length segment carries no beam
    kept = real.all()
    if not kept:
        starts, ends, vectors, lengths = starts[real], ends[real], vectors[real], lengths[real]
    y_axis = y_axes(axes[real], vectors / lengths[:, None], axes[distal_rows][real])
    starts, ends, y_axis, real_list = list(starts), list(ends), list(y_axis), real.tolist()
    modules = foot_modules(robot)
    names = [segment_name(robot, k) for k in range(max(len(foot.beams) for foot in feet))]
    legs, row, first = [], 0, 0
    for i, foot in enumerate(feet):
        segments = []
        for k, beam in enumerate(foot.beams):
            if not real_list[first + k]:
                continue
            segments.append(
                # SegmentBeam's fields are Segment's after the geometry, in its order
                Segment(names[k], starts[row], ends[row], y_axis[row], *beam)
            )
            row += 1
        first += len(foot.beams)
        if not segments:
            raise InputError(
                f"robot {robot.name}: leg {foot.name} has no segment of nonzero length (its "
                "joints and foot are at one point)"
            )
        springs = terrain.get(foot.name) if isinstance(terrain, dict) else terrain
        legs.append(
            LegStructure(
                foot=foot.name,
                segments=tuple(segments),
                foot_point=foot_points[i],
                contact_rotation=rotations[i],
                terrain=springs,
                module=modules.get(foot.name),
            )
        )
    joints = compliant_joints(robot, placement.q)
    if not joints:
        return StanceStructure(tuple(legs))
    feet = tuple(leg.foot for leg in legs)
    return StanceStructure(
        tuple(legs),
        joints=joints,
        modules=tuple(m.name for m in robot.spec.modules),  # type: ignore[union-attr]
        foot_joint_columns=foot_joint_columns(robot, placement.q, feet, joints),
    )


def _joint_motion_axis(robot, joint_id: int) -> np.ndarray:
    """Unit motion axis, in the joint's frame, of a 1-DOF leg joint: the rotation axis of a
    revolute or continuous joint about any axis (its sign kept), the sliding direction of a
    prismatic one (:attr:`~legforce.robot.model.RobotModel.joint_motions`)."""
    motion = robot.joint_motions.get(joint_id)
    if motion is None:  # not one axis: say why, in the joint's words
        try:
            joint_motion(robot.model, joint_id)
        except ValueError as exc:
            raise InputError(
                f"leg joint {robot.model.names[joint_id]}: {exc}; 1-DOF joints are modelled"
            ) from None
    return motion[1]
