"""Joint torques of a stance: ``tau = g(q) - sum_i J_i^T f_i - J_e^T w_e`` (quasi-static).

``f_i`` are the terrain's forces on the feet and ``w_e`` an external wrench (payload, wind) on
the body that carries it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from legforce.robot.model import RobotModel

__all__ = ["external_generalized_force", "generalized_gravity", "joint_torques", "point_jacobian"]


def generalized_gravity(robot: RobotModel, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """(nv,) generalized gravity ``g(q) = -m J_com(q)^T g`` for any gravity vector [m/s^2].

    Equals Pinocchio's ``computeGeneralizedGravity`` when ``gravity`` is the model's; computed
    from the centre-of-mass Jacobian so the model is never modified.
    """
    data = robot.model.createData()
    jac_com = pin.jacobianCenterOfMass(robot.model, data, q)
    return -robot.mass * jac_com.T @ np.asarray(gravity, dtype=float)


def external_generalized_force(
    robot: RobotModel,
    q: np.ndarray,
    joint_id: int,
    force_world: np.ndarray,
    point_world: np.ndarray,
    moment_world: np.ndarray,
) -> np.ndarray:
    """(nv,) ``J_e^T w_e``: the generalized force of a wrench (force [N] through ``point``
    [m], moment [N m], world axes) on the body of ``joint_id``, with that body's world-aligned
    Jacobian moved to the point, ``J_p = J_v + J_w x (p - o)``."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    jac = pin.getJointJacobian(model, data, joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    arm = np.asarray(point_world, dtype=float) - data.oMi[joint_id].translation
    linear = jac[:3] + np.cross(jac[3:].T, arm).T
    return linear.T @ np.asarray(force_world, dtype=float) + jac[3:].T @ np.asarray(
        moment_world, dtype=float
    )


def joint_torques(
    robot: RobotModel,
    q: np.ndarray,
    feet: tuple[str, ...],
    forces_world: np.ndarray,
    gravity: np.ndarray,
    external: np.ndarray | None = None,
    points_world: np.ndarray | None = None,
) -> np.ndarray:
    """(nv,) generalized forces ``g(q) - sum_i J_i^T f_i - J_e^T w_e`` [N m] (first 6: base
    wrench residual, zero when the forces balance the loads).

    Parameters
    ----------
    feet
        Names of the loaded feet.
    forces_world
        (n, 3) force of the terrain on each foot, world axes [N].
    gravity
        (3,) gravity vector [m/s^2].
    external
        (nv,) ``J_e^T w_e`` of an external load (:func:`external_generalized_force`), if any.
    points_world
        (n, 3) where each force acts, world [m] (a foot's sole); default the foot frames'
        origins.
    """
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    tau = generalized_gravity(robot, q, gravity)
    if external is not None:
        tau = tau - external
    for k, (name, force) in enumerate(zip(feet, forces_world, strict=True)):
        point = None if points_world is None else points_world[k]
        tau -= point_jacobian(robot, data, name, point).T @ force
    return tau


def point_jacobian(
    robot: RobotModel, data: pin.Data, foot: str, point_world: np.ndarray | None = None
) -> np.ndarray:
    """(3, nv) Jacobian, world axes, of the point ``point_world`` [m] carried by ``foot``'s
    body (default its frame origin): ``J_v - skew(point - origin) J_w`` from the frame's
    Jacobian (``data`` after ``computeJointJacobians`` and ``updateFramePlacements``)."""
    frame_id = robot.foot(foot).frame_id
    jac = pin.getFrameJacobian(robot.model, data, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    if point_world is None:
        return jac[:3]
    arm = np.asarray(point_world, dtype=float) - data.oMf[frame_id].translation
    return jac[:3] - np.cross(arm[:, None], jac[3:], axis=0)
