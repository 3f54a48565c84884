"""Centauro, the library's wheeled robot (``robots/library/centauro.yaml``): 4 legs of 6 joints
ending in braked wheels, a torso with two arms and a head on joints of no leg.

Checked against the URDF and the SRDF read here with :mod:`xml.etree` (not through legforce),
Pinocchio's RNEA with each contact force at its rim point, and the geometry of a disc wheel:

* the sidecar's wheel radius is the URDF wheel collision cylinder's, its stance the SRDF's
  ``homing_balanced`` state joint for joint, the weight the URDF links' masses;
* every placement (flat, slope-10deg, wavy, the shipped stairs with the front wheels on the first
  tread) and every solution (flexibility, stiffness, qp, elastic-friction): equilibrium <= 1e-9
  of the weight, torques = RNEA to 1e-8 N m, soles on the terrain to 1e-9 m, each wheel's
  axle perpendicular to the terrain normal (so the ball-foot sole is the disc's rim contact
  point, computed here from the disc), its centre a radius from the terrain (no other face
  nearer), the joints on no leg at their stance angles, the wheel torque the brake torque
  ``r a.(n x f)``;
* wave gaits on flat, slope-10deg and wavy (qp, every instant; elastic-friction on flat) and
  on the 165 x 280 mm stairs with a 10 mm stride: no flagged instant, the same identities;
* the legs' spare motion resolved towards the stance (orthogonal to the self-motions, by scipy's
  null space) and no drift of the posture along a gait;
* the body shift's centre-of-mass gain :func:`legforce.gait.plan.com_gain` against finite
  differences of the placement IK (also on the shipped minipod, always run);
* bad input, one line and exit 2: a wheel without a radius, a wheel frame off its joint's axle,
  a wheel placed where it would enter a riser.

Skipped, with the reason, when example-robot-data is not installed (``pip install
legforce[robots]``), except the tests on shipped robots.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from helpers import ROOT, run_cli, shipped, write_yaml

from legforce import load_robot, load_terrain
from legforce.core.errors import LegforceWarning
from legforce.core.library import data_package_available, data_package_dir
from legforce.forces import solve
from legforce.gait import analyse_gait
from legforce.gait.plan import GaitParameters, com_gain
from legforce.robot.joints import joint_motion
from legforce.stability.margins import stance_stability
from legforce.stance.placement import place, place_feet

INSTALLED = data_package_available("example-robot-data")
REASON = (
    "example-robot-data is not installed (pip install legforce[robots]): Centauro's URDF is in it"
)
needs_package = pytest.mark.skipif(not INSTALLED, reason=REASON)
METHODS = ("flexibility", "stiffness", "qp", "elastic-friction")
#: where the shipped stairs (first riser at x = 0.8 m, the next at 1.06 m) hold Centauro: the
#: front wheels' soles at x ~ 0.83 m on the first tread, more than the 0.124 m radius before the
#: next riser, the hind ones on the floor
STAIRS_AT = (0.48, 0.0)
LEGS = ("LF", "RF", "LH", "RH")


def _description_dir():
    return data_package_dir("example-robot-data", "centauro") / (
        "example-robot-data/robots/centauro_description"
    )


@pytest.fixture(scope="module")
def centauro():
    if not INSTALLED:
        pytest.skip(REASON)
    with pytest.warns(UserWarning, match="estimate"):
        return load_robot("centauro")


@pytest.fixture(scope="module")
def urdf():
    if not INSTALLED:
        pytest.skip(REASON)
    return ET.parse(_description_dir() / "urdf" / "centauro.urdf").getroot()


def rnea_at_soles(robot, forces_world: np.ndarray, placement) -> np.ndarray:
    """Pinocchio's RNEA (zero velocity and acceleration) with each support foot's force, world
    axes, applied at its sole as an external force on the foot's parent joint."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for foot, force in zip(placement.support_contacts, forces_world, strict=True):
        joint = model.frames[robot.foot(foot.name).frame_id].parentJoint
        arm = np.cross(foot.position, force)
        fext[joint] += data.oMi[joint].actInv(pin.Force(force, arm))
    zero = np.zeros(model.nv)
    return pin.rnea(model, data, placement.q, zero, zero, fext)


