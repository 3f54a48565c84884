"""Joint loads: the force and moment every joint transmits, split the way a bearing is chosen.

Joint ``j`` (origin ``o``, unit motion axis ``a``, world axes) holds the subtree it moves (every
body beyond it, the feet on them and an external load on one of them) in quasi-static
equilibrium. The wrench the parent side exerts on the child side through the joint, about its
origin, is therefore

    F_j = -(sum_b m_b g + sum_i f_i + F_e)
    M_j = -(sum_b (c_b - o) x m_b g + sum_i (p_i - o) x f_i + (p_e - o) x F_e + M_e)

over the subtree's bodies ``b`` (mass ``m_b`` at ``c_b``), feet ``i`` (terrain force ``f_i`` at
the sole ``p_i``) and the external load (force ``F_e`` at ``p_e``, moment ``M_e``) if it acts
on the subtree: Pinocchio's RNEA at rest gives the same ``data.f[j]`` (in the joint frame). It is
split along the axis:

* ``axial_N = a . F_j`` (signed: positive when the parent pushes the child along ``+a``);
* ``radial_N = |F_j - (a . F_j) a|``;
* ``tilting_Nm = |M_j - (a . M_j) a|``, the moment about the axes normal to ``a`` through the
  joint origin (Pinocchio's joint frame origin: a bearing pair elsewhere on the axis sees the
  moment shifted by the radial force times the offset);
* ``torque_Nm = a . M_j`` (signed).

A revolute joint's motor holds ``torque_Nm``, which is the joint torque ``S^T f_j`` that
:func:`legforce.robot.torques.joint_torques` reports (``g(q) - sum J^T f - J_e^T w_e``, computed
there
from Jacobians; equal to rounding). A prismatic joint's actuator holds ``axial_N`` instead, the
force [N] that ``joint_torques`` reports in that joint's place; its ``torque_Nm`` is the twisting
moment about the axis, carried by the guide with the radial force and the tilting moment.
A joint of more than one degree of freedom (a URDF planar or floating joint) or a helical one
has no one axis: its kind is ``other`` and its four parts are NaN (``null`` in JSON).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np
import pinocchio as pin

from legforce.core.io import finite_or_none
from legforce.core.vec import cross3
from legforce.robot.model import RobotModel

__all__ = [
    "BodyWrench",
    "JointLoad",
    "JointLoadEnvelope",
    "JointLoads",
    "foot_carriers",
    "joint_load_envelope",
    "joint_loads",
    "split_wrench",
    "transmitted_wrenches",
]

#: the four parts of a joint load, in :func:`split_wrench`'s order
PARTS = ("axial_N", "radial_N", "tilting_Nm", "torque_Nm")


class BodyWrench(NamedTuple):
    """An external wrench on the body of joint ``joint_id``: ``force_N`` through ``point_m``
    and ``moment_Nm``, world axes."""

    joint_id: int
    force_N: np.ndarray
    point_m: np.ndarray
    moment_Nm: np.ndarray


@dataclass(frozen=True)
class JointLoad:
    """What one joint transmits (module docstring).

    Attributes
    ----------
    joint
        Joint name.
    kind
        ``revolute`` (the motor holds ``torque_Nm``), ``prismatic`` (it holds ``axial_N``) or
        ``other`` (no one axis: every part NaN).
    axial_N, radial_N
        Force along the axis (signed) and normal to it (magnitude) [N].
    tilting_Nm, torque_Nm
        Moment about the axes normal to the axis through the joint origin (magnitude) and about
        the axis (signed) [N m].
    """

    joint: str
    kind: Literal["revolute", "prismatic", "other"]
    axial_N: float
    radial_N: float
    tilting_Nm: float
    torque_Nm: float

    @property
    def actuator(self) -> float:
        """What the actuator holds, as ``joint_torques`` reports it: ``torque_Nm`` [N m] of a
        revolute joint, ``axial_N`` [N] of a prismatic one."""
        return self.axial_N if self.kind == "prismatic" else self.torque_Nm

    def to_dict(self) -> dict[str, object]:
        """JSON entry: ``joint``, ``kind`` and the four parts (``null`` where not finite)."""
        return {
            "joint": self.joint,
            "kind": self.kind,
            **{part: finite_or_none(getattr(self, part)) for part in PARTS},
        }


@dataclass(frozen=True, eq=False)
class JointLoads:
    """The loads of every joint of one stance, as arrays; iterating gives each joint's
    :class:`JointLoad`, ``loads[name]`` one joint's.

    Attributes
    ----------
    joints, kinds
        (J,) joint names and kinds (:class:`JointLoad`).
    parts
        (J, 4) ``axial_N, radial_N, tilting_Nm, torque_Nm`` of each joint (:data:`PARTS`).
    """

    joints: tuple[str, ...] = ()
    kinds: tuple[str, ...] = ()
    parts: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    def __len__(self) -> int:
        return len(self.joints)

    def __iter__(self) -> Iterator[JointLoad]:
        rows = self.parts.tolist()
        for name, kind, row in zip(self.joints, self.kinds, rows, strict=True):
            yield JointLoad(name, kind, *row)  # type: ignore[arg-type]

    def __getitem__(self, joint: str) -> JointLoad:
        k = self.joints.index(joint)
        return JointLoad(joint, self.kinds[k], *self.parts[k].tolist())  # type: ignore[arg-type]

    def to_list(self) -> list[dict[str, object]]:
        """JSON: one :meth:`JointLoad.to_dict` per joint."""
        return [load.to_dict() for load in self]


def split_wrench(
    force_N: np.ndarray, moment_Nm: np.ndarray, axis: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``axial_N, radial_N, tilting_Nm, torque_Nm`` (each (...)) of wrenches ``(force_N,
    moment_Nm)`` (..., 3) about points on unit ``axis`` (..., 3), any common axes."""
    axial = np.einsum("...k,...k->...", axis, force_N)
    torque = np.einsum("...k,...k->...", axis, moment_Nm)
    radial_part = force_N - axial[..., None] * axis
    tilting_part = moment_Nm - torque[..., None] * axis
    radial = np.sqrt(np.einsum("...k,...k->...", radial_part, radial_part))
    tilting = np.sqrt(np.einsum("...k,...k->...", tilting_part, tilting_part))
    return axial, radial, tilting, torque


