"""The platform of a modular robot as rigid modules joined by compliant inter-module joints.

With every inter-module joint locked (no ``stiffness`` in the description, the seed's
hypothesis) the platform is one rigid body and nothing here is used. A joint with a
``stiffness`` [N m/rad] is a linear rotational spring about its axis; the platform is then a
chain of rigid modules (front to rear) joined by those springs, and the applied load must be
split by module: each module carries the weight of its platform and of its legs (lumped on the
platform, as the rigid-platform model lumps the whole weight) and the external loads applied to
it.

Two independent descriptions of the same kinematics are built here, one per force method:

* :func:`compliant_joints` gives each spring's origin, axis and the modules on its distal side
  (from the description's module chain), used by the flexibility method for the moment a load
  case transmits through the joint;
* :func:`joint_generalised_forces` gives the generalised force of the applied load on each
  spring's rotation from Pinocchio's centre-of-mass and joint Jacobians, and
  :func:`foot_joint_columns` the feet's motion per unit rotation from Pinocchio's frame
  Jacobians, used by the displacement method.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from legforce.core.errors import UnknownNameError
from legforce.robot.model import RobotModel
from legforce.robot.spec import ModularRobotSpec
from legforce.robot.torques import external_generalized_force, generalized_gravity

__all__ = [
    "CompliantJoint",
    "ModuleLoad",
    "compliant_joints",
    "external_module",
    "foot_joint_columns",
    "foot_modules",
    "joint_generalised_forces",
    "load_joint",
    "module_loads",
]


@dataclass(frozen=True)
class ModuleLoad:
    """An applied load on one module: ``force`` [N] at ``point`` [m] plus ``moment`` [N m], world.

    Attributes
    ----------
    module
        Module name.
    label
        ``weight`` (the module's platform and legs) or ``external``.
    """

    module: str
    label: str
    force: np.ndarray
    point: np.ndarray
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def moment_about(self, origin: np.ndarray) -> np.ndarray:
        """(3,) moment of this load about ``origin`` [N m]."""
        return np.cross(self.point - origin, self.force) + self.moment

    def to_dict(self) -> dict[str, object]:
        return {
            "module": self.module,
            "label": self.label,
            "point": self.point.tolist(),
            "force": self.force.tolist(),
            "moment": self.moment.tolist(),
        }


@dataclass(frozen=True)
class CompliantJoint:
    """A compliant inter-module joint in a placed stance.

    Attributes
    ----------
    name
        Joint name (e.g. ``theta9``).
    stiffness_Nm_per_rad
        Rotational spring stiffness [N m/rad].
    origin, axis
        (3,) joint origin [m] and unit rotation axis, world.
    parent, child
        The modules the joint's inter-module link joins (front, rear).
    distal_modules
        The modules on the joint's distal side (the child and the modules behind it).
    """

    name: str
    stiffness_Nm_per_rad: float
    origin: np.ndarray
    axis: np.ndarray
    parent: str
    child: str
    distal_modules: tuple[str, ...]

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "parent": self.parent,
            "child": self.child,
            "origin": self.origin.tolist(),
            "axis": self.axis.tolist(),
            "stiffness_Nm_per_rad": self.stiffness_Nm_per_rad,
        }


def _modular(robot: RobotModel) -> ModularRobotSpec | None:
    """The spec of a modular robot with compliant inter-module joints (else None)."""
    spec = _modules_spec(robot)
    return spec if spec is not None and robot.joint_stiffness else None


def _modules_spec(robot: RobotModel) -> ModularRobotSpec | None:
    """The spec of any modular robot, locked or compliant (else None)."""
    return robot.spec if isinstance(robot.spec, ModularRobotSpec) else None


def foot_modules(robot: RobotModel) -> dict[str, str]:
    """Foot name -> the module carrying its leg (empty when the platform is rigid)."""
    spec = _modular(robot)
    return {} if spec is None else {leg.name: leg.module for leg in spec.legs}


def compliant_joints(robot: RobotModel, q: np.ndarray) -> tuple[CompliantJoint, ...]:
    """The compliant inter-module joints of configuration ``q``, front to rear."""
    spec = _modular(robot)
    if spec is None:
        return ()
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, q)
    names = [m.name for m in spec.modules]
    out = []
    for k, link in enumerate(spec.inter_module):
        for joint in link.joints:
            if joint.stiffness is None:
                continue
            placement = data.oMi[model.getJointId(joint.name)]
            out.append(
                CompliantJoint(
                    name=joint.name,
                    stiffness_Nm_per_rad=float(joint.stiffness),
                    origin=placement.translation.copy(),
                    axis=placement.rotation[:, 2].copy(),  # DH joints rotate about their z
                    parent=link.parent,
                    child=link.child,
                    distal_modules=tuple(names[k + 1 :]),
                )
            )
    return tuple(out)


def _module_joint_ids(robot: RobotModel, spec: ModularRobotSpec) -> dict[str, list[int]]:
    """Module name -> Pinocchio joints whose bodies belong to it (platform joint, leg joints)."""
    model = robot.model
    ids = {spec.modules[0].name: [model.getJointId("root")]}
    for link in spec.inter_module:
        ids[link.child] = [model.getJointId(link.joints[-1].name)]
    for leg in spec.legs:
        ids[leg.module] += [model.getJointId(j.name) for j in leg.joints]
    return ids


def _platform_joint(robot: RobotModel, module: str) -> int:
    """The Pinocchio joint carrying ``module``'s platform."""
    return int(robot.model.frames[robot.model.getFrameId(module)].parentJoint)


def external_module(robot: RobotModel, q: np.ndarray, point: np.ndarray, module: str | None) -> str:
    """The module an external load acts on: ``module`` if given, else the nearest platform.

    Raises
    ------
    UnknownNameError
        ``module`` is not a module of the robot.
    """
    spec = _modules_spec(robot)
    assert spec is not None
    names = [m.name for m in spec.modules]
    if module is not None:
        if module not in names:
            raise UnknownNameError(
                f"robot {robot.name} has no module {module!r} (modules: {', '.join(names)})"
            )
        return module
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    distance = [
        np.linalg.norm(data.oMf[robot.model.getFrameId(n)].translation - point) for n in names
    ]
    return names[int(np.argmin(distance))]


def module_loads(
    robot: RobotModel,
    q: np.ndarray,
    gravity: np.ndarray,
    external: tuple[np.ndarray, np.ndarray, np.ndarray, str] | None = None,
) -> tuple[ModuleLoad, ...]:
    """Each module's weight (platform and legs, at their centre of mass) and the external load.

    Parameters
    ----------
    robot, q
        The robot and its configuration.
    gravity
        (3,) gravity [m/s^2].
    external
        ``(force [N], point [m], moment [N m], module)`` of an external load, or ``None``.

    Returns
    -------
    One ``weight`` load per module, front to rear, then the ``external`` load if any (empty when
    the platform is rigid).
    """
    spec = _modular(robot)
    if spec is None:
        return ()
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, q)
    out = []
    for module, joint_ids in _module_joint_ids(robot, spec).items():
        mass_kg = sum(model.inertias[j].mass for j in joint_ids)
        first_moment = sum(
            model.inertias[j].mass * data.oMi[j].act(model.inertias[j].lever) for j in joint_ids
        )
        com = np.asarray(first_moment) / mass_kg
        out.append(ModuleLoad(module, "weight", mass_kg * np.asarray(gravity, dtype=float), com))
    if external is not None:
        force, point, moment, module = external
        out.append(ModuleLoad(module, "external", force, point, moment))
    return tuple(out)