def wheel_geometry(robot, placement):
    """Per support foot: (wheel centre [m], unit world axle, terrain normal at the sole)."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    out = {}
    for foot in placement.support_contacts:
        frame = model.frames[robot.foot(foot.name).frame_id]
        axle = data.oMi[frame.parentJoint].rotation @ joint_motion(model, frame.parentJoint)[1]
        out[foot.name] = (data.oMf[robot.foot(foot.name).frame_id].translation, axle, foot)
    return out


def check_stance(robot, surface, placement, forces_world, torques, residual_N):
    """The identities every Centauro stance meets (module notes)."""
    weight = robot.mass * float(np.linalg.norm(surface.gravity))
    assert residual_N <= 1e-9 * weight
    np.testing.assert_allclose(
        np.sum(forces_world, axis=0), -robot.mass * surface.gravity, rtol=0, atol=1e-9 * weight
    )
    rnea = rnea_at_soles(robot, forces_world, placement)
    tau = np.array([torques[n] for n in robot.joint_names])
    np.testing.assert_allclose(rnea[6:], tau, rtol=0, atol=1e-8)  # N m
    assert np.abs(rnea[:6]).max() <= 1e-9 * weight
    r = robot.foot("LF").sole_m
    model = robot.model
    for name, (centre, axle, foot) in wheel_geometry(robot, placement).items():
        n = foot.contact.normal
        assert abs(surface.signed_distance(foot.position)) < 1e-9, name  # the sole on it
        assert abs(axle @ n) < 1e-9, name  # the axle perpendicular to the normal
        # the disc's rim point farthest along -n, from the disc alone: the sole
        down = -(n - (n @ axle) * axle)
        rim = centre + r * down / np.linalg.norm(down)
        np.testing.assert_allclose(rim, foot.position, rtol=0, atol=1e-9)
        # no other terrain point within the radius of the centre: the rim point is the contact
        assert surface.signed_distance(centre) >= r - 1e-9, name
        # the braked wheel's torque: the contact force's moment about the axle, r a.(n x f)
        force = forces_world[[c.name for c in placement.support_contacts].index(name)]
        wheel = model.names[model.frames[robot.foot(name).frame_id].parentJoint]
        tau_wheel = r * float(axle @ np.cross(n, force))
        assert abs(torques[wheel] - tau_wheel) <= 1e-9 * max(1.0, abs(tau_wheel)), name
    for joint in robot.held_joints:  # torso, arms, head: at their stance angles
        i = robot.joint_q_index(joint)
        assert placement.q[i] == robot.q_stance[i], joint


# -- the sidecar against the URDF and the SRDF ----------------------------------------------------
@needs_package
def test_sidecar_is_the_urdf_and_srdf(centauro, urdf):
    links = {link.get("name"): link for link in urdf.findall("link")}
    mass = sum(float(m.get("value")) for m in urdf.iter("mass"))
    assert abs(centauro.mass - mass) <= 1e-12 * mass  # every link counted: arms, head, wheels
    joints = {j.get("name"): j for j in urdf.findall("joint")}
    for k, foot in enumerate(centauro.feet, start=1):
        cylinder = links[f"wheel_{k}"].find("collision/geometry/cylinder")
        assert foot.wheel and foot.sole_m == float(cylinder.get("radius"))
        # the URDF's own contact frame: the wheel centre's offset below ankle2 plus the radius
        centre_z = float(joints[f"j_wheel_{k}"].find("origin").get("xyz").split()[2])
        contact_z = float(joints[f"contact_joint_{k}"].find("origin").get("xyz").split()[2])
        assert abs((centre_z - contact_z) - foot.sole_m) < 1e-12
        assert len(foot.leg_joints) == 6 and foot.leg_joints[-1] == f"j_wheel_{k}"
    srdf = ET.parse(_description_dir() / "srdf" / "centauro.srdf").getroot()
    state = next(s for s in srdf.findall("group_state") if s.get("name") == "homing_balanced")
    values = {j.get("name"): float(j.get("value")) for j in state.findall("joint")}
    moving = {n for n, j in joints.items() if j.get("type") != "fixed"}
    assert set(values) == moving  # the state gives every moving joint
    for name, value in values.items():
        assert centauro.q_stance[centauro.joint_q_index(name)] == value, name
    arms = {f"j_arm{a}_{k}" for a in (1, 2) for k in range(1, 7)}
    held = arms | {"torso_yaw", "d435_head_joint", "velodyne_joint"}
    assert set(centauro.held_joints) == held


# -- stances: every method ------------------------------------------------------------------------
@needs_package
@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "wavy", "stairs"])
def test_place_and_every_method(centauro, terrain):
    surface = load_terrain(terrain)
    at = STAIRS_AT if terrain == "stairs" else (0.0, 0.0)
    placement = place(centauro, surface, at_xy=at)
    if terrain == "stairs":  # the front wheels on the first tread, the hind ones on the floor
        heights = {f.name: f.position[2] for f in placement.feet}
        assert abs(heights["LF"] - 0.15) < 1e-9 and abs(heights["LH"]) < 1e-9
    for method in METHODS:
        solution = solve(placement, method)
        check_stance(
            centauro,
            surface,
            placement,
            solution.forces_world,
            solution.joint_torques,
            solution.residual.force_N,
        )
    report = stance_stability(placement)
    assert report.stable and report.margins["ssm"].value > 0.0


# -- gaits ----------------------------------------------------------------------------------------
def check_gait(robot, surface, instants):
    failed = [(i.time, i.failure, i.flags) for i in instants if i.placement is None or i.flags]
    assert failed == [], failed
    for instant in instants:
        assert instant.ssm > 0.0
        forces = np.array(
            [instant.forces_world_N[f.name] for f in instant.placement.support_contacts]
        )
        weight = robot.mass * float(np.linalg.norm(surface.gravity))
        check_stance(
            robot,
            surface,
            instant.placement,
            forces,
            instant.joint_torques,
            instant.residual * weight,
        )


@needs_package
@pytest.mark.parametrize(
    ("terrain", "method"),
    [("flat", "qp"), ("flat", "elastic-friction"), ("slope-10deg", "qp"), ("wavy", "qp")],
)
def test_wave_gait(centauro, terrain, method):
    surface = load_terrain(terrain)
    instants = analyse_gait(centauro, surface, "wave", GaitParameters(instants=24), method)
    assert len(instants) == 24
    assert {s for i in instants for s in LEGS if s not in i.support} == set(LEGS)  # each swings
    check_gait(centauro, surface, instants)


@needs_package
def test_wave_gait_on_stairs(centauro):
    """The front wheels on the first tread, the hind ones on the floor; a 0.05 m stride, and the
    default 0.1 m, where a 0.248 m wheel on a 0.26 m tread would enter the next riser at its
    nominal foothold: the foothold then fits the wheel (lowered over the nominal point until it
    touches, legforce.stance.footholds), and the wheel rests on the second step's nosing."""
    surface = load_terrain("stairs")
    params = GaitParameters(instants=16, step_length=0.05, start_xy_m=STAIRS_AT)
    instants = analyse_gait(centauro, surface, "wave", params, "qp")
    for instant in instants:
        for foot in instant.placement.support_contacts:
            expected = 0.15 if foot.name in ("LF", "RF") else 0.0
            assert abs(foot.position[2] - expected) < 1e-9, (instant.time, foot.name)
    check_gait(centauro, surface, instants)
    default = analyse_gait(
        centauro, surface, "wave", GaitParameters(instants=16, start_xy_m=STAIRS_AT), "qp"
    )
    check_gait(centauro, surface, default)
    normals = [f.contact.normal for i in default for f in i.placement.support_contacts]
    assert min(n[2] for n in normals) < 0.9  # a wheel on a nosing, its normal inclined


