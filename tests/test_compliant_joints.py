"""Compliant inter-module joints: rotational springs between the modules of the platform.

The strongest checks are identities between independent computations: the flexibility method
(springs' complementary energy, distal sets from the description) against the displacement
method (Pinocchio Jacobians, generalised forces from the centre-of-mass Jacobian), and the
springs' moments against Pinocchio's RNEA joint torques. The FE check is in test_forces_fe.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml

from legforce import (
    DescriptionError,
    ExternalLoad,
    LegforceWarning,
    load_robot,
    load_terrain,
    place,
    solve,
)
from legforce import robot_from_dict as _robot_from_dict
from legforce.beams.stacked import stack_stances
from legforce.beams.structure import build_structure
from legforce.forces.batch import flexibility_many
from legforce.forces.flexibility import applied_spring_moments
from legforce.gait.batch import batch_model
from legforce.stance.contacts import contact_set
from legforce.stance.load import stance_load

#: a payload [N] at a point [m] off the quadruped's rear module centre line
PAYLOAD_N = np.array([0.0, 0.0, -20.0])


def compliant(name: str, stiffness: dict[str, float]):
    """Shipped robot ``name`` with the given inter-module joints made compliant [N m/rad]."""
    data = shipped("robots", name)
    for link in data["inter_module"]:
        for joint in link["joints"]:
            if joint["name"] in stiffness:
                joint["stiffness"] = stiffness[joint["name"]]
    return _robot_from_dict(data, source=f"{name}-compliant")


def roll_only(k_Nm_per_rad: float):
    """The quadruped with only its roll joint theta9 compliant."""
    return compliant("quadruped", {"theta9": k_Nm_per_rad})


def test_locked_robots_keep_the_rigid_platform():
    for name in ("hexapod", "quadruped", "minipod"):
        robot = load_robot(name)
        assert robot.joint_stiffness == {}
        placement = place(robot, load_terrain("wavy"))
        structure = build_structure(placement)
        assert structure.joints == () and all(leg.module is None for leg in structure.legs)
        assert structure.to_dict()["platform"] == "rigid" and "springs" not in structure.to_dict()
        load = stance_load(placement)
        assert load.parts == () and load.joint_force_Nm.shape == (0,)
        solution = solve(placement)
        assert "joint_rotations_rad" not in solution.diagnostics
        assert "module_loads" not in solution.to_dict()


def test_example_file_is_the_hexapod_with_springs():
    robot = load_robot("hexapod_compliant")
    assert robot.joint_stiffness == {
        "theta7": 40.0,
        "theta8": 40.0,
        "theta9": 20.0,
        "theta10": 40.0,
        "theta11": 40.0,
        "theta12": 20.0,
    }
    locked = shipped("robots", "hexapod")
    example = shipped("robots", "hexapod_compliant")
    for link in example["inter_module"]:
        for joint in link["joints"]:
            del joint["stiffness"]
    for key in ("name", "description", "provenance"):
        del locked[key], example[key]
    assert example == locked


CASES = [
    ("hexapod_compliant", "flat", (0.0, 0.0)),
    ("hexapod_compliant", "slope-10deg", (0.0, 0.0)),
    ("hexapod_compliant", "wavy", (0.3, -0.2)),
    ("hexapod_compliant", "rubble", (0.0, 0.0)),
    ("hexapod_compliant", "stairs", (0.7, 0.0)),
    ("quadruped-mixed", "saddle", (0.2, 0.1)),
]
#: support subsets: a tripod (one foot per module, 3 redundants) and five feet
SUPPORTS = {"tripod": ["RF", "LM", "RH"], "five": ["LF", "RF", "LM", "RH", "LH"]}


def case_robot(name: str):
    if name == "quadruped-mixed":  # yaw soft, pitch locked, roll stiff
        return compliant("quadruped", {"theta7": 5.0, "theta9": 300.0})
    return load_robot(name)


@pytest.mark.parametrize("with_payload", [False, True])
@pytest.mark.parametrize(("robot", "terrain", "at"), CASES)
def test_flexibility_equals_stiffness(robot, terrain, at, with_payload):
    placement = place(case_robot(robot), load_terrain(terrain), at_xy=at)
    centre = placement.robot.center_of_mass(placement.q)
    load = ExternalLoad(np.array([6.0, -4.0, -25.0]), centre + np.array([-0.3, 0.07, 0.1]))
    load = load if with_payload else None
    flexibility = solve(placement, "flexibility", load=load)
    stiffness = solve(placement, "stiffness", load=load)
    weight = flexibility.load.weight_N
    np.testing.assert_allclose(
        flexibility.forces_world, stiffness.forces_world, rtol=0, atol=1e-9 * weight
    )
    assert flexibility.residual.relative < 1e-12 and stiffness.residual.relative < 1e-12
    rot_f = flexibility.diagnostics["joint_rotations_rad"]
    rot_s = stiffness.diagnostics["joint_rotations_rad"]
    assert list(rot_f) == list(rot_s) == list(placement.robot.joint_stiffness)
    for name, k in placement.robot.joint_stiffness.items():
        # moment k phi [N m] equal to 1e-9 W times a 1 m arm
        assert abs(k * rot_f[name] - k * rot_s[name]) < 1e-9 * weight


@pytest.mark.parametrize("support", list(SUPPORTS))
@pytest.mark.parametrize("terrain", ["flat", "rubble"])
def test_flexibility_equals_stiffness_on_support_subsets(support, terrain):
    """On a tripod each module stands on one leg and the 20-40 N m/rad springs turn about
    0.1 rad: beyond the small-rotation hypothesis, so ``solve`` warns; the linear model's two
    methods must agree all the same."""
    placement = place(
        load_robot("hexapod_compliant"), load_terrain(terrain), support=SUPPORTS[support]
    )
    if support == "tripod":
        with pytest.warns(LegforceWarning, match="beyond the small-rotation hypothesis"):
            flexibility = solve(placement, "flexibility")
        with pytest.warns(LegforceWarning, match="stiffness: inter-module springs turn"):
            stiffness = solve(placement, "stiffness")
    else:  # no warning (warnings are errors in the tests)
        flexibility = solve(placement, "flexibility")
        stiffness = solve(placement, "stiffness")
    weight = flexibility.load.weight_N
    np.testing.assert_allclose(
        flexibility.forces_world, stiffness.forces_world, rtol=0, atol=1e-9 * weight
    )
    assert flexibility.residual.relative < 1e-12 and stiffness.residual.relative < 1e-12


@pytest.mark.parametrize(("robot", "terrain", "at"), CASES[3:5])
def test_spring_moments_are_pinocchio_joint_torques(robot, terrain, at):
    """RNEA's torque at a compliant joint (g(q) - J^T f, Pinocchio) is the spring's -k phi.

    Without payload: ``solve``'s joint torques count the weight and the foot forces only."""
    placement = place(case_robot(robot), load_terrain(terrain), at_xy=at)
    solution = solve(placement, "flexibility")
    rotations = solution.diagnostics["joint_rotations_rad"]
    for name, k in placement.robot.joint_stiffness.items():
        assert solution.joint_torques[name] == pytest.approx(
            -k * rotations[name], abs=1e-9 * solution.load.weight_N
        )
    assert any(abs(k * rotations[n]) > 1e-3 for n, k in placement.robot.joint_stiffness.items())


