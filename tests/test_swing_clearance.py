"""Swing feet (not in the support set) are lifted clear of the terrain by their own leg, within
its joint limits, or the stance is refused with one line naming the foot (project issue 9)."""

from __future__ import annotations

import itertools
import json
import logging

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml

from legforce import PlacementError, load_robot, load_terrain, place
from legforce.core.constants import PLACEMENT_TOL_M, SWING_CLEARANCE_M
from legforce.stability.margins import stance_stability
from legforce.stance.placement import SwingClearanceError

CLEARANCE = SWING_CLEARANCE_M
#: the lift solves to 1e-12 m; a foot counts as at the clearance within this [m]
AT_CLEARANCE = 1e-9 * CLEARANCE

# The three stances of issue 9 whose swing feet stood in (or on) the terrain with exit 0.
REPRODUCTIONS = [
    ("robots/quadruped.yaml", "terrain/wavy.yaml", "LF,RF,RH", ()),  # LH 0.0224 m inside
    ("hexapod", "slope-10deg", "LF,RM,LH", ()),  # RF 0.0608 m inside
    ("hexapod", "flat", "LF,RF,LH", ()),  # LM, RM, RH touching (distance 0)
    ("hexapod", "flat", "LF,RF,LH", ("--keep-joints",)),
]


def _unlifted(robot_name: str, terrain_name: str, support: str, keep_joints: bool):
    robot = load_robot(robot_name.removeprefix("robots/").removesuffix(".yaml"))
    terrain = load_terrain(terrain_name.removeprefix("terrain/").removesuffix(".yaml"))
    return place(
        robot, terrain, support.split(","), keep_joints=keep_joints, swing_clearance_m=None
    )


@pytest.mark.parametrize(("robot", "terrain", "support", "extra"), REPRODUCTIONS)
def test_swing_feet_are_lifted_to_the_clearance(robot, terrain, support, extra, capsys):
    code, out, err = run_cli(
        capsys, "place", robot, "--terrain", terrain, "--support", support, *extra, "--json"
    )
    assert code == 0, err
    assert "inside the terrain" not in err
    doc = json.loads(out)
    before = _unlifted(robot, terrain, support, "--keep-joints" in extra)
    lifted_legs = set()
    for foot, old in zip(doc["feet"], before.feet, strict=True):
        distance = foot["signed_distance"]
        if foot["support"]:
            assert abs(distance) <= PLACEMENT_TOL_M
            np.testing.assert_allclose(foot["foot_position"], old.position, atol=1e-12)
        elif old.contact.signed_distance < CLEARANCE:
            lifted_legs.add(foot["name"])
            # lifted to the clearance, straight up (against gravity), not farther
            assert distance == pytest.approx(CLEARANCE, abs=AT_CLEARANCE)
            np.testing.assert_allclose(foot["foot_position"][:2], old.position[:2], atol=1e-9)
        else:  # already clear: untouched
            np.testing.assert_allclose(foot["foot_position"], old.position, atol=1e-12)
            assert distance == pytest.approx(old.contact.signed_distance, abs=1e-12)
        assert foot["support"] or distance >= CLEARANCE - AT_CLEARANCE
    assert lifted_legs, "the case must lift at least one swing foot"
    # only the lifted legs' joints moved, within their limits; the base stayed
    robot_model = before.robot
    np.testing.assert_allclose(doc["base_position"], before.base_position, atol=1e-15)
    moved = {j for f in lifted_legs for j in robot_model.foot(f).leg_joints}
    old_angles = robot_model.joint_angles(before.q)
    for name, angle in doc["q"].items():
        if name not in moved:
            assert angle == old_angles[name], name
        idx = robot_model.joint_q_index(name)
        lo, hi = (
            robot_model.model.lowerPositionLimit[idx],
            robot_model.model.upperPositionLimit[idx],
        )
        assert lo - 1e-12 <= angle <= hi + 1e-12, name
    assert any(doc["q"][j] != old_angles[j] for j in moved)


def test_keep_joints_keeps_the_support_legs_and_lifts_the_swing_legs(hexapod, flat):
    placement = place(hexapod, flat, ["LF", "RF", "LH"], keep_joints=True)
    angles, stance = hexapod.joint_angles(placement.q), hexapod.joint_angles(hexapod.q_stance)
    for foot in ("LF", "RF", "LH"):
        for joint in hexapod.foot(foot).leg_joints:
            assert angles[joint] == stance[joint]
    for f in placement.feet:
        if not f.support:
            assert f.contact.signed_distance == pytest.approx(CLEARANCE, abs=AT_CLEARANCE)