# -- the legs' redundancy ------------------------------------------------------------------------
@needs_package
def test_redundant_legs_nearest_the_stance_and_no_drift(centauro):
    """Six joints (the wheel's turns nothing), four conditions per leg (the sole and the axle):
    placement resolves the one spare motion towards the stance, so that ``q - q_stance`` on the
    legs is orthogonal to the self-motions (null space of the conditions' Jacobian, taken here by
    scipy's SVD), and a gait's posture depends on its targets only: on the plane slope two
    cycles apart the same phase has the same joint angles."""
    from scipy.linalg import null_space

    surface = load_terrain("wavy")
    placement = place(centauro, surface)
    model, data = centauro.model, centauro.model.createData()
    pin.computeJointJacobians(model, data, placement.q)
    pin.framesForwardKinematics(model, data, placement.q)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for foot, contact in zip(centauro.feet, placement.feet, strict=True):
        columns = [model.joints[model.getJointId(j)].idx_v for j in foot.leg_joints]
        jac = pin.getFrameJacobian(model, data, foot.frame_id, frame)
        joint = model.frames[foot.frame_id].parentJoint
        axle = data.oMi[joint].rotation @ joint_motion(model, joint)[1]
        rows = np.vstack([jac[:3], np.cross(axle, contact.contact.normal) @ jac[3:]])
        self_motions = null_space(rows[:, columns])  # (6, 2): the wheel's spin and one more
        assert self_motions.shape[1] == 2
        error = pin.difference(model, centauro.q_stance, placement.q)[columns]
        assert np.abs(self_motions.T @ error).max() < 1e-8, foot.name
    slope = load_terrain("slope-10deg")
    instants = analyse_gait(centauro, slope, "wave", GaitParameters(instants=8, cycles=2), "qp")
    for first, second in zip(instants[:8], instants[8:], strict=True):
        a, b = (centauro.joint_angles(i.placement.q) for i in (first, second))
        assert max(abs(a[j] - b[j]) for j in a) < 1e-7, first.time


