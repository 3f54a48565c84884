"""Joint loads (issue 22.4): what every joint transmits, split into axial, radial, tilting and
torque, against three independent references:

* Pinocchio's RNEA at rest with the foot forces (and the payload) as external forces: its
  ``data.f[j]``, the spatial force through joint ``j`` in the joint frame, split here with
  cross products (``|a x F|``), not legforce's projections;
* a closed form of the hexapod standing on flat ground (the foot force and the link weights at
  the links' midpoints, from the description's masses and the structure's joint origins);
* the independent FE frame (tests/fe_frame.py): its member end forces at each joint, for
  massless legs (the FE frame puts the whole weight on the platform);

and ``torque_Nm`` against the ``joint_torques`` already reported (from Jacobians), the JSON and
the report, and the gait's envelope against the largest load over the per-instant solves.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from fe_frame import solve_stance
from helpers import run_cli
from test_urdf_any import URDF, prismatic_shank_robot, write_robot

from legforce import ExternalLoad, load_robot, load_terrain, place, solve
from legforce.beams.structure import build_structure
from legforce.core.library import data_package_available, list_library
from legforce.gait import GaitParameters, analyse_gait, gait_joint_load_envelope
from legforce.robot.joint_loads import (
    PARTS,
    JointLoads,
    joint_load_envelope,
    joint_loads,
    transmitted_wrenches,
)
from legforce.robot.joints import joint_motion
from legforce.robot.platform import load_joint
from legforce.stance.contacts import contact_set

#: rounding allowed, relative to the stance's force (weight plus payload) and moment scales
REL = 1e-12

STANCES = [  # robot, terrain, where, payload (force, point[, moment]) or None
    ("hexapod", "slope-10deg", (0.0, 0.0), ((8.0, -3.0, -25.0), (-0.2, 0.05, 0.25), (1, -2, 0.5))),
    ("hexapod", "stairs", (0.7, 0.0), None),
    ("quadruped", "wavy", (0.2, 0.1), ((0.0, 0.0, -30.0), (-0.1, 0.0, 0.2))),
    ("minipod", "flat", (0.0, 0.0), ((5.0, 2.0, -20.0), (0.05, 0.0, 0.25), (0, 0.8, -0.3))),
    ("minipod", "bowl", (0.5, 0.0), None),
    ("hexapod_compliant", "rubble", (0.0, 0.0), ((0.0, 0.0, -40.0), (-0.35, 0.0, 0.1))),
]


def solved(robot_name, terrain_name, at, payload, method="flexibility"):
    robot = load_robot(robot_name)
    placement = place(robot, load_terrain(terrain_name), at_xy=at)
    load = None if payload is None else ExternalLoad(*(np.array(v, dtype=float) for v in payload))
    return robot, placement, load, solve(placement, method, load=load)


def scales(robot, placement, load) -> tuple[float, float]:
    """Force [N] and moment [N m] scales: weight plus payload, times the largest distance of a
    foot or the payload from a joint origin."""
    force = robot.mass * np.linalg.norm(placement.surface.gravity)
    points = [c.position for c in placement.support_contacts]
    if load is not None:
        force += float(np.linalg.norm(load.force))
        points.append(load.point)
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, placement.q)
    origins = np.array([data.oMi[j].translation for j in range(2, model.njoints)])
    arm = max(np.linalg.norm(origins - p, axis=1).max() for p in points)
    return force, force * arm


def rnea_transmitted(robot, placement, solution, load) -> list[pin.Force]:
    """``data.f[j]`` of RNEA at rest (v = a = 0), gravity the terrain's, the foot forces at the
    soles and the payload on its body as external forces: joint ``j``'s force on its child,
    joint frame, for every actuated joint."""
    model = pin.Model(robot.model)
    model.gravity = pin.Motion(np.r_[placement.surface.gravity, 0.0, 0.0, 0.0])
    data = model.createData()
    q = placement.q
    pin.framesForwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    contacts = contact_set(placement)
    for name, force, point in zip(
        contacts.names, solution.forces_world, contacts.points, strict=True
    ):
        joint = model.frames[robot.foot(name).frame_id].parentJoint
        fext[joint] += data.oMi[joint].actInv(pin.Force(force, np.cross(point, force)))
    if load is not None:
        joint = load_joint(robot, q, load.point, load.module)
        world = pin.Force(load.force, np.cross(load.point, load.force) + load.moment)
        fext[joint] += data.oMi[joint].actInv(world)
    zero = np.zeros(model.nv)
    pin.rnea(model, data, q, zero, zero, fext)
    return [pin.Force(data.f[j]) for j in range(2, model.njoints)]


@pytest.mark.parametrize(("robot_name", "terrain", "at", "payload"), STANCES)
def test_torque_equals_the_reported_joint_torque(robot_name, terrain, at, payload):
    for method in ("flexibility", "qp"):
        robot, _, _, solution = solved(robot_name, terrain, at, payload, method)
        loads = solution.joint_loads
        assert loads.joints == tuple(solution.joint_torques) == robot.joint_names
        tau = np.array(list(solution.joint_torques.values()))
        assert np.abs(tau).max() > 0.1  # a loaded stance
        for load_, value in zip(loads, tau, strict=True):
            assert load_.kind == "revolute"
            assert load_.torque_Nm == pytest.approx(value, abs=REL * np.abs(tau).max())
            assert load_.actuator == load_.torque_Nm


@pytest.mark.parametrize(("robot_name", "terrain", "at", "payload"), STANCES)
def test_every_part_equals_rnea_transmitted_force(robot_name, terrain, at, payload):
    robot, placement, load, solution = solved(robot_name, terrain, at, payload)
    force_scale, moment_scale = scales(robot, placement, load)
    reference = rnea_transmitted(robot, placement, solution, load)
    for name, got, spatial in zip(robot.joint_names, solution.joint_loads, reference, strict=True):
        axis = joint_motion(robot.model, robot.model.getJointId(name))[1]
        force, moment = spatial.linear, spatial.angular
        assert got.axial_N == pytest.approx(axis @ force, abs=REL * force_scale)
        assert got.radial_N == pytest.approx(np.linalg.norm(np.cross(axis, force)),
                                             abs=REL * force_scale)  # fmt: skip
        assert got.tilting_Nm == pytest.approx(np.linalg.norm(np.cross(axis, moment)),
                                               abs=REL * moment_scale)  # fmt: skip
        assert got.torque_Nm == pytest.approx(axis @ moment, abs=REL * moment_scale)


@pytest.mark.skipif(
    not data_package_available("example-robot-data"),
    reason="example-robot-data is not installed (pip install legforce[robots])",
)
@pytest.mark.parametrize("name", list_library())
def test_library_robots_equal_rnea_and_their_torques(name):
    """Every library robot (URDFs of example-robot-data) on the slope with a payload."""
    with pytest.warns(UserWarning, match="estimate"):  # estimated leg sections, said once
        robot = load_robot(name)
    placement = place(robot, load_terrain("slope-10deg"))
    load = ExternalLoad(
        np.array([3.0, -2.0, -20.0]), placement.base_position + np.array([0.05, 0, 0.1])
    )
    solution = solve(placement, "qp", load=load)
    force_scale, moment_scale = scales(robot, placement, load)
    tau = np.array(list(solution.joint_torques.values()))
    reference = rnea_transmitted(robot, placement, solution, load)
    for name_, got, spatial, value in zip(
        robot.joint_names, solution.joint_loads, reference, tau, strict=True
    ):
        assert got.actuator == pytest.approx(value, abs=REL * np.abs(tau).max())
        axis = joint_motion(robot.model, robot.model.getJointId(name_))[1]
        assert got.axial_N == pytest.approx(axis @ spatial.linear, abs=REL * force_scale)
        assert got.tilting_Nm == pytest.approx(np.linalg.norm(np.cross(axis, spatial.angular)),
                                               abs=REL * moment_scale)  # fmt: skip


def test_hexapod_on_flat_ground_closed_form(hexapod, flat):
    """Each leg joint holds the foot force at the foot and the weights of the links beyond it
    (0.15, 0.30, 0.25 kg, hexapod.yaml) at their midpoints; the hip axis is vertical, the knee
    and ankle axes normal to the leg's vertical plane."""
    placement = place(hexapod, flat)
    solution = solve(placement)
    masses = (0.15, 0.30, 0.25)
    gravity = np.array([0.0, 0.0, -9.81])
    weight = hexapod.mass * 9.81
    loads = solution.joint_loads
    contacts = contact_set(placement)
    _, _, _, axes = transmitted_wrenches(
        hexapod, placement.q, contacts.names, solution.forces_world, contacts.points, gravity
    )
    index = {name: k for k, name in enumerate(hexapod.joint_names)}
    for leg in build_structure(placement).to_dict()["legs"]:
        points = [np.array(s["start"]) for s in leg["segments"]] + [np.array(leg["foot_point"])]
        foot = solution.forces_world_by_foot[leg["foot"]]
        outward = points[1] - points[0]
        outward /= np.linalg.norm(outward)
        assert abs(outward[2]) < 1e-12  # the coxa is level
        normal = np.cross([0.0, 0.0, 1.0], outward)
        for d, joint in enumerate(hexapod.foot(leg["foot"]).leg_joints):
            o = points[d]
            force = -(foot + sum(masses[d:]) * gravity)
            moment = -np.cross(points[3] - o, foot)
            for s in range(d, 3):
                moment -= np.cross(0.5 * (points[s] + points[s + 1]) - o, masses[s] * gravity)
            axis = np.array([0.0, 0.0, 1.0]) if d == 0 else normal
            sign = np.sign(axes[index[joint]] @ axis)  # the joint axis' sense
            np.testing.assert_allclose(axes[index[joint]], sign * axis, rtol=0, atol=1e-12)
            got = loads[joint]
            axial, torque = sign * axis @ force, sign * axis @ moment
            assert got.axial_N == pytest.approx(axial, abs=1e-9 * weight)
            assert got.radial_N == pytest.approx(np.linalg.norm(np.cross(axis, force)),
                                                 abs=1e-9 * weight)  # fmt: skip
            assert got.tilting_Nm == pytest.approx(np.linalg.norm(np.cross(axis, moment)),
                                                   abs=1e-9 * weight)  # fmt: skip
            assert got.torque_Nm == pytest.approx(torque, abs=1e-9 * weight)
        hip = loads[hexapod.foot(leg["foot"]).leg_joints[0]]
        # the hip's axial load: the foot's vertical force (W/6 by symmetry) less the leg's
        # weight (0.7 kg); the radial load the foot's horizontal force
        assert foot[2] == pytest.approx(weight / 6, abs=1e-9 * weight)
        assert hip.axial_N == pytest.approx(-(weight / 6 - 0.7 * 9.81), abs=1e-9 * weight)
        assert hip.radial_N == pytest.approx(np.hypot(foot[0], foot[1]), abs=1e-9 * weight)
        # the README's figures (Joint loads)
        assert (round(hip.axial_N, 3), round(hip.radial_N, 3)) == (-14.715, 8.021)


