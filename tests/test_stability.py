"""Static stability margins against closed forms and independent numerics."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli, run_installed

from legforce import place
from legforce.core.errors import AnalysisError, PlacementError
from legforce.stability.margins import stability_margins, stance_stability
from legforce.terrain.plane import Plane, normal_from_slope
from legforce.terrain.surface import FrictionMap

G = np.array([0.0, 0.0, -9.81])
SQUARE = {"A": np.array([1.0, 1.0, 0.0]), "B": np.array([-1.0, 1.0, 0.0]),
          "C": np.array([-1.0, -1.0, 0.0]), "D": np.array([1.0, -1.0, 0.0])}  # fmt: skip


def energy_by_rotation(points, a, b, com):
    """Rise of the com when turned about the edge a-b to its highest point (numerical)."""
    axis = (points[b] - points[a]) / np.linalg.norm(points[b] - points[a])
    r = com - points[a]
    angles = np.linspace(-np.pi, np.pi, 200001)
    # Rodrigues rotation of r about the axis
    rotated = (np.outer(np.cos(angles), r) + np.outer(np.sin(angles), np.cross(axis, r))
               + np.outer(1 - np.cos(angles), axis * axis.dot(r)))  # fmt: skip
    return rotated[:, 2].max() - r[2]


def test_square_with_com_at_centre():
    report = stability_margins(SQUARE, np.array([0.0, 0.0, 0.5]), 10.0, G)
    assert report.margins["ssm"].value == pytest.approx(1.0)  # half the side
    assert report.margins["longitudinal"].value == pytest.approx(1.0)
    h = np.hypot(1.0, 0.5) - 0.5  # closed form: sqrt(d^2 + H^2) - H
    assert report.margins["energy_normalized"].value == pytest.approx(h, rel=1e-12)
    assert report.margins["energy"].value == pytest.approx(10 * 9.81 * h, rel=1e-12)
    theta = np.arctan2(1.0, 0.5)  # force-angle: angle between the weight and the axis normal
    assert report.margins["force_angle"].value == pytest.approx(theta * 1.0 * 98.1, rel=1e-12)
    assert report.stable and set(report.polygon_feet) == set(SQUARE)


def test_margins_change_sign_outside():
    report = stability_margins(SQUARE, np.array([1.2, 0.3, 0.5]), 10.0, G)
    assert report.margins["ssm"].value == pytest.approx(-0.2)
    assert report.margins["ssm"].critical_edge == ("D", "A")
    for name in ("longitudinal", "energy", "force_angle"):
        assert report.margins[name].value < 0
    assert not report.stable


def test_on_a_slope_the_projection_follows_gravity():
    """Feet on a 20 deg plane; the com 0.4 m above the centre along the surface normal. Its
    projection along gravity is 0.4 sin(20 deg) downhill of the centre, so the margin to the
    downhill edge shrinks by that much, not by 0 (as a projection along the normal would give)."""
    slope = np.radians(20.0)
    normal = np.array([-np.sin(slope), 0.0, np.cos(slope)])
    along = np.array([np.cos(slope), 0.0, np.sin(slope)])
    side = np.array([0.0, 1.0, 0.0])
    feet = {n: sx * along + sy * side for n, (sx, sy) in
            {"A": (1, 1), "B": (-1, 1), "C": (-1, -1), "D": (1, -1)}.items()}  # fmt: skip
    com = 0.4 * normal
    report = stability_margins(feet, com, 5.0, G)
    downhill_gap = np.cos(slope) - 0.4 * np.sin(slope)  # plan distance to the lower edge
    assert report.margins["ssm"].value == pytest.approx(downhill_gap, rel=1e-12)
    assert set(report.margins["ssm"].critical_edge) == {"B", "C"}


@pytest.mark.parametrize("slope_deg", [0.0, 15.0])
def test_energy_margin_against_rotation_about_every_edge(slope_deg):
    slope = np.radians(slope_deg)
    R = np.array([[np.cos(slope), 0, -np.sin(slope)], [0, 1, 0], [np.sin(slope), 0, np.cos(slope)]])
    corners = {"A": (0.6, 0.4), "B": (-0.5, 0.4), "C": (-0.5, -0.3), "D": (0.6, -0.3)}
    feet = {n: R @ np.array([x, y, 0.0]) for n, (x, y) in corners.items()}
    com = R @ np.array([0.1, 0.05, 0.35])
    report = stability_margins(feet, com, 7.0, G)
    names = list(feet)
    points = np.array([feet[n] for n in names])
    ring = report.polygon_feet
    pairs = zip(ring, ring[1:] + ring[:1], strict=True)
    edges = [(names.index(a), names.index(b)) for a, b in pairs]
    expected = min(energy_by_rotation(points, a, b, com) for a, b in edges)
    assert report.margins["energy_normalized"].value == pytest.approx(expected, abs=1e-8)


def test_undefined_margins_are_clear_errors():
    with pytest.raises(PlacementError, match="at least 3 support feet, got 2"):
        stability_margins({"A": SQUARE["A"], "B": SQUARE["B"]}, np.zeros(3), 1.0, G)
    line = {"A": np.array([0.0, 0, 0]), "B": np.array([1.0, 0, 0]), "C": np.array([2.0, 0, 0])}
    with pytest.raises(AnalysisError, match="collinear"):
        stability_margins(line, np.zeros(3), 1.0, G)


def test_hexapod_tripod_on_a_slope(hexapod):
    surface = Plane(name="p", friction=FrictionMap(0.6), point=np.zeros(3),
                    unit_normal=normal_from_slope(10.0, 0.0))  # fmt: skip
    report = stance_stability(place(hexapod, surface, support=["LF", "RM", "LH"]))
    assert report.stable and report.margins["ssm"].value > 0.05


def test_cli_stability_json(capsys):
    code, out, err = run_cli(capsys, "stability", "hexapod", "--terrain", "slope-10deg", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert {"com", "support_polygon", "margins", "stable"} <= set(doc)
    for name in ("ssm", "longitudinal", "energy", "energy_normalized", "force_angle"):
        assert {"value", "unit", "critical_edge"} <= set(doc["margins"][name])
        assert len(doc["margins"][name]["critical_edge"]) == 2


def test_cli_fewer_than_three_feet_is_one_line():
    result = run_installed("stability", "hexapod", "--terrain", "flat", "--support", "LF,RF")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "at least 3 support feet" in result.stderr


@pytest.mark.parametrize(("at", "tips"), [("0.3,0.3", True), ("0,0", False)])
def test_a_load_that_tips_the_stance_makes_it_unstable(capsys, at, tips):
    """Three feet with the centre of mass just inside (ssm 0.15 mm): 50 N pressing at (0.3,
    0.3), outside the support triangle, tips the stance about RF-LH; at its centroid it does
    not. The verdict agrees with the exact QP feasibility (a Farkas certificate: no foot forces
    exist, even with unlimited friction, that hold the stance without pulling)."""
    stance = ["quadruped", "--terrain", "flat", "--support", "RF,LH,RH"]
    load = ["--load", f"0,0,-50@{at},0.2"]
    code, out, _ = run_cli(capsys, "stability", *stance, *load, "--json")
    assert code == 0
    report = json.loads(out)
    assert report["margins"]["ssm"]["value"] > 0  # the centre of mass alone is inside
    assert report["stable"] is (not tips)
    assert (report["margins"]["force_angle"]["value"] < 0) is tips
    code, _, err = run_cli(capsys, "solve", *stance, *load, "--method", "qp", "--json")
    assert (code == 1 and "Farkas certificate" in err) is tips
