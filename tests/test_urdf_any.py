"""Any URDF legged robot as it ships (issue 13): edited copies of the minipod URDF.

Each test writes a variant of robots/minipod.urdf into tmp_path (axis signs flipped, oblique
or non-unit axes, continuous knees, the URDF's own world joint, a wheel joint at the foot, extra
fixed frames, package:// paths) with the minipod sidecar beside it, and checks it against an
independent reference: the unmodified minipod (same geometry, so the same foot forces) and
Pinocchio's RNEA for the joint torques.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import run_cli, shipped, write_yaml

from legforce import load_robot, load_terrain
from legforce.beams.structure import build_structure
from legforce.core.errors import DescriptionError
from legforce.forces import solve
from legforce.gait import analyse_gait
from legforce.gait.plan import GaitParameters
from legforce.robot.resources import package_search_dirs, urdf_meshes
from legforce.stance.placement import place

ROOT = Path(__file__).resolve().parent.parent
URDF = (ROOT / "robots" / "minipod.urdf").read_text()
LEGS = ("FL", "FR", "HL", "HR")
METHODS = ("flexibility", "stiffness", "least-norm", "qp")


def joint_block(text: str, name: str) -> tuple[int, int]:
    """Start and end of ``<joint name="name" ...> ... </joint>`` in ``text``."""
    start = text.index(f'<joint name="{name}"')
    return start, text.index("</joint>", start) + len("</joint>")


def edit_joint(text: str, name: str, old: str, new: str) -> str:
    start, end = joint_block(text, name)
    block = text[start:end]
    assert old in block, (name, old)
    return text[:start] + block.replace(old, new) + text[end:]


def write_robot(tmp_path, urdf_text: str, **changes) -> object:
    """The minipod sidecar (with ``changes``) beside ``urdf_text``; the loaded robot."""
    data = shipped("robots", "minipod")
    data["urdf"] = "robot.urdf"
    data.update(changes)
    (tmp_path / "robot.urdf").write_text(urdf_text)
    return write_yaml(tmp_path / "robot.yaml", data)


def flipped_knees(text: str) -> str:
    """Every knee about -y (limits mirrored), FR abduction about -x written non-unit (-2 0 0)."""
    for leg in LEGS:
        text = edit_joint(text, f"{leg}_knee", '<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>')
        text = edit_joint(
            text, f"{leg}_knee", 'lower="-2.6" upper="-0.1"', 'lower="0.1" upper="2.6"'
        )
    return edit_joint(text, "FR_abduction", '<axis xyz="1 0 0"/>', '<axis xyz="-2 0 0"/>')


def flipped_stance() -> dict[str, float]:
    stance = dict(shipped("robots", "minipod")["stance"])
    return {k: (-v if k.endswith("_knee") else v) for k, v in stance.items()}


def rnea_torques(robot, solution, placement) -> np.ndarray:
    """Joint torques by Pinocchio's RNEA with the foot forces as external forces (independent
    of legforce's ``g(q) - sum J^T f``): each foot force, world axes, applied at the foot point,
    expressed in its parent joint's local frame."""
    model, data = robot.model, robot.model.createData()
    q = placement.q
    pin.framesForwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for foot, force in zip(solution.feet, solution.forces_world, strict=True):
        frame = model.frames[robot.foot(foot.name).frame_id]
        oMi = data.oMi[frame.parentJoint]
        point = data.oMf[robot.foot(foot.name).frame_id].translation
        world = pin.Force(force, np.cross(point, force))  # about the world origin
        fext[frame.parentJoint] += oMi.actInv(world)
    zero = np.zeros(model.nv)
    return pin.rnea(model, data, q, zero, zero, fext)


def torques_vector(robot, solution) -> np.ndarray:
    return np.array([solution.joint_torques[n] for n in robot.joint_names])


def angle(robot, q, name) -> float:
    return robot.joint_angles(q)[name]


@pytest.fixture(scope="module")
def reference():
    """The shipped minipod on flat ground: placement and every method's solution."""
    robot = load_robot("minipod")
    placement = place(robot, load_terrain("flat"))
    return robot, placement, {m: solve(placement, m) for m in METHODS}