@pytest.mark.parametrize(
    ("robot_name", "terrain", "at", "payload"),
    [STANCES[0], STANCES[2], STANCES[4], ("hexapod", "wavy", (0.3, -0.2), None)],
)
def test_massless_legs_equal_the_fe_frame_member_end_forces(robot_name, terrain, at, payload):
    """The FE frame's legs carry only their foot reactions (the weight is on its platform):
    joint loads without gravity equal its member end forces at each joint's origin (the
    first node of the segment starting there), to the FE's agreement on the foot forces."""
    robot, placement, _, solution = solved(robot_name, terrain, at, payload)
    structure = json.loads(json.dumps(build_structure(placement).to_dict()))
    fe = solve_stance(structure, {"point": solution.load.reference.tolist(),
                                  "force": solution.load.force.tolist(),
                                  "moment": solution.load.moment.tolist()})  # fmt: skip
    contacts = contact_set(placement)
    zero_g = np.zeros(3)
    force, moment, origins, axes = transmitted_wrenches(
        robot, placement.q, contacts.names, solution.forces_world, contacts.points, zero_g
    )
    massless = joint_loads(
        robot, placement.q, contacts.names, solution.forces_world, contacts.points, zero_g
    )
    weight = solution.load.weight_N
    index = {name: k for k, name in enumerate(robot.joint_names)}
    checked = 0
    for leg in structure["legs"]:
        joints = robot.foot(leg["foot"]).leg_joints
        for seg, joint, ends in zip(leg["segments"], joints, fe["member_end_forces"][leg["foot"]],
                                    strict=True):  # fmt: skip
            k = index[joint]
            np.testing.assert_allclose(origins[k], seg["start"], rtol=0, atol=1e-12)
            arm = np.linalg.norm(np.array(leg["foot_point"]) - origins[k])
            ends = np.array(ends)
            np.testing.assert_allclose(force[k], ends[:3], rtol=0, atol=1e-6 * weight)
            np.testing.assert_allclose(moment[k], ends[3:6], rtol=0, atol=1e-6 * weight * arm)
            a = axes[k]
            got = massless[joint]
            assert got.axial_N == pytest.approx(a @ ends[:3], abs=1e-6 * weight)
            assert got.radial_N == pytest.approx(np.linalg.norm(np.cross(a, ends[:3])),
                                                 abs=1e-6 * weight)  # fmt: skip
            assert got.tilting_Nm == pytest.approx(np.linalg.norm(np.cross(a, ends[3:6])),
                                                   abs=1e-6 * weight * arm)  # fmt: skip
            assert got.torque_Nm == pytest.approx(a @ ends[3:6], abs=1e-6 * weight * arm)
            checked += 1
    assert checked == 3 * len(structure["legs"])


