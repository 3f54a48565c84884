"""Placement within the joint limits (project issue 13, deliverable 3): the foot IK is bounded,
the base joins in before a limit is passed, and a stance that cannot exist within the limits is
refused with one line naming the foot, the joint, its limit and the angle it would need.

The reference for "unchanged where no limit is active" is the unbounded iteration the placement
used before (``_solve_ik`` without ``clamp_limits``, the legs alone and then the base joining in
with weight 1/10), run here from the same start.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce import PlacementError, ReachError, load_robot, load_terrain, place
from legforce.core.constants import PLACEMENT_TOL_M
from legforce.robot.model import RobotModel
from legforce.stance.placement import JointLimitError, place_feet
from legforce.stance.placement_ik import _origin_targets, _solve_ik

#: joints within their limits to this [rad] (the bounded IK clips onto the limit exactly)
LIMIT_TOL_RAD = 1e-12
#: support soles on the terrain to this [m]
ON_TERRAIN_M = 1e-9


def _limit_excess(robot: RobotModel, q: np.ndarray) -> float:
    """Largest excursion of a one-coordinate joint beyond its limits (negative: inside) [rad]."""
    model, worst = robot.model, -np.inf
    for j in range(2, model.njoints):
        joint = model.joints[j]
        if joint.nq == 1:
            i = joint.idx_q
            lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
            worst = max(worst, lo - q[i], q[i] - hi)
    return float(worst)


def _unbounded_footholds(robot, surface, at_xy=(0.0, 0.0)):
    """The placement's footholds and start, solved by the unbounded iteration (the reference)."""
    captured = {}

    def spy(robot_, surface_, footholds, q_guess, *args, **kwargs):
        captured.update(footholds=footholds, q=q_guess)
        raise _Stop

    import legforce.stance.placement as module

    original = module.place_on_footholds
    module.place_on_footholds = spy
    try:
        with pytest.raises(_Stop):
            place(robot, surface, at_xy=at_xy, swing_clearance_m=None)
    finally:
        module.place_on_footholds = original
    names = tuple(captured["footholds"])
    soles = np.array([captured["footholds"][n] for n in names])
    targets = _origin_targets(robot, surface, names, soles)
    q, gaps, _ = _solve_ik(robot, names, targets, captured["q"], base_scale=0.0)
    if np.max(gaps) > PLACEMENT_TOL_M:
        q, gaps, _ = _solve_ik(robot, names, targets, q, base_scale=0.1)
    return q, gaps


class _Stop(Exception):
    pass


def _assert_within_limits_on_terrain(placement) -> None:
    assert _limit_excess(placement.robot, placement.q) <= LIMIT_TOL_RAD
    for foot in placement.support_contacts:
        assert abs(foot.contact.signed_distance) <= ON_TERRAIN_M, foot.name


# -- shipped stances the unbounded IK put beyond a limit -----------------------------------------
PASSED_A_LIMIT = [
    ("hexapod", "stairs", 0.8),  # LF_knee at 94.3 deg, limit 90
    ("hexapod", "stairs", 1.0),  # LF_knee at 100.9 deg
    ("hexapod", "stairs-165x280", 0.8),  # LF_knee at 97.4 deg
    ("minipod", "stairs", 0.8),  # HL_knee at -0.00706 rad, limit -0.1
    ("minipod", "stairs-165x280", 1.0),
]


@pytest.mark.parametrize(("robot_name", "terrain", "x"), PASSED_A_LIMIT)
def test_stances_the_unbounded_ik_put_beyond_a_limit_stay_within(robot_name, terrain, x):
    robot, surface = load_robot(robot_name), load_terrain(terrain)
    q_free, gaps_free = _unbounded_footholds(robot, surface, (x, 0.0))
    assert np.max(gaps_free) <= PLACEMENT_TOL_M  # the unbounded legs reach ...
    assert _limit_excess(robot, q_free) > 1e-3  # ... past a limit
    placement = place(robot, surface, at_xy=(x, 0.0))
    _assert_within_limits_on_terrain(placement)


def test_a_requested_height_gives_way_to_the_limits_logged(caplog):
    """Hexapod on the stairs at x = 0.8 m, base 0.12 m up: the front knees would pass 90 deg;
    the base rises (and tilts within 5 deg) instead of refusing."""
    robot, surface = load_robot("hexapod"), load_terrain("stairs")
    with caplog.at_level("WARNING", logger="legforce.stance.placement"):
        placement = place(robot, surface, at_xy=(0.8, 0.0), base_height_m=0.12)
    _assert_within_limits_on_terrain(placement)
    assert "within the joint limits" in caplog.text
    z_axis = placement.base_rotation[:, 2]
    assert np.degrees(np.arccos(np.clip(z_axis[2], -1.0, 1.0))) <= 5.0 + 1e-9
    # the height asked for, had it been kept: 0.12 m above the mean foothold height
    mean_z = np.mean([f.contact.point[2] for f in placement.support_contacts])
    assert placement.base_position[2] > mean_z + 0.12 + 1e-3


def test_the_shipped_hexapod_one_step_further_names_its_knee():
    """At x = 1.0 m, base 0.1 m up, no pose within the limits and 5 deg of tilt exists."""
    robot, surface = load_robot("hexapod"), load_terrain("stairs")
    with pytest.raises(JointLimitError, match=r"joint LF_knee would need .* limit 90 deg"):
        place(robot, surface, at_xy=(1.0, 0.0), base_height_m=0.1)