def test_flipped_and_nonunit_axes_same_forces_sign_flipped_torques(tmp_path, reference):
    robot0, placement0, solutions0 = reference
    robot = load_robot(write_robot(tmp_path, flipped_knees(URDF), stance=flipped_stance()))
    assert robot.model.joints[robot.model.getJointId("FL_knee")].shortname() == (
        "JointModelRevoluteUnaligned"
    )
    placement = place(robot, load_terrain("flat"))
    np.testing.assert_allclose(
        robot.foot_positions(placement.q), robot0.foot_positions(placement0.q), rtol=0, atol=1e-12
    )
    weight = robot.mass * 9.81
    sign = np.array([-1.0 if n.endswith("_knee") or n == "FR_abduction" else 1.0
                     for n in robot.joint_names])  # fmt: skip
    for method in METHODS:
        solution = solve(placement, method)
        np.testing.assert_allclose(
            solution.forces_world, solutions0[method].forces_world, rtol=0, atol=1e-9
        )
        tau, tau0 = torques_vector(robot, solution), torques_vector(robot0, solutions0[method])
        scale = max(1.0, float(np.abs(tau0).max()))
        np.testing.assert_allclose(tau, sign * tau0, rtol=0, atol=1e-9 * scale)
        rnea = rnea_torques(robot, solution, placement)
        np.testing.assert_allclose(rnea[6:], tau, rtol=0, atol=1e-10 * scale)
        assert np.abs(rnea[:6]).max() < 1e-9 * weight  # the base is in equilibrium
    # the stance angles come back in the URDF's own convention
    assert angle(robot, placement.q, "FL_knee") == pytest.approx(
        -angle(robot0, placement0.q, "FL_knee"), abs=1e-9
    )


def test_flipped_axes_structure_report_and_gait(tmp_path, capsys, reference):
    _, placement0, _ = reference
    path = write_robot(tmp_path, flipped_knees(URDF), stance=flipped_stance())
    robot = load_robot(path)
    placement = place(robot, load_terrain("flat"))
    structure, structure0 = build_structure(placement), build_structure(placement0)
    np.testing.assert_allclose(
        structure.compliance_blocks(), structure0.compliance_blocks(), rtol=1e-12, atol=0
    )
    code, _, err = run_cli(capsys, "report", str(path), "--terrain", "flat",
                           "-o", str(tmp_path / "report"))  # fmt: skip
    assert code == 0, err
    # the gait (feet renamed to the gait's LF, RF, LH, RH): identical forces at every instant
    names = {"FL": "LF", "FR": "RF", "HL": "LH", "HR": "RH"}
    feet = [
        {"name": names[f["name"]], "frame": f["frame"]}
        for f in shipped("robots", "minipod")["feet"]
    ]
    legs = [dict(leg, foot=names[leg["foot"]]) for leg in shipped("robots", "minipod")["legs"]]
    params = GaitParameters(step_length=0.04, step_height=0.02, instants=8, cycles=1)
    results = []
    for folder, text, stance in (("a", URDF, None), ("b", flipped_knees(URDF), flipped_stance())):
        (tmp_path / folder).mkdir()
        extra = {"feet": feet, "legs": legs, **({"stance": stance} if stance else {})}
        gait_robot = load_robot(write_robot(tmp_path / folder, text, **extra))
        results.append(analyse_gait(gait_robot, load_terrain("flat"), "wave", params))
    for a, b in zip(*results, strict=True):
        assert a.support == b.support and not a.flags and not b.flags
        for foot in a.normal:
            assert b.normal[foot] == pytest.approx(a.normal[foot], abs=1e-9)