def test_prismatic_joint_actuator_holds_the_axial_force(tmp_path):
    robot = prismatic_shank_robot(tmp_path)
    placement = place(robot, load_terrain("slope-10deg"))
    solution = solve(placement)
    force_scale, moment_scale = scales(robot, placement, None)
    reference = rnea_transmitted(robot, placement, solution, None)
    for k, got in enumerate(solution.joint_loads):
        tau = solution.joint_torques[got.joint]
        assert got.actuator == pytest.approx(tau, abs=REL * force_scale)
        if not got.joint.endswith("_slide"):
            assert got.kind == "revolute"
            continue
        assert got.kind == "prismatic" and got.actuator == got.axial_N
        assert abs(got.axial_N) > 1.0  # it carries the leg's load [N]
        axis = joint_motion(robot.model, robot.model.getJointId(got.joint))[1]
        spatial = reference[k]
        assert got.axial_N == pytest.approx(axis @ spatial.linear, abs=REL * force_scale)
        # the guide's twisting moment about the axis [N m], not the actuator's force
        assert got.torque_Nm == pytest.approx(axis @ spatial.angular, abs=REL * moment_scale)
        assert got.tilting_Nm == pytest.approx(np.linalg.norm(np.cross(axis, spatial.angular)),
                                               abs=REL * moment_scale)  # fmt: skip


