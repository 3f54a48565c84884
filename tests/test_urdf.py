"""URDF export then re-import gives the same kinematics and mass properties."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from legforce import load_robot
from legforce.cli import main
from legforce.robot.urdf import export_urdf


def reimport(robot, text):
    model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    return model


def same_q(robot, model, q):
    """Configuration of the re-imported model (its joint order may differ) for robot's ``q``."""
    out = pin.neutral(model)
    out[:7] = q[:7]
    for name, value in robot.joint_angles(q).items():
        out[model.joints[model.getJointId(name)].idx_q] = value
    return out


@pytest.mark.parametrize("name", ["quadruped", "hexapod", "minipod"])
def test_round_trip_same_feet_com_and_mass(name):
    robot = load_robot(name)
    model = reimport(robot, export_urdf(robot))
    assert model.nq == robot.model.nq
    assert pin.computeTotalMass(model) == pytest.approx(robot.mass, rel=1e-14)
    rng = np.random.default_rng(3)
    data = model.createData()
    for _ in range(10):
        q = robot.q_stance.copy()
        q[:3] = rng.normal(size=3)
        q[3:7] = pin.Quaternion(rng.normal(size=4)).normalized().coeffs()
        q[7:] = rng.uniform(robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:])
        q2 = same_q(robot, model, q)
        pin.framesForwardKinematics(model, data, q2)
        frame_names = [robot.model.frames[f.frame_id].name for f in robot.feet]
        feet = np.array([data.oMf[model.getFrameId(n)].translation for n in frame_names])
        np.testing.assert_allclose(feet, robot.foot_positions(q), rtol=0, atol=1e-12)
        com = pin.centerOfMass(model, model.createData(), q2)
        np.testing.assert_allclose(com, robot.center_of_mass(q), rtol=0, atol=1e-12)


def test_round_trip_keeps_joint_limits():
    robot = load_robot("hexapod")
    model = reimport(robot, export_urdf(robot))
    for name in robot.joint_names:
        i, j = robot.joint_q_index(name), model.joints[model.getJointId(name)].idx_q
        assert model.lowerPositionLimit[j] == pytest.approx(
            robot.model.lowerPositionLimit[i], abs=1e-15
        )
        assert model.upperPositionLimit[j] == pytest.approx(
            robot.model.upperPositionLimit[i], abs=1e-15
        )


def test_cli_export_urdf_writes_file(tmp_path, capsys):
    out = tmp_path / "hexapod.urdf"
    assert main(["export-urdf", "hexapod", "-o", str(out)]) == 0
    model = pin.buildModelFromUrdf(str(out), pin.JointModelFreeFlyer())
    assert model.existFrame("LF_foot") and model.existFrame("M3")
    assert not list(tmp_path.glob(".*.tmp"))
