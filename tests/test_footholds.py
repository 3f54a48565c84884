"""Footholds of ball feet (legforce/stance/footholds.py): the ball fits where the vertical
projection
is kept, is lowered over the nominal point beside a riser (and for planar legs), and a swing
foot's ball clears the stairs; a support sole off the terrain is refused, never returned.

Checked with the terrain's own queries only (signed distance, nearest point, normal), not with
the placement's bookkeeping; runs without example-robot-data (the minipod with ball feet).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_cli, shipped, write_yaml

import legforce.stance.placement as placement_module
from legforce import load_robot, load_terrain
from legforce.core.errors import PlacementError, ReachError
from legforce.core.library import data_dir
from legforce.stance.footholds import (
    ball_foothold,
    centred_swing_sole,
    planar_feet,
    swing_sole_height,
)
from legforce.stance.placement import place

TOL_M = 1e-9
STAIRS = shipped("terrain", "stairs")
RISER_X = float(STAIRS["start"])  # the first riser [m]


def _ball_touches(surface, sole: np.ndarray, radius: float) -> np.ndarray:
    """Assert the sole on the terrain and its ball (centre ``sole + r n``) tangent to it, not
    cutting in anywhere; returns the centre."""
    assert abs(surface.signed_distance(sole)) <= TOL_M
    centre = sole + radius * surface.normal(sole)
    assert abs(surface.signed_distance(centre) - radius) <= TOL_M
    return centre


@pytest.mark.parametrize("terrain", ["flat", "slope-10deg", "wavy"])
def test_smooth_terrain_keeps_the_vertical_projection(terrain):
    surface = load_terrain(terrain)
    for x, y in [(0.0, 0.0), (0.31, -0.17), (-0.4, 0.25)]:
        sole = ball_foothold(surface, x, y, 0.02)
        np.testing.assert_array_equal(sole, [x, y, surface.height(x, y)])
        _ball_touches(surface, sole, 0.02)


@pytest.mark.parametrize("radius", [0.0075, 0.02, 0.04])
def test_beside_a_riser_the_ball_is_lowered_over_the_point(radius):
    """Across the first riser (floor before it, tread after it): every foothold's ball touches
    the terrain without cutting in; where the vertical projection's ball would cut into the
    riser, its centre lies over the nominal point, above the nosing."""
    surface = load_terrain("stairs")
    lowered = 0
    for x in RISER_X + np.linspace(-1.5 * radius, 1.5 * radius, 13):
        sole = ball_foothold(surface, float(x), 0.1, radius)
        centre = _ball_touches(surface, sole, radius)
        vertical = np.array([x, 0.1, surface.height(float(x), 0.1)])
        if not np.array_equal(sole, vertical):
            lowered += 1
            np.testing.assert_allclose(centre[:2], [x, 0.1], rtol=0, atol=TOL_M)
            assert x < RISER_X and centre[2] > STAIRS["riser_height"]  # resting on the nosing
    assert lowered > 0


def test_planar_legs_keep_the_ball_centre_over_the_nominal_point():
    surface = load_terrain("wavy")
    for x, y in [(0.13, 0.2), (-0.3, -0.07)]:
        sole = ball_foothold(surface, x, y, 0.016, drop=True)
        centre = _ball_touches(surface, sole, 0.016)
        np.testing.assert_allclose(centre[:2], [x, y], rtol=0, atol=TOL_M)
        swing = centred_swing_sole(surface, x, y, float(sole[2]), 0.0, 0.016)
        centre = swing + 0.016 * surface.normal(swing)
        np.testing.assert_allclose(centre[:2], [x, y], rtol=0, atol=1e-12)
        assert surface.signed_distance(centre) >= 0.016 - TOL_M  # clear, even without an arch


@pytest.mark.parametrize("radius", [0.0, 0.02, 0.04])
def test_a_swing_ball_clears_the_riser(radius):
    """A swing sole at ``swing_sole_height`` over points across the riser, arch 0 or 5 mm: its
    ball (centre ``sole + r n``) is clear of the terrain; a point foot keeps ``h + arch``."""
    surface = load_terrain("stairs")
    for arch in (0.0, 0.005):
        for x in RISER_X + np.linspace(-0.1, 0.1, 41):
            z = swing_sole_height(surface, float(x), 0.0, arch, radius)
            sole = np.array([x, 0.0, z])
            if radius == 0.0:
                assert z == surface.height(float(x), 0.0) + arch
            centre = sole + radius * surface.normal(sole)
            assert surface.signed_distance(centre) >= radius - TOL_M, (x, arch)


def _minipod_with_balls(tmp_path, radius: float):
    data = shipped("robots", "minipod")
    data["urdf"] = str(data_dir("robots") / "minipod.urdf")
    data["feet"] = [dict(f, radius=radius) for f in data["feet"]]
    return load_robot(write_yaml(tmp_path / "robot.yaml", data))


def test_no_planar_leg_on_the_shipped_robots():
    for name in ("hexapod", "quadruped", "minipod"):
        assert planar_feet(load_robot(name)) == frozenset()


def test_a_support_sole_in_the_riser_is_refused_never_returned(tmp_path, monkeypatch, capsys):
    """The minipod's front feet 1 cm before the first riser with 3 cm balls: the placement either
    stands honestly (every sole on the terrain, no ball cutting in) or names why it cannot;
    with the old rule (the vertical projection whatever the ball) the ball cuts into the riser,
    and that is refused with one line naming the foot, exit 2."""
    robot = _minipod_with_balls(tmp_path, 0.03)
    stairs = load_terrain("stairs")
    at = (RISER_X - 0.01 - 0.12, 0.0)  # front feet 0.12 m ahead of the centroid
    try:
        stance = place(robot, stairs, at_xy=at)
    except (ReachError, PlacementError):
        pass  # the nosing is out of the leg's reach: said, not faked
    else:
        for foot in stance.feet:
            _ball_touches(stairs, foot.position, 0.03)

    def vertical(surface, x, y, radius, drop=False):
        return np.array([x, y, surface.height(x, y)])

    monkeypatch.setattr(placement_module, "ball_foothold", vertical)
    # the ball nearer than its radius to the riser: that face, not the sole, would be the contact
    # (the nominal footholds, where the old rule applies: footholds="best" moves such a foot)
    with pytest.raises(PlacementError, match=r"foot FL: its ball foot of radius 0.03 m enters"):
        place(robot, stairs, at_xy=at, footholds="nominal")
    code, out, err = run_cli(
        capsys, "place", str(tmp_path / "robot.yaml"), "--terrain", "stairs", "--at",
        f"{at[0]!r},0", "--footholds", "nominal",
    )  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1 and "enters terrain stairs" in err


def test_a_straight_3_joint_leg_is_not_planar(tmp_path):
    """The minipod with every joint at 0 (legs straight: each foot Jacobian singular there) is not
    taken for planar: its legs move the foot in every direction away from that pose."""
    from legforce.stance.footholds import _rank_deficient_feet

    data = shipped("robots", "minipod")
    data["urdf"] = str(data_dir("robots") / "minipod.urdf")
    data["stance"] = {}
    straight = load_robot(write_yaml(tmp_path / "robot.yaml", data))
    assert np.all(straight.q_stance[7:] == 0.0)  # every joint at 0 (revolute: one coordinate)
    assert _rank_deficient_feet(straight, straight.q_stance) == frozenset(straight.foot_names)
    assert planar_feet(straight) == frozenset()
