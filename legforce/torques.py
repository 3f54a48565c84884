"""Joint torques of a stance: ``tau = g(q) - sum_i J_i^T f_i`` (quasi-static)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from legforce.robot.model import RobotModel

__all__ = ["generalized_gravity", "joint_torques"]


def generalized_gravity(robot: RobotModel, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """(nv,) generalized gravity ``g(q) = -m J_com(q)^T g`` for any gravity vector [m/s^2].

    Equals Pinocchio's ``computeGeneralizedGravity`` when ``gravity`` is the model's; computed
    from the centre-of-mass Jacobian so the model is never modified.
    """
    data = robot.model.createData()
    jac_com = pin.jacobianCenterOfMass(robot.model, data, q)
    return -robot.mass * jac_com.T @ np.asarray(gravity, dtype=float)


def joint_torques(
    robot: RobotModel,
    q: np.ndarray,
    feet: tuple[str, ...],
    forces_world: np.ndarray,
    gravity: np.ndarray,
) -> np.ndarray:
    """(nv,) generalized forces ``g(q) - sum_i J_i^T f_i`` [N m] (first 6: base wrench residual).

    Parameters
    ----------
    feet
        Names of the loaded feet.
    forces_world
        (n, 3) force of the terrain on each foot, world axes [N].
    gravity
        (3,) gravity vector [m/s^2].
    """
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    tau = generalized_gravity(robot, q, gravity)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for name, force in zip(feet, forces_world, strict=True):
        jac = pin.getFrameJacobian(model, data, robot.foot(name).frame_id, frame)[:3]
        tau -= jac.T @ force
    return tau
