"""The robot as a Pinocchio model: descriptions (modular Denavit-Hartenberg legs or any URDF
with a sidecar), the modular platform and its inter-module joints, gravity and contact torques,
and the loads each joint transmits."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "ROBOT_KINDS": "legforce.robot.load",
    "load_robot": "legforce.robot.load",
    "robot_from_dict": "legforce.robot.load",
    "Foot": "legforce.robot.model",
    "RobotModel": "legforce.robot.model",
    "joint_torques": "legforce.robot.torques",
    "generalized_gravity": "legforce.robot.torques",
    "JointLoad": "legforce.robot.joint_loads",
    "JointLoads": "legforce.robot.joint_loads",
    "JointLoadEnvelope": "legforce.robot.joint_loads",
    "joint_load_envelope": "legforce.robot.joint_loads",
    "CompliantJoint": "legforce.robot.platform",
    "compliant_joints": "legforce.robot.platform",
    "export_urdf": "legforce.robot.urdf",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