def joint_generalised_forces(
    robot: RobotModel,
    q: np.ndarray,
    gravity: np.ndarray,
    joints: tuple[CompliantJoint, ...],
    external: tuple[np.ndarray, np.ndarray, np.ndarray, str] | None = None,
) -> np.ndarray:
    """(nc,) generalised forces of the applied load on the joints' rotations [N m].

    Gravity: ``-g(q) = m J_com^T g`` (Pinocchio centre-of-mass Jacobian); an external force
    ``F`` at ``p`` with moment ``M`` on a module: ``J_p^T F + J_w^T M`` with the module's joint
    Jacobian (world-aligned), ``J_p = J_v + J_w x (p - o)``.
    """
    model = robot.model
    columns = [model.joints[model.getJointId(j.name)].idx_v for j in joints]
    total = -generalized_gravity(robot, q, gravity)
    if external is not None:
        force, point, moment, module = external
        joint_id = _platform_joint(robot, module)
        total = total + external_generalized_force(robot, q, joint_id, force, point, moment)
    return np.asarray(total[columns], dtype=float)


def load_joint(robot: RobotModel, q: np.ndarray, point: np.ndarray, module: str | None) -> int:
    """The Pinocchio joint of the body an external load at ``point`` acts on: a modular robot's
    module (``module``, or the module whose platform is nearest ``point``, as
    :func:`external_module`), else the floating base."""
    if _modules_spec(robot) is None:
        if module is not None:
            raise UnknownNameError(
                f"robot {robot.name} has no modules (kind: urdf): a load's module {module!r} "
                "does not apply"
            )
        return 1  # the free-flyer base
    return _platform_joint(robot, external_module(robot, q, point, module))


def foot_joint_columns(
    robot: RobotModel, q: np.ndarray, feet: tuple[str, ...], joints: tuple[CompliantJoint, ...]
) -> np.ndarray:
    """(n, 3, nc) foot-point motion per unit joint rotation, world [m/rad] (Pinocchio frame
    Jacobians, world-aligned, the compliant joints' columns)."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    columns = [model.joints[model.getJointId(j.name)].idx_v for j in joints]
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    return np.array(
        [
            pin.getFrameJacobian(model, data, robot.foot(f).frame_id, frame)[:3][:, columns]
            for f in feet
        ]
    ).reshape(len(feet), 3, len(columns))
