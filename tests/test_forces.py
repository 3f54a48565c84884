"""Foot-force distribution: closed forms, identities between methods, invariances, bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers import shipped
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import (
    InfeasibleError,
    InputError,
    MechanismError,
    SingularFlexibilityError,
    load_robot,
    load_terrain,
    place,
    place_on_terrain,
    robot_from_dict,
)
from legforce.beams.structure import LegStructure, Segment, StanceStructure, build_structure
from legforce.forces import ContactSet, ExternalLoad, QpOptions, solve, solve_contacts, stance_load
from legforce.stance.load import StanceLoad
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap, tangent_frame

G = 9.81


def plane(slope_deg=0.0, azimuth_deg=0.0, mu=0.6, point=(0, 0, 0), gravity=(0, 0, -G)):
    return Plane(
        name="plane",
        friction=FrictionMap(mu),
        gravity=np.asarray(gravity, dtype=float),
        point=np.asarray(point, dtype=float),
        unit_normal=normal_from_slope(slope_deg, azimuth_deg),
    )


def vertical_reactions(solution):
    return np.array([f.force[2] for f in solution.feet])


# -- closed forms ---------------------------------------------------------------------------------
def test_symmetric_quadruped_on_flat_ground_carries_w_over_4(quadruped, flat):
    placement = place(quadruped, flat)
    for method in ("flexibility", "stiffness", "least-norm", "qp"):
        solution = solve(placement, method)
        weight = solution.load.weight_N
        np.testing.assert_allclose(vertical_reactions(solution), weight / 4, rtol=1e-9)
        assert solution.residual.relative <= 1e-9


def springs_case(stiffness_N_per_m, positions_xy, load_xy, weight=100.0, length=0.2):
    """Rigid plate on vertical legs that act as axial springs (bending stiffness negligible)."""
    names = tuple(f"L{k}" for k in range(len(positions_xy)))
    points = np.array([[x, y, 0.0] for x, y in positions_xy])
    rotations = np.array([np.column_stack(tangent_frame(np.array([0, 0, 1.0])))] * len(names))
    contacts = ContactSet(names, points, rotations, np.full(len(names), 0.8))
    legs = []
    for name, point, k in zip(names, points, stiffness_N_per_m, strict=True):
        segment = Segment(
            name="lower",
            start=point + np.array([0.0, 0.0, length]),
            end=point.copy(),
            y_axis=np.array([1.0, 0.0, 0.0]),
            EI_y=1e-7,
            EI_z=1e-7,
            GI_x=1e-7,
            EA=k * length,
        )
        legs.append(LegStructure(name, (segment,), point.copy(), rotations[0]))
    com = np.array([load_xy[0], load_xy[1], length])
    load = StanceLoad(
        weight, com, np.array([0, 0, -G]), np.array([0, 0, -weight]), np.zeros(3), com
    )
    return contacts, load, StanceStructure(tuple(legs))


@pytest.mark.parametrize("method", ["flexibility", "stiffness"])
def test_rigid_plate_on_elastic_supports(method):
    """R_i = k_i (w0 + a x_i + b y_i), with w0, a, b from vertical, x- and y-moment balance."""
    k = np.array([2e5, 5e5, 3e5, 8e5, 4e5])
    xy = np.array([[0.3, 0.2], [-0.25, 0.22], [-0.3, -0.18], [0.28, -0.25], [0.05, 0.3]])
    load_xy = (0.04, -0.03)
    contacts, load, structure = springs_case(k, xy, load_xy)
    forces, _ = solve_contacts(contacts, load, structure, method)
    basis = np.column_stack([np.ones(len(k)), xy])
    system = (basis * k[:, None]).T @ basis
    coefficients = np.linalg.solve(system, 100.0 * np.array([1.0, *load_xy]))
    expected = k * (basis @ coefficients)
    np.testing.assert_allclose(forces[:, 2], expected, rtol=1e-7)
    assert np.max(np.abs(forces[:, :2])) < 1e-6 * 100.0


def test_stiffer_diagonal_pair_carries_more_than_pseudo_inverse_says(flat):
    data = shipped("robots", "quadruped")
    for leg in data["legs"]:
        if leg["name"] in ("LF", "RH"):
            for segment in leg["segments"]:
                for key in ("EI_y", "EI_z", "GI_x", "E"):
                    if key in segment:
                        segment[key] *= 10.0
    robot = robot_from_dict(data, "stiff-diagonal.yaml")
    placement = place(robot, flat)
    flexible = vertical_reactions(solve(placement, "flexibility"))
    least_norm = vertical_reactions(solve(placement, "least-norm"))
    weight = robot.mass * G
    LF, RF, LH, RH = flexible
    assert weight / 4 + 0.5 < LF and weight / 4 + 0.5 < RH
    assert weight / 4 - 0.5 > RF and weight / 4 - 0.5 > LH
    np.testing.assert_allclose(LF, RH, rtol=1e-9)
    np.testing.assert_allclose(least_norm, weight / 4, rtol=1e-9)


def test_determinate_tripod_matches_statics(hexapod, slope):
    placement = place(hexapod, slope, support=["LF", "RM", "LH"])
    tripod = solve(placement, "determinate")
    points = np.array([f.point for f in tripod.feet])
    com, weight = tripod.load.com, tripod.load.weight_N
    # vertical reactions from sum Fz and the moments about the centre of mass (closed form)
    system = np.vstack([np.ones(3), points[:, 1] - com[1], points[:, 0] - com[0]])
    expected = np.linalg.solve(system, [weight, 0.0, 0.0])
    np.testing.assert_allclose(vertical_reactions(tripod), expected, rtol=1e-12)
    assert tripod.diagnostics["redundant_count"] == 0


def test_flexibility_on_three_feet_on_flat_ground_has_the_determinate_verticals(hexapod, flat):
    """Three feet at one height: horizontal reactions (3-fold hyperstatic) add no tilting moment,
    so the vertical reactions are those of statics; on a slope they are not."""
    placement = place(hexapod, flat, support=["LF", "RM", "LH"])
    tripod = solve(placement, "determinate")
    flexible = solve(placement, "flexibility")
    np.testing.assert_allclose(vertical_reactions(flexible), vertical_reactions(tripod), rtol=1e-9)
    assert flexible.diagnostics["redundant_count"] == 3


# -- identities between methods -------------------------------------------------------------
@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "wavy", "rubble", "stairs"])
def test_flexibility_equals_stiffness(hexapod, terrain):
    at = (0.7, 0.0) if terrain == "stairs" else (0.0, 0.0)
    placement = place(hexapod, load_terrain(terrain), at_xy=at)
    flexible = solve(placement, "flexibility")
    stiff = solve(placement, "stiffness")
    weight = flexible.load.weight_N
    np.testing.assert_allclose(
        flexible.forces_world, stiff.forces_world, rtol=0, atol=1e-9 * weight
    )
    assert flexible.diagnostics["redundant_count"] == 12


def test_legs_may_have_different_segment_counts(hexapod, slope):
    """A segment split into two collinear halves of the same section changes nothing (the moment
    diagrams are linear along it, Simpson's rule is exact): the flexibility forces agree, with
    one leg of four segments beside legs of three (which the stacked Mohr arrays had refused)."""
    import dataclasses

    placement = place(hexapod, slope)
    structure = build_structure(placement)
    leg = structure.legs[0]
    first, *rest = leg.segments
    middle = 0.5 * (first.start + first.end)
    halves = (
        dataclasses.replace(first, name="upper_a", end=middle),
        dataclasses.replace(first, name="upper_b", start=middle),
    )
    split = dataclasses.replace(
        structure, legs=(dataclasses.replace(leg, segments=(*halves, *rest)), *structure.legs[1:])
    )
    assert [len(leg.segments) for leg in split.legs] == [4, 3, 3, 3, 3, 3]
    reference = solve(placement, "flexibility", structure=structure)
    again = solve(placement, "flexibility", structure=split)
    weight = reference.load.weight_N
    np.testing.assert_allclose(
        again.forces_world, reference.forces_world, rtol=0, atol=1e-12 * weight
    )


def test_flexibility_does_not_depend_on_the_redundants(quadruped, slope):
    placement = place(quadruped, slope)
    automatic = solve(placement, "flexibility")
    weight = automatic.load.weight_N
    choices = [
        ["RF.T2", "LH.T1", "LH.T2", "LH.N", "RH.T1", "RH.T2"],
        ["RF.T2", "LH.T1", "LH.T2", "RH.T1", "RH.T2", "RH.N"],
        ["RF.T1", "RF.T2", "LH.T1", "LH.T2", "RH.T1", "RH.N"],
    ]
    for redundants in choices:
        other = solve(placement, "flexibility", redundants=redundants)
        assert other.diagnostics["redundants"] == sorted(
            redundants, key=automatic.contacts.component_names().index
        )
        np.testing.assert_allclose(
            other.forces_world, automatic.forces_world, rtol=0, atol=1e-9 * weight
        )


def test_joint_torques_equal_rnea_with_contact_forces(hexapod, slope):
    """tau = RNEA(q, 0, 0, f_ext) with the foot forces and the payload as external forces (the
    payload on the module nearest its point, the force methods' convention); the base rows of
    RNEA then vanish, since the forces balance weight and payload."""
    from legforce.robot.platform import load_joint

    payload = ExternalLoad(np.array([5.0, -2.0, -10.0]), np.array([-0.3, 0.05, 0.2]))
    placement = place(hexapod, slope)
    solution = solve(placement, "flexibility", load=payload)
    model, data = hexapod.model, hexapod.model.createData()
    q = placement.q
    pin.framesForwardKinematics(model, data, q)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())

    def apply(joint_id, force_world, point_world):
        joint = data.oMi[joint_id]
        f_local = joint.rotation.T @ force_world
        r_local = joint.rotation.T @ (point_world - joint.translation)
        fext[joint_id] += pin.Force(f_local, np.cross(r_local, f_local))

    for foot in solution.feet:
        apply(model.frames[hexapod.foot(foot.name).frame_id].parentJoint, foot.force, foot.point)
    # the payload on the module whose platform frame is nearest its point (chosen here directly)
    modules = ("M1", "M2", "M3")
    nearest = min(
        modules,
        key=lambda m: np.linalg.norm(data.oMf[model.getFrameId(m)].translation - payload.point),
    )
    assert nearest == "M3" and load_joint(hexapod, q, payload.point, None) == (
        model.frames[model.getFrameId("M3")].parentJoint
    )
    apply(model.frames[model.getFrameId(nearest)].parentJoint, payload.force, payload.point)
    zero = np.zeros(model.nv)
    tau_rnea = pin.rnea(model, data, q, zero, zero, fext)
    assert set(solution.joint_torques) == set(hexapod.joint_names)  # legs and inter-module
    for name, tau in solution.joint_torques.items():
        assert tau == pytest.approx(tau_rnea[model.joints[model.getJointId(name)].idx_v], abs=1e-10)
    weight = hexapod.mass * 9.81
    assert np.max(np.abs(tau_rnea[:6])) <= 1e-9 * weight
    assert solution.diagnostics["base_wrench_residual"] <= 1e-9 * weight


def test_base_rows_of_tau_vanish_without_external_load(hexapod, slope):
    solution = solve(place(hexapod, slope), "flexibility")
    assert solution.diagnostics["base_wrench_residual"] <= 1e-9 * solution.load.weight_N


# -- invariance -----------------------------------------------------------------------------------
def random_rotation(rng):
    return pin.Quaternion(rng.normal(size=4)).normalized().toRotationMatrix()


@pytest.mark.parametrize("method", ["flexibility", "stiffness", "least-norm"])
def test_rotating_and_translating_the_scene_moves_the_forces(quadruped, method):
    rng = np.random.default_rng(5)
    surface = plane(8.0, 30.0)
    placement = place(quadruped, surface)
    reference = solve(placement, method)
    R, t = random_rotation(rng), rng.normal(size=3)
    moved_surface = Plane(
        name="moved",
        friction=FrictionMap(0.6),
        gravity=R @ surface.gravity,
        point=R @ surface.point + t,
        unit_normal=R @ surface.unit_normal,
    )
    q = placement.q.copy()
    base_p, base_R = quadruped.base_pose(q)
    q[:3] = R @ base_p + t
    q[3:7] = pin.Quaternion(R @ base_R).coeffs()
    moved = solve(place_on_terrain(quadruped, moved_surface, q), method)
    weight = reference.load.weight_N
    np.testing.assert_allclose(moved.forces_world, reference.forces_world @ R.T, atol=1e-9 * weight)
    np.testing.assert_allclose(
        [f.N for f in moved.feet], [f.N for f in reference.feet], atol=1e-9 * weight
    )
    np.testing.assert_allclose(
        list(moved.joint_torques.values()), list(reference.joint_torques.values()), atol=1e-9
    )


# -- property tests ------------------------------------------------------------------------
HEXAPOD = load_robot("hexapod")
SUPPORTS = [
    s
    for s in [
        ("LF", "RF", "LM", "RM", "LH", "RH"),
        ("LF", "RM", "LH"),
        ("RF", "LM", "RH"),
        ("LF", "RF", "LH", "RH"),
        ("LF", "RF", "LM", "RH"),
        ("LM", "RM", "LH", "RH", "LF"),
    ]
]


@settings(max_examples=40, deadline=None)
@given(
    slope_deg=st.floats(0.0, 15.0),
    azimuth_deg=st.floats(-180.0, 180.0),
    yaw_deg=st.floats(-180.0, 180.0),
    support=st.sampled_from(SUPPORTS),
    payload=st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-40, 0)),
)
def test_property_equilibrium_of_structural_methods(
    slope_deg, azimuth_deg, yaw_deg, support, payload
):
    placement = place(
        HEXAPOD, plane(slope_deg, azimuth_deg), support=list(support), yaw_rad=np.radians(yaw_deg)
    )
    load = ExternalLoad(np.array(payload), placement.base_position)
    results = {m: solve(placement, m, load=load) for m in ("flexibility", "stiffness")}
    for solution in results.values():
        assert solution.residual.relative <= 1e-9
    scale = max(results["flexibility"].load.weight_N, 1.0)
    np.testing.assert_allclose(
        results["flexibility"].forces_world, results["stiffness"].forces_world, atol=1e-8 * scale
    )


@settings(max_examples=30, deadline=None)
@given(
    slope_deg=st.floats(0.0, 20.0),
    azimuth_deg=st.floats(-180.0, 180.0),
    cone=st.sampled_from(["inner", "outer", "exact"]),
    objective=st.sampled_from(["min-force", "min-friction", "closest"]),
)
def test_property_qp_forces_inside_their_cones(slope_deg, azimuth_deg, cone, objective):
    placement = place(HEXAPOD, plane(slope_deg, azimuth_deg, mu=0.7))
    solution = solve(placement, "qp", qp=QpOptions(cone=cone, objective=objective))
    assert solution.residual.relative <= 1e-6
    facets = 8
    angles = 2 * np.pi * np.arange(facets) / facets
    tol = 1e-6 * solution.load.weight_N
    for foot in solution.feet:
        assert -tol <= foot.N
        # the inner pyramid lies inside the exact cone; the outer one reaches mu N / cos(pi/k)
        reach = 1.0 / np.cos(np.pi / facets) if cone == "outer" else 1.0
        assert foot.mu * foot.N * reach + tol >= foot.T
        if cone != "exact":
            shrink = np.cos(np.pi / facets) if cone == "inner" else 1.0
            facet_use = np.cos(angles) * foot.T1 + np.sin(angles) * foot.T2
            assert facet_use.max() <= shrink * foot.mu * foot.N + tol


# -- QP specifics ---------------------------------------------------------------------------------
def test_qp_min_friction_needs_at_most_what_min_force_needs(hexapod):
    placement = place(hexapod, plane(14.0, 20.0, mu=0.6))
    low = solve(placement, "qp", qp=QpOptions(objective="min-friction", cone="exact"))
    plain = solve(placement, "qp", qp=QpOptions(objective="min-force", cone="exact"))
    assert low.max_friction_use <= plain.max_friction_use + 1e-6
    # on a plane the best achievable friction use is tan(slope) / mu for every foot
    assert low.max_friction_use == pytest.approx(np.tan(np.radians(14.0)) / 0.6, rel=1e-4)


@pytest.mark.parametrize(
    ("cone", "factor"), [("exact", 1.0), ("outer", 1.0), ("inner", 1 / np.cos(np.pi / 8))]
)
def test_infeasible_slope_names_the_friction_needed(hexapod, cone, factor):
    """On a 35 deg plane the smallest workable mu is tan(35 deg) (downhill force along t1)."""
    placement = place(hexapod, plane(35.0, 0.0, mu=0.4), keep_joints=True)
    with pytest.raises(InfeasibleError) as info:
        solve(placement, "qp", qp=QpOptions(cone=cone))
    import re

    message = str(info.value)
    needed = float(re.search(r"needs? mu >= ([0-9.]+)", message).group(1))
    # on a plane several feet reach their cones together: all of them are named, not one by
    # rounding
    named = message.split("feet ")[1].split(" need mu")[0].split(", ")
    assert len(named) >= 2 and set(named) <= set(placement.support)
    assert needed == pytest.approx(np.tan(np.radians(35.0)) * factor, rel=1e-3)


@pytest.mark.parametrize("solver", ["osqp", "daqp", "quadprog", "proxqp", "piqp", "clarabel"])
def test_every_installed_backend_gives_the_same_forces(hexapod, slope, solver):
    from legforce.forces import installed_solvers

    if solver not in installed_solvers():
        pytest.skip(f"{solver} not installed")
    placement = place(hexapod, slope)
    reference = solve(
        placement,
        "qp",
        qp=QpOptions(solver="quadprog" if "quadprog" in installed_solvers() else "osqp"),
    )
    other = solve(placement, "qp", qp=QpOptions(solver=solver))
    assert other.residual.relative <= 1e-6
    np.testing.assert_allclose(
        other.forces_world, reference.forces_world, atol=1e-5 * reference.load.weight_N
    )


def test_qp_closest_to_flexibility_is_flexibility_when_it_is_feasible(hexapod, slope):
    placement = place(hexapod, slope)
    flexible = solve(placement, "flexibility")
    closest = solve(placement, "qp", qp=QpOptions(objective="closest", cone="exact"))
    np.testing.assert_allclose(
        closest.forces_world, flexible.forces_world, atol=1e-6 * flexible.load.weight_N
    )


def test_the_module_carrying_a_payload_moves_only_the_inter_module_torques(hexapod, slope):
    """On a locked (rigid) platform the foot forces do not depend on which module carries the
    payload; the inter-module joints' torques do, and the leg joints' do not."""
    placement = place(hexapod, slope)
    force, point = np.array([0.0, 0.0, -20.0]), np.array([-0.3, 0.05, 0.2])
    rear = solve(placement, "flexibility", load=ExternalLoad(force, point, module="M3"))
    front = solve(placement, "flexibility", load=ExternalLoad(force, point, module="M1"))
    np.testing.assert_allclose(
        front.forces_world, rear.forces_world, rtol=0, atol=1e-12 * rear.load.weight_N
    )
    inter = {j.name for link in hexapod.spec.inter_module for j in link.joints}
    moved = max(abs(front.joint_torques[n] - rear.joint_torques[n]) for n in inter)
    assert moved > 1.0  # the payload's moment now passes through the joints between M1 and M3
    for name in set(hexapod.joint_names) - inter:
        assert front.joint_torques[name] == pytest.approx(rear.joint_torques[name], abs=1e-9)
    for solution in (front, rear):
        assert solution.diagnostics["base_wrench_residual"] <= 1e-9 * hexapod.mass * 9.81


def test_qp_torque_limits_bind(hexapod, slope):
    placement = place(hexapod, slope)
    free = solve(placement, "qp")
    worst = max(abs(t) for t in free.joint_torques.values())
    data = shipped("robots", "hexapod")
    for leg in data["legs"]:
        for joint in leg["joints"]:
            joint["effort"] = 0.9 * worst
    robot = robot_from_dict(data, "weak.yaml")
    limited = solve(place(robot, slope), "qp", limit_torques=True)
    assert (
        max(abs(t) for n, t in limited.joint_torques.items() if n in robot.effort_limits)
        <= 0.9 * worst + 1e-6
    )
    with pytest.raises(InfeasibleError, match="torque limits"):
        for leg in data["legs"]:
            for joint in leg["joints"]:
                joint["effort"] = 0.01
        solve(place(robot_from_dict(data, "weaker.yaml"), slope), "qp", limit_torques=True)


# -- bad input ------------------------------------------------------------------------------------
def test_collinear_support_is_a_mechanism(hexapod, flat):
    placement = place(hexapod, flat, support=["LF", "LM", "LH"])
    for method in ("flexibility", "stiffness", "least-norm", "determinate"):
        with pytest.raises(MechanismError, match=r"mechanism|collinear"):
            solve(placement, method)


def test_axially_rigid_collinear_legs_suggest_ea():
    k = np.array([2e5, 5e5, 3e5, 8e5])
    xy = np.array([[0.3, 0.2], [-0.25, 0.22], [-0.3, -0.18], [0.28, -0.25]])
    contacts, load, structure = springs_case(k, xy, (0.0, 0.0))
    rigid = StanceStructure(
        tuple(
            LegStructure(
                leg.foot,
                tuple(Segment(**{**s.__dict__, "EA": None}) for s in leg.segments),
                leg.foot_point,
                leg.contact_rotation,
            )
            for leg in structure.legs
        )
    )
    for method in ("flexibility", "stiffness"):
        with pytest.raises(
            SingularFlexibilityError,
            match=r"give the legs' axial stiffness EA|give its axial stiffness EA",
        ):
            solve_contacts(contacts, load, rigid, method)


def test_non_positive_mu_and_unknown_solver(hexapod, slope):
    placement = place(hexapod, slope)
    contacts_ok = solve(placement, "least-norm").contacts
    with pytest.raises(InputError, match="friction coefficients must be > 0: LF"):
        ContactSet(
            contacts_ok.names,
            contacts_ok.points,
            contacts_ok.rotations,
            np.r_[0.0, contacts_ok.mu[1:]],
        )
    with pytest.raises(
        InputError, match=r"unknown or uninstalled QP solver 'gurobo' \(installed: .*osqp"
    ):
        solve(placement, "qp", qp=QpOptions(solver="gurobo"))
    with pytest.raises(InputError, match="unknown force method 'magic'"):
        solve(placement, "magic")
    with pytest.raises(InputError, match="exactly 3 support feet, got 6"):
        solve(placement, "determinate")


def test_structure_json_lists_segments_in_world(hexapod, slope):
    structure = build_structure(place(hexapod, slope)).to_dict()
    assert len(structure["legs"]) == 6
    leg = structure["legs"][0]
    assert [s["name"] for s in leg["segments"]] == ["upper", "middle", "lower"]
    for a, b in zip(leg["segments"][:-1], leg["segments"][1:], strict=True):
        assert a["end"] == b["start"]
    assert leg["segments"][-1]["end"] == leg["foot_point"]
    for s in leg["segments"]:
        x = np.subtract(s["end"], s["start"])
        assert abs(np.dot(x, s["y_axis"])) < 1e-12 and np.linalg.norm(s["y_axis"]) == pytest.approx(
            1.0
        )


def test_stance_load_includes_payload(hexapod, flat):
    placement = place(hexapod, flat)
    load = stance_load(placement, ExternalLoad(np.array([0, 0, -50.0]), np.array([0.1, 0, 0.2])))
    assert load.force[2] == pytest.approx(-hexapod.mass * G - 50.0)
    assert load.moment[1] == pytest.approx(50.0 * (0.1 - load.com[0]), rel=1e-12)
