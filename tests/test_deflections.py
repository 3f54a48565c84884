"""Deflections of a stance (issue 11, deliverable 3): the platform's motion recovered from the
flexibility forces against the displacement method's own unknowns and the independent FE
frame's, the terrain springs' share, and the compatibility residual of non-elastic forces."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fe_frame import solve_stance

from legforce import load_robot, load_terrain, place, solve
from legforce.beams.deflections import deflections
from legforce.beams.structure import TerrainCompliance, build_structure
from legforce.report.stance import solution_document


@pytest.mark.parametrize(
    ("terrain", "at", "errors"),
    [("stairs", (0.7, 0.0), None), ("wavy", (0.3, -0.2), {"LF": (0.0, 0.0, -0.002)})],
)
def test_the_platform_motion_is_the_displacement_methods(hexapod, terrain, at, errors):
    """From the flexibility forces (with a foothold error in the second case) the platform's
    translation and rotation equal the displacement method's unknowns to 1e-9 of their size,
    and the feet's compatibility holds to rounding."""
    placement = place(hexapod, load_terrain(terrain), at_xy=at)
    stiffness = solve(placement, "stiffness", foothold_errors=errors)
    expected = np.array(stiffness.diagnostics["platform_displacement"])
    flexibility = solve(placement, "flexibility", foothold_errors=errors)
    doc = solution_document(placement, flexibility)["deflections"]
    motion = np.r_[doc["platform"]["translation_m"], doc["platform"]["rotation_rad"]]
    np.testing.assert_allclose(motion, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    assert doc["compatibility_residual_m"] < 1e-12
    # and from the displacement method's own forces (the foothold errors carried with them)
    own = solution_document(placement, stiffness)["deflections"]
    motion = np.r_[own["platform"]["translation_m"], own["platform"]["rotation_rad"]]
    np.testing.assert_allclose(motion, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    assert own["compatibility_residual_m"] < 1e-12


def test_the_platform_motion_is_the_fe_frames(hexapod):
    """The independent FE frame (tests/fe_frame.py) moves the platform's reference point and
    turns it as the deflections say, to 1e-6 of the motion."""
    placement = place(hexapod, load_terrain("stairs"), at_xy=(0.7, 0.0))
    solution = solve(placement, "flexibility")
    structure = json.loads(json.dumps(build_structure(placement).to_dict()))
    fe = solve_stance(
        structure,
        {
            "point": solution.load.reference.tolist(),
            "force": solution.load.force.tolist(),
            "moment": solution.load.moment.tolist(),
        },
    )
    doc = solution_document(placement, solution)["deflections"]["platform"]
    ours = np.r_[doc["translation_m"], doc["rotation_rad"]]
    theirs = np.array(fe["platform_displacement"])
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-6 * np.abs(theirs).max())


def test_each_foot_deflects_by_its_compliance_and_the_springs_take_their_share(hexapod):
    """With terrain springs the foot's displacement relative to its hip is the legs' part plus
    the springs' ``f_t / k_t, f_n / k_n`` in the contact frame."""
    springs = TerrainCompliance(k_n=2.0e5, k_t=1.0e5)
    placement = place(hexapod, load_terrain("flat"))
    solution = solve(placement, "flexibility", terrain_compliance=springs)
    structure = build_structure(placement, springs)
    doc = deflections(structure, solution.contacts, solution.forces_world, solution.load.reference)
    for k, name in enumerate(solution.contacts.names):
        foot = doc["feet"][name]
        R = solution.contacts.rotations[k]
        local = R.T @ solution.forces_world[k]
        expected = R @ (local / np.array([springs.k_t, springs.k_t, springs.k_n]))
        np.testing.assert_allclose(foot["terrain_m"], expected, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(
            np.add(foot["leg_m"], foot["terrain_m"]), foot["total_m"], rtol=1e-12, atol=1e-15
        )
    assert doc["compatibility_residual_m"] < 1e-12


def test_forces_that_ignore_the_legs_elasticity_are_not_compatible(hexapod):
    """The least-norm forces balance the load but do not fit the legs: the feet would leave
    their footholds by a real amount (0.35 mm on the stairs example)."""
    placement = place(hexapod, load_terrain("stairs"), at_xy=(0.7, 0.0))
    doc = solution_document(placement, solve(placement, "least-norm"))["deflections"]
    assert doc["compatibility_residual_m"] > 1e-5


def test_compliant_joints_turn_as_the_displacement_method_says():
    robot = load_robot("hexapod_compliant")
    placement = place(robot, load_terrain("stairs"), at_xy=(0.7, 0.0))  # theta8, theta11 turn
    stiffness = solve(placement, "stiffness")
    doc = solution_document(placement, solve(placement, "flexibility"))["deflections"]
    turns = doc["platform"]["joint_rotations_rad"]
    expected = stiffness.diagnostics["joint_rotations_rad"]
    assert set(turns) == set(expected)
    scale = max(abs(v) for v in expected.values())
    for name, phi in expected.items():
        assert abs(turns[name] - phi) <= 1e-9 * scale