def test_continuous_knee_angle_in_angle_out(tmp_path, reference):
    robot0, placement0, solutions0 = reference
    text = URDF
    for leg in LEGS:
        text = edit_joint(text, f"{leg}_knee", 'type="revolute"', 'type="continuous"')
    robot = load_robot(write_robot(tmp_path, text))
    jid = robot.model.getJointId("FL_knee")
    assert robot.model.joints[jid].nq == 2
    i = robot.joint_q_index("FL_knee")
    assert robot.q_stance[i : i + 2] == pytest.approx([np.cos(-1.2), np.sin(-1.2)], abs=1e-15)
    assert robot.joint_angles(robot.q_stance)["FL_knee"] == pytest.approx(-1.2, abs=1e-15)
    placement = place(robot, load_terrain("flat"))
    np.testing.assert_allclose(
        robot.foot_positions(placement.q), robot0.foot_positions(placement0.q), rtol=0, atol=1e-9
    )
    for method in ("flexibility", "stiffness", "least-norm"):
        solution = solve(placement, method)
        np.testing.assert_allclose(
            solution.forces_world, solutions0[method].forces_world, rtol=0, atol=1e-7
        )
        rnea = rnea_torques(robot, solution, placement)
        np.testing.assert_allclose(rnea[6:], torques_vector(robot, solution), rtol=0, atol=1e-10)
    # the configuration given by angles (as --joints does) puts cos, sin in the pair
    q = robot.configuration(np.zeros(3), np.eye(3), {"FL_knee": 2.5})
    assert robot.joint_angles(q)["FL_knee"] == pytest.approx(2.5, abs=1e-15)


@pytest.mark.parametrize("kind", ["floating", "fixed"])
def test_urdf_world_joint_replaced_by_the_free_flyer(tmp_path, kind, reference):
    robot0, placement0, solutions0 = reference
    world = (f'<link name="world"/>\n  <joint name="world_to_base" type="{kind}">'
             '<parent link="world"/><child link="base"/><origin xyz="0 0 0.4"/>'
             "</joint>\n  ")  # fmt: skip
    text = URDF.replace('<link name="base">', world + '<link name="base">', 1)
    robot = load_robot(write_robot(tmp_path, text))
    assert robot.joint_names == robot0.joint_names
    assert robot.model.nq == robot0.model.nq
    assert all(f.leg_joints == g.leg_joints for f, g in zip(robot.feet, robot0.feet, strict=True))
    placement = place(robot, load_terrain("flat"))
    np.testing.assert_allclose(placement.q, placement0.q, rtol=0, atol=1e-12)
    solution = solve(placement, "flexibility")
    np.testing.assert_allclose(
        solution.forces_world, solutions0["flexibility"].forces_world, rtol=0, atol=1e-9
    )


def test_floating_joint_below_a_massive_root_is_refused(tmp_path, capsys):
    text = URDF.replace(
        '<link name="FL_hip_link">',
        '<link name="extra"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" '
        'iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>\n  <joint name="float2" '
        'type="floating"><parent link="base"/><child link="extra"/></joint>\n  '
        '<link name="FL_hip_link">',
        1,
    )
    path = write_robot(tmp_path, text)
    code, _, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and err.count("\n") == 1 and len(err) < 300
    assert "floating joint float2" in err


def wheel_urdf(text: str) -> str:
    """Each foot on a continuous wheel joint at the shank's end: the wheel joint and the foot
    frame at one point (Centauro's zero-length segment)."""
    for leg in LEGS:
        start, end = joint_block(text, f"{leg}_foot_fixed")
        wheel = (f'<link name="{leg}_wheel"/>\n  <joint name="{leg}_wheel" type="continuous">'
                 f'<parent link="{leg}_shank"/><child link="{leg}_wheel"/>'
                 '<origin xyz="0 0 -0.12" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>\n  '
                 f'<joint name="{leg}_foot_fixed" type="fixed"><parent link="{leg}_wheel"/>'
                 f'<child link="{leg}_foot"/><origin xyz="0 0 0"/></joint>')  # fmt: skip
        text = text[:start] + wheel + text[end:]
    return text