def test_module_loads_add_up_and_match_pinocchio_generalised_forces():
    robot = load_robot("hexapod_compliant")
    placement = place(robot, load_terrain("wavy"), at_xy=(0.3, -0.2))
    payload = ExternalLoad(np.array([3.0, 1.0, -15.0]), np.array([0.0, 0.0, 0.3]), module="M2")
    load = stance_load(placement, payload)
    assert [p.module for p in load.parts] == ["M1", "M2", "M3", "M2"]
    total = sum(p.force for p in load.parts)
    moment = sum(p.moment_about(load.reference) for p in load.parts)
    np.testing.assert_allclose(total, load.force, rtol=0, atol=1e-12 * load.weight_N)
    np.testing.assert_allclose(moment, load.moment, rtol=0, atol=1e-12 * load.weight_N)
    # the description's distal sets + module weights vs Pinocchio's centre-of-mass Jacobian
    structure = build_structure(placement)
    np.testing.assert_allclose(
        applied_spring_moments(structure, load),
        load.joint_force_Nm,
        rtol=0,
        atol=1e-12 * load.weight_N * 1.0,  # [N m]: the weight times a 1 m lever
    )


def test_external_load_goes_to_the_nearest_module_unless_named():
    placement = place(load_robot("hexapod_compliant"), load_terrain("flat"))
    rear = placement.robot.model.getFrameId("M3")
    data = placement.robot.model.createData()
    import pinocchio as pin

    pin.framesForwardKinematics(placement.robot.model, data, placement.q)
    point = data.oMf[rear].translation + np.array([0.02, 0.05, 0.1])
    assert stance_load(placement, ExternalLoad(PAYLOAD_N, point)).parts[-1].module == "M3"
    named = ExternalLoad(PAYLOAD_N, point, module="M1")
    assert stance_load(placement, named).parts[-1].module == "M1"
    with pytest.raises(Exception, match="no module 'M9'"):
        stance_load(placement, ExternalLoad(PAYLOAD_N, point, module="M9"))


