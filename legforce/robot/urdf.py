"""Export a Pinocchio model to URDF so that any URDF tool re-imports the same kinematics.

Each joint becomes a URDF joint whose ``origin`` is Pinocchio's joint placement and whose child
link carries the joint's body (mass, centre of mass and inertia in the joint frame). Every other
frame (platform, segment and foot frames) becomes a massless link on a fixed joint, so its name
survives the round trip. Numbers are written with 17 significant digits.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from legforce.core.errors import InputError
from legforce.robot.joints import is_angle_pair, joint_motion
from legforce.robot.model import RobotModel

__all__ = ["export_urdf"]


def _num(values: np.ndarray | list[float]) -> str:
    return " ".join(f"{float(v):.17g}" for v in values)


def _origin(placement: pin.SE3) -> str:
    rpy = pin.rpy.matrixToRpy(placement.rotation)
    return f'<origin xyz="{_num(placement.translation)}" rpy="{_num(rpy)}"/>'


def _inertial(inertia: pin.Inertia) -> list[str]:
    if inertia.mass <= 0.0:
        return []
    i = inertia.inertia
    return [
        "    <inertial>",
        f'      <origin xyz="{_num(inertia.lever)}" rpy="0 0 0"/>',
        f'      <mass value="{inertia.mass:.17g}"/>',
        f'      <inertia ixx="{i[0, 0]:.17g}" ixy="{i[0, 1]:.17g}" ixz="{i[0, 2]:.17g}" '
        f'iyy="{i[1, 1]:.17g}" iyz="{i[1, 2]:.17g}" izz="{i[2, 2]:.17g}"/>',
        "    </inertial>",
    ]


def _link_name(model: pin.Model, joint_id: int) -> str:
    return "base_link" if joint_id == 1 else f"{model.names[joint_id]}_link"


def export_urdf(robot: RobotModel) -> str:
    """URDF text of ``robot``'s model (the free-flyer root becomes the base link).

    Raises
    ------
    InputError
        The model has a joint other than the free-flyer root and 1-DOF revolute, continuous or
        prismatic joints.
    """
    model = robot.model
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(robot.name)}>"]
    for jid in range(1, model.njoints):
        lines.append(f"  <link name={quoteattr(_link_name(model, jid))}>")
        lines += _inertial(model.inertias[jid])
        lines.append("  </link>")
    for jid in range(2, model.njoints):
        try:
            kind, axis = joint_motion(model, jid)
        except ValueError as exc:
            raise InputError(f"export-urdf: {exc}; 1-DOF joints are supported") from None
        urdf_type = "continuous" if is_angle_pair(model, jid) else kind
        lo, hi = (
            model.lowerPositionLimit[model.joints[jid].idx_q],
            model.upperPositionLimit[model.joints[jid].idx_q],
        )
        effort = model.effortLimit[model.joints[jid].idx_v]
        velocity = model.velocityLimit[model.joints[jid].idx_v]
        lines += [
            f"  <joint name={quoteattr(model.names[jid])} type={quoteattr(urdf_type)}>",
            f"    <parent link={quoteattr(_link_name(model, model.parents[jid]))}/>",
            f"    <child link={quoteattr(_link_name(model, jid))}/>",
            f"    {_origin(model.jointPlacements[jid])}",
            f'    <axis xyz="{_num(axis)}"/>',
            f'    <limit lower="{lo:.17g}" upper="{hi:.17g}" effort="{effort:.17g}" '
            f'velocity="{velocity:.17g}"/>',
            "  </joint>",
        ]
    link_names = {_link_name(model, j) for j in range(1, model.njoints)}
    for frame in model.frames:
        if (
            frame.type not in (pin.FrameType.OP_FRAME, pin.FrameType.BODY)
            or frame.name in link_names
        ):
            continue
        if frame.parentJoint < 1:
            continue
        lines += [
            f"  <link name={quoteattr(frame.name)}/>",
            f'  <joint name={quoteattr(frame.name + "_fixed")} type="fixed">',
            f"    <parent link={quoteattr(_link_name(model, frame.parentJoint))}/>",
            f"    <child link={quoteattr(frame.name)}/>",
            f"    {_origin(frame.placement)}",
            "  </joint>",
        ]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