@pytest.mark.parametrize("sections", [3, 4])
def test_zero_length_wheel_segment_merged(tmp_path, sections, reference):
    _, placement0, solutions0 = reference
    data = shipped("robots", "minipod")
    legs = [dict(leg, segments=(leg["segments"] + leg["segments"][-1:])[:sections])
            for leg in data["legs"]]  # fmt: skip
    robot = load_robot(write_robot(tmp_path, wheel_urdf(URDF), legs=legs))
    assert robot.foot("FL").leg_joints == ("FL_abduction", "FL_hip", "FL_knee", "FL_wheel")
    placement = place(robot, load_terrain("flat"))
    structure = build_structure(placement)
    assert all(len(leg.segments) == 3 for leg in structure.legs)
    np.testing.assert_allclose(
        structure.compliance_blocks(), build_structure(placement0).compliance_blocks(), rtol=1e-12
    )
    for method in ("flexibility", "stiffness"):
        solution = solve(placement, method)
        np.testing.assert_allclose(
            solution.forces_world, solutions0[method].forces_world, rtol=0, atol=1e-9
        )
        assert abs(solution.joint_torques["FL_wheel"]) < 1e-12  # a force through the axle


def test_wrong_section_count_names_both_counts(tmp_path, capsys):
    data = shipped("robots", "minipod")
    legs = [dict(leg, segments=leg["segments"][:2]) for leg in data["legs"]]
    path = write_robot(tmp_path, wheel_urdf(URDF), legs=legs)
    code, _, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and err.count("\n") == 1 and len(err) < 300
    assert "expected 4 segments, or 3 without the 1 of zero length, got 2" in err


def test_fixed_joints_and_extra_frames_ignored(tmp_path, reference):
    robot0, _, solutions0 = reference
    text = URDF.replace(
        '<link name="FL_hip_link">',
        '<link name="imu"/>\n  <joint name="imu_fixed" type="fixed"><parent link="base"/>'
        '<child link="imu"/><origin xyz="0.02 0 0.03" rpy="0 0.3 0"/></joint>\n  '
        '<link name="FL_hip_link">',
        1,
    )
    # the FL shank split by a massless link at mid-length (fixed joint), foot below it
    start, end = joint_block(text, "FL_foot_fixed")
    text = (text[:start] + '<link name="FL_shank_mid"/>\n  <joint name="FL_mid" type="fixed">'
            '<parent link="FL_shank"/><child link="FL_shank_mid"/><origin xyz="0 0 -0.05"/>'
            '</joint>\n  <joint name="FL_foot_fixed" type="fixed"><parent link="FL_shank_mid"/>'
            '<child link="FL_foot"/><origin xyz="0 0 -0.07"/></joint>' + text[end:])  # fmt: skip
    robot = load_robot(write_robot(tmp_path, text))
    assert robot.joint_names == robot0.joint_names
    placement = place(robot, load_terrain("flat"))
    for method in METHODS:
        np.testing.assert_allclose(
            solve(placement, method).forces_world, solutions0[method].forces_world,
            rtol=0, atol=1e-9,
        )  # fmt: skip


def test_package_uri_by_package_dirs_and_ros_package_path(tmp_path, monkeypatch, reference):
    _, _, solutions0 = reference
    package = tmp_path / "share" / "mypkg"
    (package / "urdf").mkdir(parents=True)
    (package / "meshes").mkdir()
    (package / "meshes" / "body.stl").write_text("solid x\nendsolid x\n")
    visual = ('<visual><geometry><mesh filename="package://mypkg/meshes/body.stl"/></geometry>'
              '</visual><visual><geometry><mesh filename="../meshes/body.stl" scale="0.001 '
              '0.001 0.001"/></geometry></visual></link>')  # fmt: skip
    text = URDF.replace("</inertial>\n  </link>", "</inertial>\n  " + visual, 1)
    (package / "urdf" / "robot.urdf").write_text(text)
    data = shipped("robots", "minipod")
    data.update(urdf="package://mypkg/urdf/robot.urdf", package_dirs=["share"])
    robot = load_robot(write_yaml(tmp_path / "robot.yaml", data))
    solution = solve(place(robot, load_terrain("flat")), "flexibility")
    np.testing.assert_allclose(
        solution.forces_world, solutions0["flexibility"].forces_world, rtol=0, atol=1e-9
    )
    search = package_search_dirs(["share"], tmp_path)
    meshes = urdf_meshes(package / "urdf" / "robot.urdf", search, "x")
    assert [m.path.resolve() for m in meshes] == [(package / "meshes" / "body.stl").resolve()] * 2
    assert meshes[1].scale == (0.001, 0.001, 0.001)
    # the same through ROS_PACKAGE_PATH, without package_dirs
    del data["package_dirs"]
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "share"))
    sub = tmp_path / "elsewhere"
    sub.mkdir()
    assert load_robot(write_yaml(sub / "robot.yaml", data)).mass == pytest.approx(robot.mass)


