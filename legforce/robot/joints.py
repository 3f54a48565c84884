"""What a Pinocchio joint of a leg does: its motion axis, and its angle in a configuration.

Pinocchio reads a URDF revolute joint about ``+x``, ``+y`` or ``+z`` as ``JointModelRX/RY/RZ``
and about any other axis (``0 0 -1``, an oblique or non-unit axis, normalised) as
``JointModelRevoluteUnaligned``; a continuous joint as ``JointModelRUBX/Y/Z`` or
``JointModelRevoluteUnboundedUnaligned``, whose configuration is the pair ``(cos q, sin q)``
(nq 2, nv 1); a prismatic joint as ``JointModelPX/PY/PZ`` or ``JointModelPrismaticUnaligned``.
The axis is read from the joint's motion subspace ``S`` (6 x 1: linear, angular), whatever
the joint type, so every 1-DOF kind is handled alike.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pinocchio as pin

__all__ = ["is_angle_pair", "joint_motion", "read_joint", "subspace_motion", "write_joint"]


def joint_motion(
    model: pin.Model, joint_id: int
) -> tuple[Literal["revolute", "prismatic"], np.ndarray]:
    """Kind and unit axis (joint frame) of the 1-DOF joint ``joint_id``.

    Raises
    ------
    ValueError
        The joint has not exactly one degree of freedom, or is a helical (screw) joint.
    """
    joint = model.joints[joint_id]
    if joint.nv != 1:
        raise ValueError(f"joint {model.names[joint_id]} has {joint.nv} degrees of freedom")
    data = joint.createData()
    joint.calc(data, pin.neutral(model))
    return subspace_motion(model.names[joint_id], data.S)


def subspace_motion(
    name: str, subspace: np.ndarray
) -> tuple[Literal["revolute", "prismatic"], np.ndarray]:
    """Kind and unit axis (joint frame) of a joint named ``name`` from its motion subspace ``S``
    (6 x nv: linear, angular; e.g. ``data.joints[j].S`` after forward kinematics).

    Raises
    ------
    ValueError
        Not exactly one degree of freedom, or a helical (screw) motion.
    """
    s = np.asarray(subspace, dtype=float).reshape(6, -1)
    if s.shape[1] != 1:
        raise ValueError(f"joint {name} has {s.shape[1]} degrees of freedom")
    linear, angular = s[:3, 0], s[3:, 0]  # of a unit joint rate
    turn, slide = math.hypot(*angular), math.hypot(*linear)
    if turn > 1e-12 and slide > 1e-12:
        raise ValueError(f"joint {name} is helical (rotates and translates)")
    if turn > 1e-12:
        return "revolute", angular / turn
    return "prismatic", linear / slide


def is_angle_pair(model: pin.Model, joint_id: int) -> bool:
    """The joint's configuration is ``(cos q, sin q)`` (a URDF continuous joint)."""
    joint = model.joints[joint_id]
    return joint.nq == 2 and joint.nv == 1


def write_joint(model: pin.Model, q: np.ndarray, joint_id: int, value: float) -> None:
    """Set joint ``joint_id`` of configuration ``q`` (in place) to ``value`` [rad or m]:
    ``(cos, sin)`` for a continuous joint, else the one coordinate."""
    i = int(model.joints[joint_id].idx_q)
    if is_angle_pair(model, joint_id):
        q[i], q[i + 1] = np.cos(value), np.sin(value)
    else:
        q[i] = value


def read_joint(model: pin.Model, q: np.ndarray, joint_id: int) -> float:
    """Joint ``joint_id``'s value in ``q`` [rad or m]: ``atan2(sin, cos)`` in (-pi, pi] for a
    continuous joint, else the one coordinate."""
    i = int(model.joints[joint_id].idx_q)
    if is_angle_pair(model, joint_id):
        return float(np.arctan2(q[i + 1], q[i]))
    return float(q[i])