def test_very_stiff_springs_converge_to_the_locked_forces():
    terrain = load_terrain("stairs")
    locked = solve(place(load_robot("hexapod"), terrain, at_xy=(0.7, 0.0)))
    names = ("theta7", "theta8", "theta9", "theta10", "theta11", "theta12")
    gaps = []
    for k in (1e7, 1e8, 1e9):
        robot = compliant("hexapod", dict.fromkeys(names, k))
        forces = solve(place(robot, terrain, at_xy=(0.7, 0.0))).forces_world
        gaps.append(np.abs(forces - locked.forces_world).max() / locked.load.weight_N)
    assert gaps[-1] < 1e-6
    # first-order convergence in 1/k: each tenfold stiffer spring, a tenfold smaller gap
    assert 8.0 < gaps[0] / gaps[1] < 12.0 and 8.0 < gaps[1] / gaps[2] < 12.0


def test_soft_roll_joint_keeps_the_symmetric_stance_at_quarter_weight():
    for k in (1e9, 10.0, 1e-6):
        solution = solve(place(roll_only(k), load_terrain("flat")))
        weight = solution.load.weight_N
        np.testing.assert_allclose([f.N for f in solution.feet], weight / 4, atol=1e-9 * weight)
        # the spring's moment vanishes by symmetry: compare it with the weight times the
        # stance's half-width, not the rotation with an absolute number (at k = 1e-6 N m/rad
        # a rounding-sized moment of 1e-15 N m turns the joint by 1e-9 rad)
        phi = solution.diagnostics["joint_rotations_rad"]["theta9"]
        half_width = np.ptp([f.point[1] for f in solution.feet]) / 2
        assert abs(k * phi) < 1e-12 * weight * half_width


def lateral_payload(placement) -> tuple[ExternalLoad, float]:
    """A 20 N payload on the rear module, ``e`` = 0.08 m left of its centre line."""
    model, data = placement.robot.model, placement.robot.model.createData()
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, placement.q)
    centre = data.oMf[model.getFrameId("M2")].translation
    return ExternalLoad(PAYLOAD_N, centre + np.array([0.0, 0.08, 0.1]), module="M2"), 0.08


def left_minus_right(solution, left: str, right: str) -> float:
    normal = {f.name: f.N for f in solution.feet}
    return normal[left] - normal[right]