def transmitted_wrenches(
    robot: RobotModel,
    q: np.ndarray,
    feet: Sequence[str],
    forces_world: np.ndarray,
    points_world: np.ndarray,
    gravity: np.ndarray,
    external: BodyWrench | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``F_j``, ``M_j`` (J, 3), the joint origins (J, 3) [m] and unit axes (J, 3; NaN for a
    joint of kind ``other``) of every actuated joint (``robot.joint_names`` order), world axes
    (module docstring).

    Parameters
    ----------
    feet, forces_world, points_world
        The loaded feet, the terrain's force on each (n, 3) [N] and where it acts (n, 3) [m].
    gravity
        (3,) gravity vector [m/s^2].
    external
        An external load on one body, if any.
    """
    return _wrenches(robot, q, feet, forces_world, points_world, gravity, external)[:4]


def foot_carriers(robot: RobotModel, feet: Sequence[str]) -> np.ndarray:
    """(J, n) ``carried[j, i]``: joint ``j`` (``robot.joint_names`` order) carries foot ``i``'s
    force (the foot's body moves with it; the tree alone decides it, not the configuration):
    the wrench of :func:`transmitted_wrenches` is linear in the foot forces through this mask
    and the arms from the joint origins."""
    parents = [robot.foot_joint_ids[name] for name in feet]
    return robot.subtrees[2:][:, parents]


def _wrenches(
    robot: RobotModel,
    q: np.ndarray,
    feet: Sequence[str],
    forces_world: np.ndarray,
    points_world: np.ndarray,
    gravity: np.ndarray,
    external: BodyWrench | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """:func:`transmitted_wrenches` and the joints' kinds."""
    with robot.scratch_data() as data:
        pin.forwardKinematics(robot.model, data, q)
        placements = np.array(data.oMi.tolist()[1:])  # (B, 4, 4) bodies 1.., base first
    rotations, positions = placements[:, :3, :3], placements[:, :3, 3]
    base = positions[0]  # moments about the base origin first: arms of the robot's size
    origins = positions[1:]
    kinds, local_axes = robot.joint_axes  # the joints' own frames, computed once
    axes = (rotations[1:] @ local_axes[:, :, None])[:, :, 0]
    masses, levers = robot.body_inertias
    centres = positions + (rotations @ levers[1:, :, None])[:, :, 0]
    # every point force on the robot, the bodies' weights then the feet's forces, and which
    # joints carry each (joint row, force column)
    points = [centres, np.asarray(points_world, dtype=float).reshape(-1, 3)]
    feet_forces = np.asarray(forces_world, dtype=float).reshape(-1, 3)
    forces = [masses[1:, None] * np.asarray(gravity, dtype=float), feet_forces]
    carried = [robot.subtrees[2:, 1:], foot_carriers(robot, feet)]
    if external is not None:
        points.append(np.asarray(external.point_m, dtype=float).reshape(1, 3))
        forces.append(np.asarray(external.force_N, dtype=float).reshape(1, 3))
        carried.append(robot.subtrees[2:, external.joint_id, None])
    point, load = np.concatenate(points), np.concatenate(forces)
    mask = np.concatenate(carried, axis=1).astype(float)  # (J, bodies + feet (+ 1))
    force = mask @ load
    moment = mask @ cross3((point - base).T, load.T).T
    if external is not None:
        moment += mask[:, -1:] * np.asarray(external.moment_Nm, dtype=float)
    moment -= cross3((origins - base).T, force.T).T  # about each joint's origin
    return -force, -moment, origins, axes, kinds


def joint_loads(
    robot: RobotModel,
    q: np.ndarray,
    feet: Sequence[str],
    forces_world: np.ndarray,
    points_world: np.ndarray,
    gravity: np.ndarray,
    external: BodyWrench | None = None,
) -> JointLoads:
    """Every actuated joint's load (``robot.joint_names`` order), from
    :func:`transmitted_wrenches` (same parameters) split by :func:`split_wrench`."""
    force, moment, _, axes, kinds = _wrenches(
        robot, q, feet, forces_world, points_world, gravity, external
    )
    parts = np.array(split_wrench(force, moment, axes)).T.copy()  # (J, 4)
    return JointLoads(robot.joint_names, kinds, parts)


@dataclass(frozen=True)
class JointLoadEnvelope:
    """The largest load of one joint over many instants (a gait).

    Attributes
    ----------
    joint, kind
        As :class:`JointLoad`.
    peaks
        Part name (``axial_N``, ``radial_N``, ``tilting_Nm``, ``torque_Nm``) -> ``(largest
        |value|, the value there (signed), its time [s], its instant index)``; the first
        instant of equals.
    """

    joint: str
    kind: str
    peaks: dict[str, tuple[float, float, float, int]]

    def to_dict(self) -> dict[str, object]:
        """JSON entry: ``joint``, ``kind`` and per part ``{max_abs, value, time, instant}``."""
        return {
            "joint": self.joint,
            "kind": self.kind,
            **{
                part: {
                    "max_abs": finite_or_none(peak),
                    "value": finite_or_none(value),
                    "time": finite_or_none(time),
                    "instant": instant,
                }
                for part, (peak, value, time, instant) in self.peaks.items()
            },
        }


def joint_load_envelope(
    times_s: Sequence[float], loads: Sequence[JointLoads]
) -> list[JointLoadEnvelope]:
    """Per joint, the largest ``|axial|``, radial, tilting and ``|torque|`` over the instants
    ``times_s`` with their loads (an instant without, e.g. a failed one, is skipped; so is a NaN
    part), and where each occurs; empty when no instant has loads.

    Raises
    ------
    ValueError
        The instants with loads do not list the same joints in the same order.
    """
    rated = [k for k, row in enumerate(loads) if len(row)]
    if not rated:
        return []
    first = loads[rated[0]]
    for k in rated:
        if loads[k].joints != first.joints:
            raise ValueError(f"instant {k} lists other joints than instant {rated[0]}")
    values = np.stack([loads[k].parts for k in rated])  # (K, J, 4)
    size = np.where(np.isnan(values), -np.inf, np.abs(values))
    best = np.argmax(size, axis=0)  # (J, 4): the first of equals
    peak = np.take_along_axis(values, best[None], axis=0)[0].tolist()
    out = []
    for col, (joint, kind) in enumerate(zip(first.joints, first.kinds, strict=True)):
        peaks = {}
        for p, part in enumerate(PARTS):
            row, value = rated[int(best[col, p])], peak[col][p]
            peaks[part] = (abs(value), value, float(times_s[row]), row)
        out.append(JointLoadEnvelope(joint, kind, peaks))
    return out
