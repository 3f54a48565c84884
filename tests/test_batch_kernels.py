"""The vectorised kernels of the batched gait analysis against their one-at-a-time originals:
leg kinematics and torques (Pinocchio), terrain queries, support-polygon margins."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import shipped

from legforce import load_terrain, robot_from_dict
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.core.library import data_dir
from legforce.forces import contact_set, stance_load
from legforce.forces.batch import flexibility_solve
from legforce.forces.flexibility import MECHANISM_RCOND, basic_system
from legforce.gait.batch import batch_model
from legforce.robot.torques import joint_torques
from legforce.stability.margins import stability_margins, support_margins_batch
from legforce.stance.chains import leg_chains
from legforce.stance.placement import place
from legforce.terrain.surface import tangent_frames


def _random_leg_angles(robot, chains, count, seed):
    stance = robot.q_stance[chains.q_index[chains.leg_joint]]
    return stance + np.random.default_rng(seed).normal(0.0, 0.25, (count, *stance.shape))


def _configuration(robot, chains, angles):
    q = robot.q_stance.copy()
    q[:7] = pin.neutral(robot.model)[:7]  # the base at the origin: the batch's base frame
    q[chains.q_index[chains.leg_joint]] = angles
    return q


@pytest.mark.parametrize("name", ["hexapod", "quadruped", "minipod"])
def test_forward_kinematics_and_torques_equal_pinocchio(request, name):
    robot = request.getfixturevalue(name)
    chains = leg_chains(robot)
    angles = _random_leg_angles(robot, chains, 6, seed=3)
    poses = chains.forward(angles)
    rng = np.random.default_rng(4)
    forces = rng.normal(0.0, 20.0, (6, len(robot.feet), 3))
    gravity = rng.normal(0.0, 3.0, (6, 3)) + np.array([0.0, 0.0, -9.81])
    torques = chains.static_torques(poses, forces, gravity)
    for k in range(6):
        q = _configuration(robot, chains, angles[k])
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q)
        origins = np.array([data.oMi[j].translation for j in range(2, robot.model.njoints)])
        np.testing.assert_allclose(poses.joint_origin_m[k], origins, atol=1e-14)
        np.testing.assert_allclose(poses.feet_m[k], robot.foot_positions(q), atol=1e-14)
        np.testing.assert_allclose(poses.com_m[k], robot.center_of_mass(q), atol=1e-14)
        tau = joint_torques(robot, q, robot.foot_names, forces[k], gravity[k])[6:]
        np.testing.assert_allclose(torques[k], tau, atol=1e-12 * np.abs(tau).max())


@pytest.mark.parametrize("name", ["hexapod", "minipod"])
def test_leg_inverse_kinematics_reaches_reachable_targets(request, name):
    robot = request.getfixturevalue(name)
    chains = leg_chains(robot)
    angles = _random_leg_angles(robot, chains, 20, seed=5)
    targets = chains.forward(angles).feet_m
    stance = robot.q_stance[chains.q_index[chains.leg_joint]]
    solved, gaps, iterations = chains.solve_legs(targets, stance)
    assert gaps.max() < 1e-13 and iterations.max() < 30
    np.testing.assert_allclose(chains.forward(solved).feet_m, targets, atol=1e-13)
    np.testing.assert_allclose(solved, angles, atol=1e-9)  # small moves: the same branch


def test_an_unreachable_target_leaves_its_gap(hexapod):
    chains = leg_chains(hexapod)
    stance = hexapod.q_stance[chains.q_index[chains.leg_joint]]
    targets = chains.forward(stance[None]).feet_m.copy()
    targets[0, 2] += [0.0, 1.0, 0.0]  # a metre beyond the leg
    _, gaps, _ = chains.solve_legs(targets, stance)
    assert gaps[0, 2] > 0.5 and np.delete(gaps[0], 2).max() < 1e-13


def test_legs_without_sections_take_the_one_instant_path():
    data = shipped("robots", "minipod")
    data.pop("legs")
    robot = robot_from_dict(data, "minipod-without-sections", data_dir("robots"))
    assert leg_chains(robot) is not None and batch_model(robot) is None


@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "wavy", "stairs", "heightmap"])
def test_query_many_equals_query(terrain):
    surface = load_terrain(terrain)
    rng = np.random.default_rng(6)
    xy = rng.uniform(-0.8, 0.8, (200, 2))
    heights = np.array([surface.height(x, y) for x, y in xy])
    points = np.column_stack([xy, heights + rng.uniform(-0.01, 0.08, 200)])
    closest, normals, signed = surface.query_many(points)
    frames = tangent_frames(normals)
    for k, p in enumerate(points):
        contact = surface.contact(p)
        np.testing.assert_allclose(closest[k], contact.point, atol=1e-12)
        np.testing.assert_allclose(frames[k], contact.rotation, atol=1e-10)
        assert signed[k] == pytest.approx(contact.signed_distance, abs=1e-12)
    assert surface.mu_many(closest).tolist() == [surface.mu_at(c) for c in closest]


def _margins_one_by_one(points, com, gravity, heading):
    out = []
    for p, c, h in zip(points, com, heading, strict=True):
        report = stability_margins(dict(zip("abcdef", p, strict=False)), c, 1.0, gravity, h)
        out.append((report.margins["ssm"].value, report.margins["energy_normalized"].value))
    return np.array(out)


@pytest.mark.parametrize("feet", [3, 4, 5, 6])
def test_support_margins_batch_equal_stability_margins(feet):
    rng = np.random.default_rng(feet)
    N = 40
    points = rng.uniform(-0.4, 0.4, (N, feet, 3)) * [1.0, 1.0, 0.1]
    if feet > 3:  # half the stances with three feet in a row (the hull through Qhull)
        points[: N // 2, 2] = 0.5 * (points[: N // 2, 0] + points[: N // 2, 1])
    com = rng.uniform(-0.15, 0.15, (N, 3)) + np.array([0.0, 0.0, 0.3])
    gravity = np.array([0.5, -0.3, -9.8])
    heading = rng.normal(size=(N, 3))
    ssm, height, undecided = support_margins_batch(points, com, gravity, heading, 1e-9)
    assert not undecided.any()
    expected = _margins_one_by_one(points, com, gravity, heading)
    np.testing.assert_allclose(ssm, expected[:, 0], atol=1e-14)
    np.testing.assert_allclose(height, expected[:, 1], atol=1e-14)


def test_collinear_support_is_undecided():
    points = np.array([[[0.0, 0, 0], [0.2, 0, 0], [0.5, 0, 0]]])
    _, _, undecided = support_margins_batch(
        points, np.array([[0.1, 0.1, 0.3]]), np.array([0, 0, -9.81]), np.array([[1.0, 0, 0]]), 1e-9
    )
    assert undecided.tolist() == [True]


def test_mechanism_stances_show_in_the_equilibrium_condition(hexapod):
    """Three feet in a row cannot resist a moment about their line: the batch's rcond says so,
    as the one-stance basic system raises."""
    from legforce import MechanismError

    # swing legs at their stance angles (not lifted): with them lifted the centre of mass moves
    # and np.linalg.solve meets an exactly zero pivot (LinAlgError) instead of a tiny rcond
    placement = place(
        hexapod, load_terrain("flat"), support=["LF", "LM", "LH"], swing_clearance_m=None
    )
    items = [(contact_set(placement), stance_load(placement), build_structure(placement))]
    with pytest.raises(MechanismError):
        basic_system(items[0][0], items[0][1])
    solved = flexibility_solve(stack_stances(items))
    assert solved.equilibrium_rcond[0] < MECHANISM_RCOND
