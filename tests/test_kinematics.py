"""Pinocchio kinematics against the seed's DH formulas (seed-math 2.2), implemented here anew.

The reference below uses only numpy and the validated description (``robot.spec``), not the
model builder: positions are products of DH matrices, velocities are Uicker's Q-operator sums
``r_dot = sum_k A_0 ... Q A_k ... A_n theta_dot_k r``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

Q_OP = np.zeros((4, 4))
Q_OP[0, 1], Q_OP[1, 0] = -1.0, 1.0


def dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def pose(p, spec):
    roll, pitch, yaw = (spec.angle(v) for v in p.rpy)
    rx = np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
    ry = np.array(
        [[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]]
    )
    rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    out = np.eye(4)
    out[:3, :3] = rz @ ry @ rx
    out[:3, 3] = p.xyz
    return out


def leg_chain(spec, leg, angles):
    """[(matrix, is_joint, joint_name)] from the base frame to the foot frame, seed order."""
    chain = []
    module_names = [m.name for m in spec.modules]
    for link in spec.inter_module[: module_names.index(leg.module)]:
        chain.append((pose(link.mount, spec), None))
        for j in link.joints:
            theta = angles[j.name] + spec.angle(j.theta_offset)
            chain.append((dh(theta, j.d, j.a, spec.angle(j.alpha)), j.name))
        chain.append((pose(link.child_mount, spec), None))
    chain.append((pose(leg.mount, spec), None))
    for j in leg.joints:
        theta = angles[j.name] + spec.angle(j.theta_offset)
        chain.append((dh(theta, j.d, j.a, spec.angle(j.alpha)), j.name))
    return chain


def foot_dh(spec, leg, angles, base):
    T = base.copy()
    for matrix, _ in leg_chain(spec, leg, angles):
        T = T @ matrix
    return (T @ np.append(leg.foot, 1.0))[:3]


def foot_velocity_q_operator(spec, leg, angles, rates, base):
    """Seed-math 2.2: sum over joints of A_0 ... A_(k-1) Q A_k ... A_n theta_dot_k r."""
    chain = leg_chain(spec, leg, angles)
    r = np.append(leg.foot, 1.0)
    total = np.zeros(4)
    for k, (_, name) in enumerate(chain):
        if name is None:
            continue
        left = base.copy()
        for matrix, _ in chain[:k]:
            left = left @ matrix
        right = np.eye(4)
        for matrix, _ in chain[k:]:
            right = right @ matrix
        total += left @ Q_OP @ right @ r * rates[name]
    return total[:3]


def random_configuration(robot, rng):
    q = robot.q_stance.copy()
    q[:3] = rng.uniform(-1, 1, 3)
    q[3:7] = pin.Quaternion(rng.normal(size=4)).normalized().coeffs()
    lo = robot.model.lowerPositionLimit[7:]
    hi = robot.model.upperPositionLimit[7:]
    q[7:] = rng.uniform(lo, hi)
    return q


def base_matrix(q):
    out = np.eye(4)
    out[:3, :3] = pin.Quaternion(q[3:7]).normalized().toRotationMatrix()
    out[:3, 3] = q[:3]
    return out


@pytest.mark.parametrize("name", ["quadruped", "hexapod"])
def test_fk_equals_dh_product(name, request):
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(20261213)
    for _ in range(20):
        q = random_configuration(robot, rng)
        angles = robot.joint_angles(q)
        expected = np.array(
            [foot_dh(robot.spec, leg, angles, base_matrix(q)) for leg in robot.spec.legs]
        )
        np.testing.assert_allclose(robot.foot_positions(q), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["quadruped", "hexapod"])
def test_foot_velocity_equals_q_operator_sums(name, request):
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = random_configuration(robot, rng)
        v = np.zeros(robot.model.nv)
        v[6:] = rng.normal(size=robot.model.nv - 6)
        rates = {
            n: v[robot.model.joints[robot.model.getJointId(n)].idx_v] for n in robot.joint_names
        }
        angles = robot.joint_angles(q)
        expected = np.array(
            [
                foot_velocity_q_operator(robot.spec, leg, angles, rates, base_matrix(q))
                for leg in robot.spec.legs
            ]
        )
        np.testing.assert_allclose(robot.foot_velocities(q, v), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["quadruped", "hexapod", "minipod"])
def test_foot_jacobian_matches_finite_differences(name, request):
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(11)
    q = random_configuration(robot, rng) if name != "minipod" else robot.q_stance.copy()
    h = 1e-6
    for foot in robot.foot_names:
        index = robot.foot_names.index(foot)
        jac = robot.foot_jacobian(q, foot)
        fd = np.empty_like(jac)
        for k in range(robot.model.nv):
            dv = np.zeros(robot.model.nv)
            dv[k] = h
            plus = robot.foot_positions(pin.integrate(robot.model, q, dv))[index]
            minus = robot.foot_positions(pin.integrate(robot.model, q, -dv))[index]
            fd[:, k] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-8)


def test_rest_pose_geometry(hexapod):
    """Zero inter-module angles put the modules 0.35 m apart in a straight, level row."""
    data = hexapod.model.createData()
    pin.framesForwardKinematics(hexapod.model, data, pin.neutral(hexapod.model))
    for k, name in enumerate(["M1", "M2", "M3"]):
        placement = data.oMf[hexapod.model.getFrameId(name)]
        np.testing.assert_allclose(placement.translation, [-0.35 * k, 0, 0], atol=1e-15)
        np.testing.assert_allclose(placement.rotation, np.eye(3), atol=1e-15)


def test_model_mass_and_leg_chains(hexapod, minipod):
    assert hexapod.mass == pytest.approx(3 * 3.0 + 6 * (0.15 + 0.30 + 0.25), rel=1e-14)
    assert hexapod.model.nq == 7 + 18 + 6
    assert hexapod.foot("LM").leg_joints == ("LM_hip", "LM_knee", "LM_ankle")
    assert minipod.foot("FL").leg_joints == ("FL_abduction", "FL_hip", "FL_knee")
    assert minipod.mass == pytest.approx(2.0 + 4 * (0.08 + 0.12 + 0.06), rel=1e-14)
    assert len(minipod.foot("HR").sections) == 3