def test_a_joint_without_one_axis_has_null_parts(tmp_path):
    """A URDF planar joint (3 degrees of freedom) on the base: kind ``other``, parts null."""
    head = ('<link name="head"><inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" '
            'ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link><joint name="neck" '
            'type="planar"><parent link="base"/><child link="head"/><origin xyz="0.1 0 0.05"/>'
            '<axis xyz="0 0 1"/></joint>')  # fmt: skip
    text = URDF.replace("</robot>", head + "</robot>")
    robot = load_robot(write_robot(tmp_path, text))
    solution = solve(place(robot, load_terrain("flat")))
    neck = solution.joint_loads["neck"]
    assert neck.kind == "other"
    assert neck.to_dict() == {"joint": "neck", "kind": "other", "axial_N": None,
                              "radial_N": None, "tilting_Nm": None, "torque_Nm": None}  # fmt: skip
    assert all(v is not None for e in solution.joint_loads.to_list() if e["joint"] != "neck"
               for v in e.values())  # fmt: skip


def test_solve_json_joint_loads(capsys):
    argv = ("solve", "hexapod", "--terrain", "flat", "--load", "0,0,-50@-0.35,0,0.1", "--json")
    code, out, err = run_cli(capsys, *argv)
    assert code == 0, err
    doc = json.loads(out)
    entries = doc["joint_loads"]
    assert [e["joint"] for e in entries] == list(doc["joint_torques"])
    scale = max(abs(v) for v in doc["joint_torques"].values())
    for e in entries:
        assert set(e) == {"joint", "kind", "axial_N", "radial_N", "tilting_Nm", "torque_Nm"}
        assert e["kind"] == "revolute"
        assert all(isinstance(e[p], float) and np.isfinite(e[p]) for p in PARTS)
        assert e["radial_N"] >= 0.0 and e["tilting_Nm"] >= 0.0
        assert e["torque_Nm"] == pytest.approx(doc["joint_torques"][e["joint"]], abs=REL * scale)
    # theta10, between modules M2 and M3, holds M3 (3.0 kg platform, two 0.7 kg legs), the
    # payload on M3 (50 N down) and the feet LH and RH (hexapod.yaml)
    feet = {f["name"]: np.array(f["force"]) for f in doc["feet"]}
    held = feet["LH"] + feet["RH"] + np.array([0.0, 0.0, -9.81 * 4.4 - 50.0])
    rear = next(e for e in entries if e["joint"] == "theta10")
    assert np.hypot(rear["axial_N"], rear["radial_N"]) == pytest.approx(
        np.linalg.norm(held), abs=1e-9 * doc["weight"]
    )
    assert np.linalg.norm(held) > 1.0