def test_soft_roll_joint_moves_the_payload_roll_moment_to_the_rear_legs():
    """Hand calculation, vertical forces: a payload P at lateral offset e on the rear module
    puts a roll moment P e on the platform; on flat ground (all feet at one height, lateral
    forces summing to zero) the feet's normal forces balance it exactly,
    ``(dN_front + dN_rear) w / 2 = P e`` with dN a pair's left-right difference and w the track
    width. On the rigid platform the front and rear pairs (identical, one a translate of the
    other) share it equally, dN = P e / w each. With a soft roll joint the front module cannot
    take roll moment through the joint: dN_rear -> 2 P e / w and dN_front -> 0, except that the
    lateral foot forces, acting below the roll axis, now differ between the pairs and shift
    some 5 % (rear) and 10 % (front) of P e / w; the exact statement (module 1's feet exert no
    moment about the joint axis) is checked to 1e-9 W."""
    differences = []
    for k in (None, 1e3, 10.0, 1e-6):
        robot = load_robot("quadruped") if k is None else roll_only(k)
        placement = place(robot, load_terrain("flat"))
        payload, offset_m = lateral_payload(placement)
        solution = solve(placement, load=payload)
        weight = solution.load.weight_N
        feet = {f.name: f.point for f in solution.feet}
        track_m = feet["LH"][1] - feet["RH"][1]
        pe_over_w = abs(PAYLOAD_N[2]) * offset_m / track_m  # [N]
        front = left_minus_right(solution, "LF", "RF")
        rear = left_minus_right(solution, "LH", "RH")
        differences.append((front, rear))
        assert front + rear == pytest.approx(2 * pe_over_w, abs=1e-9 * weight)
        if k is None:
            assert front == pytest.approx(pe_over_w, abs=1e-9 * weight)
            assert rear == pytest.approx(pe_over_w, abs=1e-9 * weight)
        if k == 1e-6:
            assert rear == pytest.approx(2 * pe_over_w, rel=0.06)
            assert abs(front) < 0.12 * pe_over_w
            joint = build_structure(placement).joints[0]
            moment = sum(
                np.cross(f.point - joint.origin, f.force) @ joint.axis
                for f in solution.feet
                if f.name in ("LF", "RF")
            )
            assert abs(moment) < 1e-9 * weight
    rears = [r for _, r in differences]
    fronts = [f for f, _ in differences]
    assert rears == sorted(rears) and fronts == sorted(fronts, reverse=True)


def test_batch_refuses_and_falls_back_for_compliant_joints():
    robot = load_robot("hexapod_compliant")
    placements = [place(robot, load_terrain("wavy"), at_xy=(x, 0.0)) for x in (0.0, 0.2)]
    items = [(contact_set(p), stance_load(p), build_structure(p)) for p in placements]
    with pytest.raises(Exception, match="rigid platform only"):
        stack_stances(items)
    forces = flexibility_many(placements)
    for placement, f in zip(placements, forces, strict=True):
        one = solve(placement)
        np.testing.assert_allclose(f, one.forces_world, rtol=0, atol=1e-12 * one.load.weight_N)
    assert batch_model(robot) is None and batch_model(load_robot("hexapod")) is not None


@pytest.mark.parametrize("value", [-5.0, 0.0, float("inf"), "stiff"])
def test_bad_stiffness_names_its_key_path(value):
    data = shipped("robots", "quadruped")
    data["inter_module"][0]["joints"][2]["stiffness"] = value
    with pytest.raises(DescriptionError) as info:
        _robot_from_dict(data, source="robot.yaml")
    assert str(info.value).startswith("robot.yaml: inter_module[0].joints[2].stiffness: ")


def test_stiffness_is_only_for_inter_module_joints():
    data = shipped("robots", "quadruped")
    data["legs"][0]["joints"][1]["stiffness"] = 10.0
    with pytest.raises(DescriptionError, match=r"legs\[0\]\.joints\[1\]\.stiffness: unknown key"):
        _robot_from_dict(data, source="robot.yaml")


def test_cli_negative_stiffness_exit_2_with_key_path(tmp_path, capsys):
    data = shipped("robots", "quadruped")
    data["inter_module"][0]["joints"][0]["stiffness"] = -40.0
    path = write_yaml(tmp_path / "bad.yaml", data)
    code, out, err = run_cli(capsys, "solve", str(path), "--terrain", "flat")
    assert code == 2 and out == ""
    assert "inter_module[0].joints[0].stiffness" in err and "Traceback" not in err


def test_schema_exports_the_stiffness(capsys):
    import json

    code, out, _ = run_cli(capsys, "schema", "robot")
    assert code == 0
    definitions = json.loads(out)["$defs"]
    field = definitions["InterModuleJointSpec"]["properties"]["stiffness"]
    assert "N m/rad" in field["description"]


def test_cli_warns_in_one_line_beyond_small_rotations(capsys):
    import re
    import warnings

    from legforce.core.constants import SMALL_ROTATION_RAD

    with warnings.catch_warnings():
        warnings.simplefilter("always", LegforceWarning)
        code, out, err = run_cli(
            capsys, "solve", "hexapod_compliant", "--terrain", "flat", "--support", "RF,LM,RH"
        )
    assert code == 0 and "theta8" in out and "rotation [mrad]" in out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("legforce solve: warning: flexibility:")
    rotation = float(re.search(r"theta8 ([+-]\d\.\d{3}) rad", lines[0]).group(1))
    assert abs(rotation) > SMALL_ROTATION_RAD