# -- unchanged where no limit is active ----------------------------------------------------------
UNBOUNDED_WITHIN = [
    ("hexapod", "flat", (0.0, 0.0)),
    ("hexapod", "wavy", (0.3, -0.2)),
    ("hexapod", "stairs", (0.4, 0.0)),
    ("hexapod", "rubble", (0.1, 0.1)),
    ("quadruped", "slope-10deg", (0.0, 0.0)),
    ("quadruped", "stairs", (0.6, 0.0)),
    ("minipod", "wavy", (0.2, 0.1)),
]


@pytest.mark.parametrize(("robot_name", "terrain", "at"), UNBOUNDED_WITHIN)
def test_placements_without_an_active_limit_are_unchanged(robot_name, terrain, at):
    robot, surface = load_robot(robot_name), load_terrain(terrain)
    q_free, gaps_free = _unbounded_footholds(robot, surface, at)
    assert np.max(gaps_free) <= PLACEMENT_TOL_M and _limit_excess(robot, q_free) < 0.0
    placement = place(robot, surface, at_xy=at, swing_clearance_m=None)
    np.testing.assert_allclose(placement.q, q_free, rtol=0.0, atol=1e-12)


# -- no pose within the limits: one line naming the joint ----------------------------------------
@pytest.fixture
def tight_hip(tmp_path):
    """The hexapod with LF_hip limited to [20, 45] deg: its stance (0 deg) and the footholds
    straight out from the hip need 0 deg."""
    data = shipped("robots", "hexapod")
    data["legs"][0]["joints"][0]["limits"] = [20, 45]
    return write_yaml(tmp_path / "tight_hip.yaml", data)


def test_no_pose_within_the_limits_names_the_joint(tight_hip):
    robot = load_robot(str(tight_hip))
    with pytest.raises(JointLimitError) as info:
        place(robot, load_terrain("flat"), base_height_m=0.15)
    err = info.value
    assert (err.foot, err.joint) == ("LF", "LF_hip")
    assert err.limit == pytest.approx(np.radians(20.0), abs=1e-15)
    assert err.requested < err.limit and err.gap_m > PLACEMENT_TOL_M
    text = str(err)
    assert "\n" not in text and len(text) < 300
    assert "joint LF_hip" in text and "limit 20 deg" in text
    assert "step too long" not in text and "body too high" not in text


def test_no_pose_on_the_command_line_exits_2_with_one_line(capsys, tight_hip):
    code, out, err = run_cli(
        capsys, "place", str(tight_hip), "--terrain", "flat", "--base-height", "0.15"
    )
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "LF_hip" in lines[0] and "Traceback" not in err


def test_a_reach_error_stays_a_reach_error(tight_hip):
    """Too high for any leg: the cause is the reach, not a limit (the unbounded legs fail too)."""
    with pytest.raises(ReachError, match="cannot reach its foothold: gap"):
        place(load_robot("hexapod"), load_terrain("flat"), base_height_m=0.5)


def test_place_feet_is_bounded_and_names_the_joint():
    """A gait instant's leg IK: LF's foot swung about 60 deg about its hip (the hip's limit is
    45 deg; knee and ankle take part of it, so the hip would need a little more than 45) is
    refused naming LF_hip; a target within the limits is reached within them."""
    robot, surface = load_robot("hexapod"), load_terrain("flat")
    placement = place(robot, surface)
    feet = {f.name: f.position for f in placement.feet}
    support = robot.foot_names
    radius, turn = 0.17, np.radians(60.0)
    swung = feet["LF"] + radius * np.array([-np.sin(turn), np.cos(turn) - 1.0, 0.0])
    with pytest.raises(
        JointLimitError, match=r"joint LF_hip would need .* limit (-)?45 deg"
    ) as info:
        place_feet(robot, surface, dict(feet, LF=swung), support, placement.q)
    assert abs(abs(info.value.limit) - np.radians(45.0)) < 1e-15
    assert abs(info.value.requested) > abs(info.value.limit)
    ok = dict(feet, LF=feet["LF"] + np.array([0.02, -0.02, 0.0]))
    moved = place_feet(robot, surface, ok, support, placement.q)
    _assert_within_limits_on_terrain(moved)


# -- property: any stance on the stairs is within the limits, or refused with the cause ----------
@settings(max_examples=25, deadline=None, derandomize=True)
@given(x=st.floats(-1.0, 1.2), y=st.floats(-0.3, 0.3), yaw_deg=st.floats(-30.0, 30.0))
def test_property_stairs_within_limits_or_refused(x, y, yaw_deg):
    robot, surface = _HEXAPOD, _STAIRS
    try:
        placement = place(robot, surface, at_xy=(x, y), yaw_rad=np.radians(yaw_deg))
    except PlacementError as exc:  # JointLimitError, ReachError or a swing foot that stays low
        assert "\n" not in str(exc) and "would be at" not in str(exc)
        return
    _assert_within_limits_on_terrain(placement)


_HEXAPOD = load_robot("hexapod")
_STAIRS = load_terrain("stairs")