def test_report_has_the_joint_load_table(tmp_path, capsys):
    code, _, err = run_cli(capsys, "report", "hexapod", "--terrain", "slope-10deg",
                           "-o", str(tmp_path / "r"))  # fmt: skip
    assert code == 0, err
    text = (tmp_path / "r" / "report.md").read_text()
    header = "| joint | kind | axial [N] | radial [N] | tilting [N m] | torque [N m] |"
    assert header in text
    lines = text.splitlines()
    rows = lines[lines.index(header) + 2 : lines.index(header) + 2 + 24]
    solution = solve(place(load_robot("hexapod"), load_terrain("slope-10deg")))
    for row, load_ in zip(rows, solution.joint_loads, strict=True):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[:2] == [load_.joint, load_.kind]
        values = [load_.axial_N, load_.radial_N, load_.tilting_Nm, load_.torque_Nm]
        np.testing.assert_allclose([float(c) for c in cells[2:]], values, rtol=0, atol=5e-5)
        assert "-0.0000" not in cells


def per_instant_maxima(instants, method="flexibility"):
    """(J, 4) largest |part| over the instants, each instant solved again on its own."""
    rows = []
    for i in instants:
        if i.failure:
            continue
        rows.append(solve(i.placement, method).joint_loads.parts)
    return np.abs(np.array(rows)).max(axis=0)


