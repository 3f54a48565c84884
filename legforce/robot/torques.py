"""Joint torques of a stance: ``tau = g(q) - sum_i J_i^T f_i - J_e^T w_e`` (quasi-static).

``f_i`` are the terrain's forces on the feet and ``w_e`` an external wrench (payload, wind) on
the body that carries it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from legforce.core.vec import skew
from legforce.robot.model import RobotModel

__all__ = [
    "external_generalized_force",
    "feet_jacobian",
    "generalized_gravity",
    "joint_torques",
    "point_jacobian",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def generalized_gravity(robot: RobotModel, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """(nv,) generalized gravity ``g(q) = -m J_com(q)^T g`` for any gravity vector [m/s^2].

    Equals Pinocchio's ``computeGeneralizedGravity`` when ``gravity`` is the model's; computed
    from the centre-of-mass Jacobian so the model is never modified.
    """
    with robot.scratch_data() as data:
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
    model = robot.model
    with robot.scratch_data() as data:
        pin.computeJointJacobians(model, data, q)
        jac = pin.getJointJacobian(model, data, joint_id, _LWA)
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
    tau = generalized_gravity(robot, q, gravity)
    if external is not None:
        tau = tau - external
    if len(feet):
        with robot.scratch_data() as data:
            pin.computeJointJacobians(robot.model, data, q)
            if points_world is None:  # the frame origins
                pin.updateFramePlacements(robot.model, data)
            jac = feet_jacobian(robot, data, feet, points_world)  # (n, 3, nv)
        forces = np.asarray(forces_world, dtype=float).reshape(-1)
        tau = tau - forces @ jac.reshape(len(forces), -1)
    return tau


def point_jacobian(
    robot: RobotModel, data: pin.Data, foot: str, point_world: np.ndarray | None = None
) -> np.ndarray:
    """(3, nv) Jacobian, world axes, of the point ``point_world`` [m] carried by ``foot``'s
    body (default its frame origin): one foot of :func:`feet_jacobian`."""
    points = None if point_world is None else np.asarray(point_world, dtype=float)[None]
    return feet_jacobian(robot, data, (foot,), points)[0]


def feet_jacobian(
    robot: RobotModel,
    data: pin.Data,
    feet: Sequence[str],
    points_world: np.ndarray | None = None,
) -> np.ndarray:
    """(n, 3, nv) Jacobians, world axes, of the points ``points_world`` (n, 3) [m] carried by
    the ``feet``' bodies (default their frame origins): ``J_v - p x J_w`` from the world-frame
    joint Jacobians (``data.J``: each column's twist at the world origin) on the columns that
    move each foot (:attr:`~legforce.robot.model.RobotModel.foot_supports`), as Pinocchio's
    frame Jacobians are (``data`` after ``computeJointJacobians``, and
    ``updateFramePlacements`` for the default points)."""
    if points_world is None:
        points_world = np.array([data.oMf[robot.foot(name).frame_id].translation for name in feet])
    points = np.asarray(points_world, dtype=float).reshape(-1, 3)
    J = np.array(data.J)  # (6, nv) a copy: data.J is a view into the scratch data
    supports = robot.foot_supports
    columns = np.array([supports[robot.foot(name).name] for name in feet])[:, None]  # (n, 1, nv)
    return (J[:3] - skew(points) @ J[3:]) * columns
