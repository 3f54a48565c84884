"""Stance placement on every shipped terrain, closed-form reach gaps and property tests."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import PlacementError, ReachError, UnknownNameError, place, place_on_terrain
from legforce.core.library import list_shipped
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap


def fd_normal(surface, point, normal, offset=1e-4, h=1e-6):
    """Normalised central-difference gradient of the signed distance just off the surface."""
    p = point + offset * normal
    grad = np.array(
        [
            (surface.signed_distance(p + h * e) - surface.signed_distance(p - h * e)) / (2 * h)
            for e in np.eye(3)
        ]
    )
    return grad / np.linalg.norm(grad)


@pytest.mark.parametrize("terrain", list_shipped("terrain"))
def test_hexapod_place_on_every_shipped_terrain(terrain, capsys):
    code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", terrain, "--json")
    assert code == 0, err
    result = json.loads(out)
    assert {"robot", "terrain", "base_position", "base_rotation", "q", "feet", "residual"} <= set(
        result
    )
    assert len(result["feet"]) == 6 and len(result["q"]) == 24
    assert result["residual"] <= 1e-9
    from legforce import load_terrain

    surface = load_terrain(terrain)
    for foot in result["feet"]:
        assert abs(foot["signed_distance"]) <= 1e-9
        n, t1, t2 = (np.array(foot[k]) for k in ("normal", "t1", "t2"))
        frame = np.column_stack([t1, t2, n])
        np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
        assert np.linalg.det(frame) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(fd_normal(surface, np.array(foot["point"]), n), n, atol=1e-6)
        assert foot["mu"] == min(0.8, surface.mu_at(foot["point"]))
    rotation = np.array(result["base_rotation"])
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)


def test_flat_ground_keeps_the_nominal_stance(hexapod, flat):
    placement = place(hexapod, flat)
    np.testing.assert_allclose(placement.q[7:], hexapod.q_stance[7:], atol=1e-12)
    feet = np.array([f.position for f in placement.feet])
    np.testing.assert_allclose(feet[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(feet[:, :2].mean(axis=0), [0.0, 0.0], atol=1e-12)


def test_base_height_is_respected(quadruped, slope):
    placement = place(quadruped, slope, base_height_m=0.2)
    heights = [f.position[2] for f in placement.feet]
    assert placement.base_position[2] == pytest.approx(np.mean(heights) + 0.2, abs=1e-12)
    assert placement.residual_m <= 1e-9


def test_unreachable_foothold_names_foot_and_closed_form_gap(hexapod, flat):
    """Base 0.5 m up: the gap is |knee-to-foothold| - (femur + tibia), knee turned to the foot."""
    height = 0.5
    with pytest.raises(ReachError) as info:
        place(hexapod, flat, base_height_m=height)
    foot = info.value.foot
    assert foot in hexapod.foot_names
    stance_y = abs(hexapod.foot_positions(hexapod.q_stance)[hexapod.foot_names.index(foot), 1])
    expected = np.hypot(stance_y - (0.10 + 0.05), height) - (0.15 + 0.20)
    assert info.value.gap_m == pytest.approx(expected, abs=1e-6)
    assert f"foot {foot} cannot reach" in str(info.value) and " m" in str(info.value)


def test_keep_joints_places_base_only(quadruped, slope):
    placement = place(quadruped, slope, keep_joints=True)
    np.testing.assert_allclose(placement.q[7:], quadruped.q_stance[7:], atol=0)
    assert placement.mode == "joints" and placement.residual_m <= 1e-12
    # the base tilts with the slope: the feet (coplanar in the base frame) lie on the plane
    np.testing.assert_allclose(placement.base_rotation[:, 2], slope.unit_normal, atol=1e-9)


def test_keep_joints_three_feet_on_wavy_like_plane(hexapod, slope):
    placement = place_on_terrain(hexapod, slope, hexapod.q_stance, ["LF", "RM", "LH"])
    assert placement.support == ("LF", "RM", "LH")
    assert placement.residual_m <= 1e-12


def test_keep_joints_impossible_contact_raises(hexapod, slope):
    q = hexapod.q_stance.copy()
    q[hexapod.joint_q_index("RM_knee")] += 0.3  # RM foot lifted: six feet cannot all touch
    with pytest.raises(ReachError, match="cannot all touch"):
        place_on_terrain(hexapod, slope, q)


def test_support_set_errors(hexapod, flat):
    with pytest.raises(PlacementError, match="at least 3 support feet, got 2"):
        place(hexapod, flat, support=["LF", "RF"])
    with pytest.raises(UnknownNameError, match=r"no foot .XX.*LF, RF, LM"):
        place(hexapod, flat, support=["LF", "RF", "XX"])
    with pytest.raises(PlacementError, match="names a foot twice"):
        place(hexapod, flat, support=["LF", "RF", "LF"])


def test_a_base_height_below_the_knee_limits_gives_way(minipod, flat, caplog):
    """0.06 m asks the knees past their limit (the unbounded IK reaches, bent the wrong way):
    the base rises just enough, logged, instead of refusing (test_placement_limits.py)."""
    with caplog.at_level("WARNING", logger="legforce.stance.placement"):
        placement = place(minipod, flat, base_height_m=0.06)
    assert placement.base_position[2] > 0.06 and placement.residual_m <= 1e-12
    assert "within the joint limits" in caplog.text


def plane(slope_deg, azimuth_deg, offset):
    n = normal_from_slope(slope_deg, azimuth_deg)
    return Plane(name="p", friction=FrictionMap(0.7), point=np.array([0, 0, offset]), unit_normal=n)


@settings(max_examples=40, deadline=None)
@given(
    slope_deg=st.floats(0.0, 15.0),
    azimuth_deg=st.floats(-180.0, 180.0),
    yaw_deg=st.floats(-180.0, 180.0),
    x=st.floats(-2.0, 2.0),
    y=st.floats(-2.0, 2.0),
    offset=st.floats(-1.0, 1.0),
)
def test_property_random_planes(hexapod, slope_deg, azimuth_deg, yaw_deg, x, y, offset):
    surface = plane(slope_deg, azimuth_deg, offset)
    placement = place(hexapod, surface, at_xy=(x, y), yaw_rad=np.radians(yaw_deg))
    assert placement.residual_m <= 1e-9
    for foot in placement.feet:
        np.testing.assert_allclose(foot.contact.normal, surface.unit_normal, atol=1e-12)
    centroid = np.mean([f.position[:2] for f in placement.feet], axis=0)
    # IK moves the feet only vertically: the footprint centroid stays over the requested point
    np.testing.assert_allclose(centroid, [x, y], atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(yaw_deg=st.floats(-180.0, 180.0), slope_deg=st.floats(0.0, 12.0))
def test_property_heading_invariance(quadruped, yaw_deg, slope_deg):
    """Turning the slope and the robot's heading together turns the stance with them."""
    yaw = np.radians(yaw_deg)
    reference = place(quadruped, plane(slope_deg, 0.0, 0.0))
    turned = place(quadruped, plane(slope_deg, yaw_deg, 0.0), yaw_rad=yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(turned.q[7:], reference.q[7:], atol=1e-9)
    for a, b in zip(reference.feet, turned.feet, strict=True):
        np.testing.assert_allclose(rz @ a.position, b.position, atol=1e-9)