@pytest.mark.parametrize(
    ("robot_name", "terrain", "gait", "batched"),
    [
        ("hexapod", "wavy", "tripod", True),
        ("quadruped", "flat", "wave", True),
        ("minipod", "slope-10deg", "wave", False),
    ],
)
def test_gait_envelope_is_the_largest_load_of_the_instants(robot_name, terrain, gait, batched):
    robot = load_robot(robot_name)
    surface = load_terrain(terrain)
    instants = analyse_gait(robot, surface, gait, GaitParameters(instants=12), batched=batched)
    envelope = gait_joint_load_envelope(instants)
    assert [e.joint for e in envelope] == list(robot.joint_names)
    maxima = per_instant_maxima(instants)
    weight = robot.mass * 9.81
    for e, row in zip(envelope, maxima, strict=True):
        for p, part in enumerate(PARTS):
            peak, value, time, k = e.peaks[part]
            tol = 1e-9 * weight  # the batch agrees with the one-instant path to 1e-9
            assert peak == pytest.approx(row[p], abs=tol), (e.joint, part)
            assert instants[k].time == time and peak == abs(value)
            assert getattr(instants[k].joint_loads[e.joint], part) == value
    for i in instants:  # each instant's torque part is its joint torque
        scale = max(abs(v) for v in i.joint_torques.values())
        for load_ in i.joint_loads:
            assert load_.torque_Nm == pytest.approx(i.joint_torques[load_.joint],
                                                    abs=REL * scale)  # fmt: skip


def test_envelope_rules():
    """The first instant of equals, NaN never a peak, failed instants skipped, one joint list."""
    kinds = ("revolute", "prismatic")
    loads = [
        JointLoads(("a", "b"), kinds, np.array([[1.0, 2, 3, -4], [0, 0, 0, 0]])),
        JointLoads(),  # a failed instant
        JointLoads(("a", "b"), kinds, np.array([[-1.0, 5, np.nan, 4], [np.nan, 1, 1, 1]])),
    ]
    envelope = joint_load_envelope([0.0, 0.5, 1.0], loads)
    a, b = (e.to_dict() for e in envelope)
    assert a["axial_N"] == {"max_abs": 1.0, "value": 1.0, "time": 0.0, "instant": 0}
    assert a["radial_N"] == {"max_abs": 5.0, "value": 5.0, "time": 1.0, "instant": 2}
    assert a["tilting_Nm"]["instant"] == 0 and a["torque_Nm"]["value"] == -4.0
    assert b["kind"] == "prismatic" and b["axial_N"]["instant"] == 0
    assert joint_load_envelope([0.0], [JointLoads()]) == []
    with pytest.raises(ValueError, match="other joints"):
        joint_load_envelope(
            [0.0, 1.0], [loads[0], JointLoads(("b", "a"), loads[0].kinds, loads[0].parts)]
        )


def test_gait_json_carries_the_envelope(tmp_path, capsys):
    out = tmp_path / "g"
    code, _, err = run_cli(capsys, "gait", "hexapod", "--terrain", "flat", "--gait", "tripod",
                           "--instants", "8", "-o", str(out))  # fmt: skip
    assert code == 0, err
    doc = json.loads((out / "gait.json").read_text())
    envelope = doc["joint_load_envelope"]
    assert [e["joint"] for e in envelope] == doc["robot"]["joints"]
    for e in envelope:
        assert set(e) == {"joint", "kind", *PARTS}
        for part in PARTS:
            peak = e[part]
            row = doc["instants"][peak["instant"]]
            assert row["time"] == peak["time"] and peak["max_abs"] == abs(peak["value"])
            if part == "torque_Nm":
                assert peak["value"] == pytest.approx(
                    row["joint_torques"][e["joint"]], abs=1e-12 * peak["max_abs"] + 1e-15
                )
                largest = max(abs(r["joint_torques"][e["joint"]]) for r in doc["instants"])
                assert peak["max_abs"] == pytest.approx(largest, rel=1e-12)