def test_stability_uses_the_lifted_stance(capsys):
    """``stability`` on the issue's slope stance: exit 0, no foot in the terrain, and the margins
    those of the placement with the swing legs lifted (their mass moved: the com changed)."""
    code, out, err = run_cli(
        capsys, "stability", "hexapod", "--terrain", "slope-10deg", "--support", "LF,RM,LH",
        "--json",
    )  # fmt: skip
    assert code == 0, err
    assert "inside the terrain" not in err
    doc = json.loads(out)
    lifted = place(load_robot("hexapod"), load_terrain("slope-10deg"), ["LF", "RM", "LH"])
    expected = stance_stability(lifted)
    assert doc["margins"]["ssm"]["value"] == pytest.approx(expected.margins["ssm"].value, abs=1e-12)
    np.testing.assert_allclose(doc["com"], expected.com, atol=1e-12)
    unlifted = _unlifted("hexapod", "slope-10deg", "LF,RM,LH", False)
    assert np.linalg.norm(expected.com - unlifted.robot.center_of_mass(unlifted.q)) > 1e-4


def test_a_swing_foot_blocked_by_its_limits_is_climbed_clear(hexapod):
    """On the stairs RF stands 0.1 m inside the first step, 0.01 m from the second riser: the
    straight lift would have to clear that riser's nosing, out of the leg's limits; the climb of
    the signed distance takes the foot clear anyway."""
    stairs = load_terrain("stairs")
    support = ["LF", "RM", "LH"]
    before = place(hexapod, stairs, support, at_xy=(0.7, 0.0), swing_clearance_m=None)
    rf = hexapod.foot_names.index("RF")
    assert before.feet[rf].contact.signed_distance == pytest.approx(-0.1, abs=1e-9)
    placement = place(hexapod, stairs, support, at_xy=(0.7, 0.0))
    assert placement.feet[rf].contact.signed_distance >= CLEARANCE - AT_CLEARANCE
    assert stairs.signed_distance(placement.feet[rf].position) >= CLEARANCE - AT_CLEARANCE


def _stiff_quadruped(tmp_path):
    """The quadruped with RH's joints held within +-0.5 deg of its stance angles."""
    data = shipped("robots", "quadruped")
    leg = next(leg for leg in data["legs"] if leg["name"] == "RH")
    for joint, angle in zip(leg["joints"], leg["stance"], strict=True):
        joint["limits"] = [angle - 0.5, angle + 0.5]
    return write_yaml(tmp_path / "stiff.yaml", data)


def test_unliftable_swing_foot_is_one_line_exit_2(tmp_path, capsys):
    path = _stiff_quadruped(tmp_path)
    code, out, err = run_cli(
        capsys, "place", str(path), "--terrain", "flat", "--support", "LF,RF,LH"
    )
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "swing foot RH" in lines[0] and f"{CLEARANCE:g} m" in lines[0]
    reached = float(lines[0].rsplit("reaches ", 1)[1].split()[0])
    # the claim holds: over a grid of RH's joint box no configuration reaches the clearance
    from legforce import load_robot as load

    robot = load(str(path))
    unlifted = place(robot, load_terrain("flat"), ["LF", "RF", "LH"], swing_clearance_m=None)
    idx = [robot.joint_q_index(j) for j in robot.foot("RH").leg_joints]
    lo, hi = robot.model.lowerPositionLimit[idx], robot.model.upperPositionLimit[idx]
    best = -np.inf
    for values in itertools.product(*(np.linspace(a, b, 9) for a, b in zip(lo, hi, strict=True))):
        q = unlifted.q.copy()
        q[idx] = values
        best = max(best, robot.foot_positions(q)[robot.foot_names.index("RH"), 2])
    assert best < CLEARANCE
    assert 0.0 < reached <= best + 1e-9  # the search got up (to the best corner of the box)
    assert reached == pytest.approx(best, rel=1e-3)


def test_unreachable_clearance_raises_with_the_foot_and_the_height(hexapod, flat):
    """1 m: more than the hip height plus the leg's length (0.05 + 0.15 + 0.20 m)."""
    with pytest.raises(SwingClearanceError) as info:
        place(hexapod, flat, ["LF", "RM", "LH"], swing_clearance_m=1.0)
    assert info.value.foot in {"RF", "LM", "RH"}
    assert info.value.clearance_m == 1.0
    assert 0.0 < info.value.reached_m < 0.1336 + 0.40


def test_negative_clearance_is_refused(hexapod, flat):
    with pytest.raises(PlacementError, match="swing clearance must be >= 0"):
        place(hexapod, flat, ["LF", "RM", "LH"], swing_clearance_m=-0.01)


def test_without_a_clearance_the_old_placement_warns(hexapod, slope, caplog):
    with caplog.at_level(logging.WARNING, logger="legforce.stance.placement"):
        placement = place(hexapod, slope, ["LF", "RM", "LH"], swing_clearance_m=None)
    rf = placement.feet[hexapod.foot_names.index("RF")]
    assert rf.contact.signed_distance < -0.06
    assert "swing foot RF is 0.0608 m inside the terrain" in caplog.text