# -- the body shift's centre-of-mass gain ---------------------------------------------------------
def gain_by_finite_differences(robot, step_m=1e-5) -> np.ndarray:
    """(2, 2) centre-of-mass motion per base translation with every foot held, by the placement
    IK itself (:func:`place_feet`, base fixed), central differences."""
    flat = load_terrain("flat")
    placement = place(robot, flat)
    soles = {f.name: f.position for f in placement.feet}
    out = np.zeros((2, 2))
    for k in range(2):
        moved = []
        for sign in (1.0, -1.0):
            q = placement.q.copy()
            q[k] += sign * step_m
            q = place_feet(robot, flat, soles, robot.foot_names, q).q
            moved.append(robot.center_of_mass(q)[:2])
        out[:, k] = (moved[0] - moved[1]) / (2 * step_m)
    return out


def test_com_gain_equals_the_ik_minipod():
    robot = load_robot("minipod")
    q0 = robot.configuration(np.zeros(3), np.eye(3), robot.joint_angles(robot.q_stance))
    np.testing.assert_allclose(com_gain(robot, q0), gain_by_finite_differences(robot), atol=1e-6)


@needs_package
def test_com_gain_equals_the_ik_centauro(centauro):
    # at the placed stance (its wheels levelled by placement; the stance's lean 2 deg)
    gain = com_gain(centauro, place(centauro, load_terrain("flat")).q)
    np.testing.assert_allclose(gain, gain_by_finite_differences(centauro), atol=1e-6)
    # the legs (46 % of the mass) follow the base only in part
    legs = {j for f in centauro.feet for j in f.leg_joints}
    share = sum(centauro.model.inertias[centauro.model.getJointId(j)].mass for j in legs)
    assert 1.0 - share / centauro.mass < gain[0, 0] < 1.0 and gain[1, 1] < 1.0


# -- bad input ------------------------------------------------------------------------------------
def test_wheel_without_radius_or_off_its_axle_exit_2(tmp_path, capsys):
    data = dict(shipped("robots", "minipod"), urdf=str(ROOT / "robots" / "minipod.urdf"))
    data["feet"] = [dict(f, wheel=True) for f in data["feet"]]
    for f in data["feet"]:
        f.pop("radius", None)
    path = write_yaml(tmp_path / "wheels.yaml", data)
    code, out, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and out == "" and err.count("\n") == 1 and "needs its radius" in err
    data["feet"] = [dict(f, radius=0.01) for f in data["feet"]]
    write_yaml(path, data)
    code, out, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "off the axle of joint" in err and len(err) < 300


@needs_package
def test_wheel_before_a_riser_rests_on_it(centauro, capsys):
    """The front wheels' nominal soles on the first tread but less than a radius before the
    second riser (x = 1.06 m): at its nominal foothold the wheel would enter the riser by
    ``r - (1.06 - x_centre)``; the foothold fits the wheel instead (legforce.stance.footholds:
    lowered
    over the nominal point until it touches), so the wheel rests on the riser's nosing, its
    centre exactly a radius from the terrain, nothing of it inside."""
    flat = place(centauro, load_terrain("flat")).feet
    x_front = next(f.position[0] for f in flat if f.name == "LF")
    at_x = 0.6
    depth = centauro.foot("LF").sole_m - (1.06 - (at_x + x_front))
    assert depth > 0.01
    surface = load_terrain("stairs")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LegforceWarning)
        placement = place(centauro, surface, at_xy=(at_x, 0.0))
    model, data = centauro.model, centauro.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    radius = centauro.foot("LF").sole_m
    for name in ("LF", "RF"):
        centre = data.oMf[centauro.foot(name).frame_id].translation
        assert surface.signed_distance(centre) == pytest.approx(radius, abs=1e-9)
        foot = next(f for f in placement.feet if f.name == name)
        assert foot.contact.normal[2] < 0.99  # on the nosing's rounding, not on the tread
    with warnings.catch_warnings():  # the estimate warning: its own stderr line
        warnings.simplefilter("always", LegforceWarning)
        code, _out, err = run_cli(
            capsys, "place", "centauro", "--terrain", "stairs", "--at", f"{at_x},0"
        )
    assert code == 0, err