def test_unresolvable_package_uri_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    data = shipped("robots", "minipod")
    data.update(urdf="package://nopkg/urdf/robot.urdf", package_dirs=[f"d{k}" for k in range(9)])
    path = write_yaml(tmp_path / "robot.yaml", data)
    code, _, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and err.count("\n") == 1 and len(err) < 300, err
    assert "no package 'nopkg' in package_dirs (d0, d1 and 7 more)" in err
    with pytest.raises(DescriptionError, match="not found"):
        urdf_meshes(
            _with_missing_mesh(tmp_path), package_search_dirs([], tmp_path), "x", strict=True
        )


def _with_missing_mesh(tmp_path):
    path = tmp_path / "missing_mesh.urdf"
    path.write_text(URDF.replace("</inertial>\n  </link>", "</inertial>\n  <visual><geometry>"
                                 '<mesh filename="package://gone/m.stl"/></geometry></visual>'
                                 "</link>", 1))  # fmt: skip
    return path


def _place_with_first_foot_at(tmp_path, capsys, frame: str) -> tuple[int, str]:
    """``place`` the URDF minipod with its first foot's frame set to ``frame``: the exit code
    and stderr."""
    data = shipped("robots", "minipod")
    data["feet"][0]["frame"] = frame
    path = write_robot(tmp_path, URDF, feet=data["feet"])
    code, _, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    return code, err


def test_missing_foot_frame_lists_close_names(tmp_path, capsys):
    code, err = _place_with_first_foot_at(tmp_path, capsys, "FL_fot")
    assert code == 2 and err.count("\n") == 1 and len(err) < 300, err
    assert re.search(r"no frame 'FL_fot' .*close names: FL_foot", err)


def test_foot_on_the_base_is_refused(tmp_path, capsys):
    code, err = _place_with_first_foot_at(tmp_path, capsys, "base")
    assert code == 2 and err.count("\n") == 1 and len(err) < 300, err
    assert "frame 'base' is on the base, not at the end of a leg" in err
    code, err = _place_with_first_foot_at(tmp_path, capsys, "FR_shank")  # on FR's leg, like FR
    assert code == 2 and "on the same leg as foot" in err


def gait_sidecar() -> dict[str, object]:
    """The minipod's feet and legs renamed to the gait's LF, RF, LH, RH."""
    names = {"FL": "LF", "FR": "RF", "HL": "LH", "HR": "RH"}
    data = shipped("robots", "minipod")
    feet = [dict(f, name=names[f["name"]]) for f in data["feet"]]
    return {"feet": feet, "legs": [dict(leg, foot=names[leg["foot"]]) for leg in data["legs"]]}


def test_flipped_axes_batched_gait_equals_one_instant_at_a_time(tmp_path):
    """The batched gait kinematics turn about -e_k for a flipped axis: same normal forces and
    torques as Pinocchio one instant at a time, on wavy ground."""
    from legforce.gait.batch import batch_model

    robot = load_robot(
        write_robot(tmp_path, flipped_knees(URDF), stance=flipped_stance(), **gait_sidecar())
    )
    assert batch_model(robot) is not None
    params = GaitParameters(step_length=0.04, step_height=0.02, instants=8, cycles=1)
    wavy = load_terrain("wavy")
    batched = analyse_gait(robot, wavy, "wave", params, batched=True)
    single = analyse_gait(robot, wavy, "wave", params, batched=False)
    for a, b in zip(batched, single, strict=True):
        assert not a.flags and not b.flags
        for foot in a.normal:
            assert a.normal[foot] == pytest.approx(b.normal[foot], abs=1e-9)
        for joint in a.joint_torques:
            assert a.joint_torques[joint] == pytest.approx(b.joint_torques[joint], abs=1e-9)


