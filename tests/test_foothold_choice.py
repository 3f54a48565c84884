"""Footholds a robot would choose (issue 25, item 2): a support foot whose nominal foothold is
an edge or a steep face moves to the nearest acceptable one within reach, away from edges, or a
warning names it; ``footholds="nominal"`` keeps the nominal ones."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from legforce import load_robot, load_terrain, place
from legforce.core.errors import LegforceError
from legforce.core.library import data_package_available
from legforce.stance.footholds import FOOTHOLD_SEARCH_M, FOOTHOLD_SLOPE_MAX_DEG, best_foothold

UP = np.array([0.0, 0.0, 1.0])


def _tilts(placement) -> dict[str, float]:
    """Each support foot's contact normal from the vertical [deg]."""
    return {
        f.name: float(np.degrees(np.arccos(np.clip(f.contact.normal @ UP, -1.0, 1.0))))
        for f in placement.feet
        if f.support
    }


def _scan(robot_name: str, terrain: str, xs, caplog) -> int:
    """Place at every x of ``xs``: each support foot on ground within the limit, or named in a
    warning; the count of stances placed."""
    robot, surface = load_robot(robot_name), load_terrain(terrain)
    placed = 0
    for x in xs:
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="legforce"):
            try:
                placement = place(robot, surface, at_xy=(float(x), 0.0))
            except LegforceError:
                continue  # out of reach there: no stance, nothing to check
        placed += 1
        warned = " ".join(r.getMessage() for r in caplog.records)
        for foot, tilt in _tilts(placement).items():
            assert tilt <= FOOTHOLD_SLOPE_MAX_DEG + 1e-6 or f"foot {foot} stands" in warned, (
                robot_name, terrain, x, foot, tilt
            )  # fmt: skip
    return placed


@pytest.mark.parametrize("terrain", ["stairs", "stairs-165x280"])
@pytest.mark.parametrize("robot", ["hexapod", "quadruped", "minipod"])
def test_on_stairs_every_support_foot_stands_on_a_tread(robot, terrain, caplog):
    assert _scan(robot, terrain, np.arange(0.0, 1.25, 0.05), caplog) >= 10


@pytest.mark.parametrize("robot", ["hexapod", "quadruped"])
def test_on_rubble_every_support_foot_within_the_slope_or_named(robot, caplog):
    assert _scan(robot, "rubble", np.linspace(-0.4, 0.4, 9), caplog) >= 5


def test_on_flat_ground_the_nominal_foothold_stays():
    choice = best_foothold(load_terrain("flat"), 0.3, -0.2, 0.02, UP)
    assert choice.acceptable and choice.moved_m == 0.0
    assert np.allclose(choice.point, [0.3, -0.2, 0.0])


def test_beside_a_nosing_the_foot_moves_to_a_flat_patch_within_reach():
    """A 2 cm ball dropped over a stair's edge rests on the edge (its normal far from the
    vertical); the choice moves it at most FOOTHOLD_SEARCH_M to a tread, with flat ground a
    sole offset around it."""
    stairs = load_terrain("stairs")
    edge_x = next(
        x for x in np.arange(0.0, 2.0, 0.001) if stairs.height(x + 0.001, 0) > stairs.height(x, 0)
    )
    choice = best_foothold(stairs, edge_x + 0.002, 0.0, 0.02, UP)
    assert choice.nominal_tilt_deg > FOOTHOLD_SLOPE_MAX_DEG
    assert choice.acceptable and choice.tilt_deg <= 1e-6
    assert 0.0 < choice.moved_m <= FOOTHOLD_SEARCH_M


@pytest.mark.filterwarnings("ignore:robot anymal_c. leg sections estimated")
@pytest.mark.skipif(
    not data_package_available("example-robot-data"),
    reason="example-robot-data is not installed (pip install legforce[robots])",
)
def test_anymal_c_front_feet_leave_the_second_steps_nosing(caplog):
    """The case of the issue: ANYmal C at x = 0.7 m put both front feet on the nosing (normal
    79 deg from the vertical); now on a tread, mirror-symmetric; nominal keeps the old stance."""
    robot, stairs = load_robot("anymal_c"), load_terrain("stairs")
    nominal = _tilts(place(robot, stairs, at_xy=(0.7, 0.0), footholds="nominal"))
    assert nominal["LF"] > 70.0 and nominal["RF"] > 70.0
    with caplog.at_level(logging.INFO, logger="legforce"):
        chosen = place(robot, stairs, at_xy=(0.7, 0.0))
    assert max(_tilts(chosen).values()) <= 1e-6
    feet = {f.name: f.position for f in chosen.feet}
    assert np.allclose(feet["LF"] * [1, -1, 1], feet["RF"], atol=1e-9)
    assert any("foot LF moved" in r.getMessage() for r in caplog.records)


def test_the_cli_takes_footholds_nominal(capsys):
    """The hexapod at x = 0.8 m: its middle feet's nominal points fall on the first riser's
    foot (normal 45 deg from the vertical); --footholds nominal keeps them there, the default
    moves them onto the tread."""
    from helpers import run_cli

    stance = ["place", "hexapod", "--terrain", "stairs", "--at", "0.8,0"]
    rows = {}
    for choice in ("nominal", "best"):
        code, out, _ = run_cli(capsys, *stance, "--footholds", choice)
        assert code == 0
        rows[choice] = next(line.split() for line in out.splitlines() if line.startswith("LM "))
    assert rows["nominal"][5:8] == ["-0.707", "0.000", "0.707"]
    assert rows["best"][5:8] == ["0.000", "0.000", "1.000"]
    code, _, err = run_cli(capsys, "place", "hexapod", "--terrain", "flat", "--footholds", "x")
    assert code == 2 and "--footholds" in err


def test_kept_joints_leave_the_footholds_to_the_angles(caplog):
    """With keep_joints the feet stand where the kept angles put them: nothing is chosen, and
    nothing is logged as moved."""
    robot, stairs = load_robot("hexapod"), load_terrain("stairs")
    with caplog.at_level(logging.INFO, logger="legforce"):
        kept = place(robot, stairs, at_xy=(0.8, 0.0), keep_joints=True)
        nominal = place(robot, stairs, at_xy=(0.8, 0.0), keep_joints=True, footholds="nominal")
    assert np.array_equal(kept.q, nominal.q)
    assert not any("moved" in r.getMessage() for r in caplog.records)