def test_oblique_axes_torques_equal_rnea(tmp_path):
    """Abduction axes tilted off x (non-unit, oblique): the structure takes the axis as it is,
    every method balances the weight, and the torques are Pinocchio's RNEA."""
    text = URDF
    for leg in LEGS:
        text = edit_joint(text, f"{leg}_abduction", '<axis xyz="1 0 0"/>', '<axis xyz="2 0 0.6"/>')
    robot = load_robot(write_robot(tmp_path, text))
    placement = place(robot, load_terrain("slope-10deg"))
    structure = build_structure(placement)
    weight = robot.mass * 9.81
    axis = np.array([2.0, 0.0, 0.6]) / np.linalg.norm([2.0, 0.0, 0.6])
    for leg in structure.legs:
        segment = leg.segments[0]
        x = segment.axes[0]
        R = pin.Quaternion(placement.q[3:7]).toRotationMatrix()  # abduction: on the base
        expected = R @ axis - (R @ axis).dot(x) * x
        np.testing.assert_allclose(segment.y_axis, expected / np.linalg.norm(expected), atol=1e-12)
    for method in METHODS:
        solution = solve(placement, method, structure=structure)
        assert solution.residual.force_N < 1e-9 * weight
        rnea = rnea_torques(robot, solution, placement)
        tau = torques_vector(robot, solution)
        np.testing.assert_allclose(rnea[6:], tau, rtol=0, atol=1e-10 * max(1.0, np.abs(tau).max()))
    instants = analyse_gait(
        load_robot(write_robot(tmp_path, text, **gait_sidecar())),
        load_terrain("flat"),
        "wave",
        GaitParameters(step_length=0.04, step_height=0.02, instants=6, cycles=1),
    )
    assert all(i.placement is not None and i.residual < 1e-9 for i in instants)


@pytest.mark.parametrize(("terrain", "key"), [("slope-10deg", "radius"), ("wavy", "offset")])
def test_ball_feet_soles_on_the_terrain(tmp_path, terrain, key):
    """A ball foot (radius r at the frame origin) or a sole offset: the placement puts the
    sole, origin - r n, on the surface; the forces act there (torques by RNEA with the forces
    at the soles) and balance the weight."""
    r = 0.015
    data = shipped("robots", "minipod")
    feet = [dict(f, **{key: r}) for f in data["feet"]]
    robot = load_robot(write_robot(tmp_path, URDF, feet=feet))
    surface = load_terrain(terrain)
    placement = place(robot, surface)
    origins = robot.foot_positions(placement.q)
    for foot, origin in zip(placement.feet, origins, strict=True):
        query = surface.query(foot.position)
        assert abs(query.signed_distance) < 1e-9  # the sole on the terrain
        np.testing.assert_allclose(origin - foot.position, r * query.normal, rtol=0, atol=1e-9)
        assert surface.signed_distance(origin) == pytest.approx(r, abs=1e-9)
    weight = robot.mass * 9.81
    for method in METHODS:
        solution = solve(placement, method)
        assert solution.residual.force_N < 1e-9 * weight
        sole_rnea = _rnea_at(robot, solution, placement, [f.position for f in placement.feet])
        tau = torques_vector(robot, solution)
        np.testing.assert_allclose(sole_rnea[6:], tau, rtol=0, atol=1e-10 * np.abs(tau).max())
        assert np.abs(sole_rnea[:6]).max() < 1e-9 * weight
    # a swing foot lifted: its sole (not its origin) at the clearance
    lifted = place(robot, surface, support=["FL", "FR", "HL"], swing_clearance_m=0.02)
    swing = next(f for f in lifted.feet if f.name == "HR")
    assert surface.signed_distance(swing.position) >= 0.02 - 1e-9


def _rnea_at(robot, solution, placement, points) -> np.ndarray:
    """RNEA with each foot force applied at ``points`` (world), as :func:`rnea_torques`."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for foot, force in zip(solution.feet, solution.forces_world, strict=True):
        joint = model.frames[robot.foot(foot.name).frame_id].parentJoint
        point = points[robot.foot_names.index(foot.name)]
        fext[joint] += data.oMi[joint].actInv(pin.Force(force, np.cross(point, force)))
    zero = np.zeros(model.nv)
    return pin.rnea(model, data, placement.q, zero, zero, fext)


def test_radius_and_offset_together_refused(tmp_path, capsys):
    data = shipped("robots", "minipod")
    data["feet"][0].update(radius=0.01, offset=0.01)
    path = write_robot(tmp_path, URDF, feet=data["feet"])
    code, _, err = run_cli(capsys, "place", str(path), "--terrain", "flat")
    assert code == 2 and err.count("\n") == 1 and "either radius" in err


def test_ball_feet_gait_soles_on_the_terrain(tmp_path):
    """A wave gait on wavy ground with ball feet: every support sole on the surface."""
    sidecar = gait_sidecar()
    sidecar["feet"] = [dict(f, radius=0.015) for f in sidecar["feet"]]  # type: ignore[union-attr]
    robot = load_robot(write_robot(tmp_path, URDF, **sidecar))
    wavy = load_terrain("wavy")
    params = GaitParameters(step_length=0.04, step_height=0.02, instants=8, cycles=1)
    for instant in analyse_gait(robot, wavy, "wave", params):
        assert instant.placement is not None and not instant.flags and instant.residual < 1e-9
        for foot in instant.placement.support_contacts:
            assert abs(wavy.signed_distance(foot.position)) < 1e-9


def prismatic_shank_robot(tmp_path):
    """The minipod with a telescopic shank (a prismatic joint along the thigh) below each
    knee: 4-joint legs (also tests/test_joint_loads.py)."""
    text = URDF
    for leg in LEGS:
        start, end = joint_block(text, f"{leg}_foot_fixed")
        slide = (f'<link name="{leg}_tube"/>\n  <joint name="{leg}_slide" type="prismatic">'
                 f'<parent link="{leg}_shank"/><child link="{leg}_tube"/>'
                 '<origin xyz="0 0 -0.06"/><axis xyz="0 0 -1"/>'
                 '<limit lower="-0.03" upper="0.03" effort="50" velocity="1"/></joint>\n  '
                 f'<joint name="{leg}_foot_fixed" type="fixed"><parent link="{leg}_tube"/>'
                 f'<child link="{leg}_foot"/><origin xyz="0 0 -0.06"/></joint>')  # fmt: skip
        text = text[:start] + slide + text[end:]
    data = shipped("robots", "minipod")
    legs = [dict(leg, segments=[*leg["segments"], leg["segments"][-1]]) for leg in data["legs"]]
    return load_robot(write_robot(tmp_path, text, legs=legs))


def test_prismatic_shank_equilibrium_and_rnea(tmp_path):
    """A telescopic shank (prismatic joint along the thigh below each knee): a 4-joint leg
    whose prismatic joint carries a force; equilibrium and RNEA as for the revolute joints."""
    robot = prismatic_shank_robot(tmp_path)
    placement = place(robot, load_terrain("slope-10deg"))
    weight = robot.mass * 9.81
    for method in METHODS:
        solution = solve(placement, method)
        assert solution.residual.force_N < 1e-9 * weight
        tau = torques_vector(robot, solution)
        rnea = rnea_torques(robot, solution, placement)
        np.testing.assert_allclose(rnea[6:], tau, rtol=0, atol=1e-10 * np.abs(tau).max())
        assert abs(solution.joint_torques["FL_slide"]) > 1.0  # it carries the leg's load [N]


def test_export_urdf_keeps_flipped_and_continuous_axes(tmp_path):
    from legforce.robot.urdf import export_urdf

    text = flipped_knees(URDF)
    text = edit_joint(text, "HL_knee", 'type="revolute"', 'type="continuous"')
    robot = load_robot(write_robot(tmp_path, text, stance=flipped_stance()))
    model = pin.buildModelFromXML(export_urdf(robot), pin.JointModelFreeFlyer())
    assert [j.shortname() for j in model.joints] == [j.shortname() for j in robot.model.joints]
    q = robot.q_stance.copy()
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for foot in robot.feet:
        name = robot.model.frames[foot.frame_id].name
        np.testing.assert_allclose(
            data.oMf[model.getFrameId(name)].translation,
            robot.foot_positions(q)[robot.foot_names.index(foot.name)],
            rtol=0,
            atol=1e-12,
        )
