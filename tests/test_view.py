"""``legforce view``: the 3-D scene's data against independent computations (Pinocchio's joint
origins, the solver's forces, the stability module's polygon, the terrain's own height), the
page's self-containedness, and the command line (gait frames, bad input, atomic output).

The page's rendering in a real browser is tested in ``test_view_browser.py``.
"""

from __future__ import annotations

import itertools
import json
import re

import numpy as np
import pinocchio as pin
import pytest
from helpers import run_cli

from legforce import load_robot, load_terrain
from legforce.forces import solve
from legforce.stability.margins import stance_stability
from legforce.stance.placement import place
from legforce.view import build_scene, frame_input_of_solution, page_html
from legforce.view.scene import ARROW_SOLE_RADII, ARROW_SPAN_FRACTION, DIGITS
from legforce.view.terrain_patch import terrain_patch

REL = 10.0 ** (1 - DIGITS)  # the page keeps DIGITS significant digits
ROUNDING_M = 1e-6  # what that leaves of coordinates below 10 m (and of forces below 10 N) [m]


def page_scene(html_text: str) -> dict:
    """The scene as the page carries it (its JSON script element), parsed strictly: a NaN or
    an infinity in it fails the parse."""
    match = re.search(
        r'<script type="application/json" id="legforce-scene">(.*?)</script>', html_text, re.S
    )
    assert match, "the page has no scene data"

    def no_constant(name: str) -> None:
        raise AssertionError(f"non-finite JSON number {name}")

    return json.loads(match.group(1).replace("<\\/", "</"), parse_constant=no_constant)


@pytest.fixture(scope="module", params=[("hexapod", "rubble"), ("quadruped", "wavy")])
def stance(request):
    robot_name, terrain_name = request.param
    robot, surface = load_robot(robot_name), load_terrain(terrain_name)
    placement = place(robot, surface)
    solution = solve(placement, "flexibility")
    scene = build_scene(robot, surface, [frame_input_of_solution(placement, solution)], "t")
    return placement, solution, page_scene(page_html(scene))


def test_the_contacts_carry_the_solvers_forces(stance):
    placement, solution, scene = stance
    frame = scene["frames"][0]
    by_foot = solution.forces_world_by_foot
    weight = solution.load.weight_N
    assert {c["foot"] for c in frame["contacts"]} == set(placement.support)
    for contact in frame["contacts"]:
        np.testing.assert_allclose(
            contact["force_N"], by_foot[contact["foot"]], rtol=REL, atol=REL * weight
        )
        foot = next(f for f in placement.feet if f.name == contact["foot"])
        np.testing.assert_allclose(contact["point"], foot.position, atol=ROUNDING_M)
        np.testing.assert_allclose(contact["normal"], foot.contact.normal, atol=ROUNDING_M)
        assert contact["mu"] == pytest.approx(foot.mu)
    # the drawn forces hold the weight (to the page's rounding) and the residual is the solver's
    total = np.sum([c["force_N"] for c in frame["contacts"]], axis=0)
    np.testing.assert_allclose(total, -solution.load.force, atol=len(by_foot) * REL * weight)
    assert frame["residual"] == pytest.approx(solution.residual.relative, rel=REL)
    assert frame["residual"] <= 1e-9
    assert weight > 0


def test_the_arrow_scale(stance):
    """The longest arrow is a fixed fraction of the span (the scale bar that says how long a
    newton is, drawn by the viewer at every zoom, is checked in the browser test)."""
    placement, solution, scene = stance
    largest = max(np.linalg.norm(f) for f in solution.forces_world)
    sole = max(f.sole_m for f in placement.robot.feet)
    length = max(ARROW_SPAN_FRACTION * scene["span_m"], ARROW_SOLE_RADII * sole)
    assert scene["scale"]["m_per_N"] * largest == pytest.approx(length, rel=REL)


def test_the_support_polygon_and_centre_of_mass(stance):
    placement, _, scene = stance
    frame = scene["frames"][0]
    report = stance_stability(placement)
    np.testing.assert_allclose(frame["polygon"], report.polygon_points, atol=ROUNDING_M)
    com = placement.robot.center_of_mass(placement.q)
    np.testing.assert_allclose(frame["com"], com, atol=ROUNDING_M)
    # the projection is along gravity, onto the polygon's mean plane
    g = placement.surface.gravity / np.linalg.norm(placement.surface.gravity)
    drop = np.asarray(frame["com_projection"]) - com
    assert np.linalg.norm(np.cross(drop, g)) <= 10 * ROUNDING_M
    level = np.mean(report.polygon_points, axis=0)
    assert np.dot(np.asarray(frame["com_projection"]) - level, g) == pytest.approx(
        0.0, abs=10 * ROUNDING_M
    )
    assert frame["ssm_m"] == pytest.approx(report.margins["ssm"].value, rel=REL)


def test_the_robot_solids_follow_pinocchio(stance):
    """Capsules run between the leg's joint origins and end at the foot frame (Pinocchio's
    forward kinematics, computed here); each sole sphere touches the terrain at the sole."""
    placement, _, scene = stance
    robot = placement.robot
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    solids = scene["frames"][0]["robot"]
    for foot in robot.feet:
        points = [data.oMi[model.getJointId(j)].translation for j in foot.leg_joints]
        points.append(data.oMf[foot.frame_id].translation)
        expected = [(a, b) for a, b in itertools.pairwise(points) if np.linalg.norm(b - a) > 1e-6]
        drawn = [c for c in solids["capsules"] if c["foot"] == foot.name]
        assert len(drawn) == len(expected)
        for capsule, (a, b) in zip(drawn, expected, strict=True):
            np.testing.assert_allclose(capsule["a"], a, atol=ROUNDING_M)
            np.testing.assert_allclose(capsule["b"], b, atol=ROUNDING_M)
        sole = next(s for s in solids["soles"] if s["foot"] == foot.name)
        placed = next(f for f in placement.feet if f.name == foot.name)
        bottom = np.asarray(sole["center"]) - sole["radius"] * placed.contact.normal
        if placed.support:
            distance = placement.surface.signed_distance(bottom)
            assert abs(distance) <= 10 * ROUNDING_M
    # the platform's hull holds every hip
    hull = np.asarray(solids["body"]["vertices"])
    hips = np.array([data.oMi[model.getJointId(f.leg_joints[0])].translation for f in robot.feet])
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    assert np.all(hips >= lo - ROUNDING_M) and np.all(hips <= hi + ROUNDING_M)


@pytest.mark.parametrize(
    "terrain_name",
    ["flat", "slope-10deg", "wavy", "stairs", "rubble", "bowl", "saddle", "heightmap"],
)
def test_the_terrain_patch_lies_on_the_terrain(terrain_name):
    surface = load_terrain(terrain_name)
    patch = terrain_patch(surface, np.array([-0.6, -0.5]), np.array([1.4, 0.5]), cells=40)
    positions, triangles = np.asarray(patch["positions"]), np.asarray(patch["triangles"])
    assert len(triangles) > 0
    assert triangles.min() >= 0 and triangles.max() < len(positions)
    distances = np.array([surface.signed_distance(p) for p in positions])
    assert np.abs(distances).max() <= 1e-9
    # counter-clockwise seen from the air: every face's normal points up (risers stand on edge)
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    assert np.all(normals[:, 2] >= -1e-12 * np.linalg.norm(normals, axis=1))


def test_the_page_is_self_contained(stance):
    _, _, scene = stance
    robot = load_robot("hexapod")
    surface = load_terrain("flat")
    placement = place(robot, surface)
    text = page_html(
        build_scene(robot, surface, [frame_input_of_solution(placement, solve(placement))], "x")
    )
    # nothing is loaded from elsewhere: no src/href attribute, no module import, no link tag
    assert not re.search(r"<(script|img|link|iframe)[^>]*\s(src|href)\s*=", text, re.I)
    assert "<link" not in text.lower()
    assert text.count("<script") == 3  # the scene's JSON, three.js, the viewer
    assert "LEGFORCE_THREE" in text and "legforce-scene/1" in text
    assert scene["units"]["length"] == "m" and scene["units"]["force"] == "N"


# -- the command line -----------------------------------------------------------------------------


def test_view_writes_one_page(tmp_path, capsys):
    out = tmp_path / "scene.html"
    code, stdout, stderr = run_cli(capsys, "view", "hexapod", "--terrain", "rubble", "-o", str(out))
    assert code == 0, stderr
    assert "wrote" in stdout and out.is_file()
    scene = page_scene(out.read_text())
    assert len(scene["frames"]) == 1 and scene["robot"] == "hexapod"
    assert scene["terrain_name"] == "rubble"
    assert [p.name for p in tmp_path.iterdir()] == ["scene.html"]  # no temporary file left


def test_view_carries_the_notes_of_a_surprising_answer(tmp_path, capsys):
    """On a 10 degree slope the pinned legs' T/(mu N) reaches 0.99: the page says why under its
    table, the same note as ``solve`` prints; on flat ground it has nothing to explain."""
    from legforce.report.notes import force_notes

    for terrain, expect_note in (("slope-10deg", True), ("flat", False)):
        out = tmp_path / f"{terrain}.html"
        code, _, stderr = run_cli(capsys, "view", "hexapod", "--terrain", terrain, "-o", str(out))
        assert code == 0, stderr
        notes = page_scene(out.read_text())["frames"][0]["notes"]
        placement = place(load_robot("hexapod"), load_terrain(terrain))
        assert notes == force_notes(solve(placement, "flexibility"))
        assert bool(notes) == expect_note
        assert all("--method" in n for n in notes)


def test_view_gait_has_a_frame_per_instant(tmp_path, capsys):
    out = tmp_path / "gait.html"
    walk = ["quadruped", "--terrain", "flat", "--gait", "wave", "--instants", "8", "--method", "qp"]
    code, _, stderr = run_cli(capsys, "view", *walk, "-o", str(out))
    assert code == 0, stderr
    scene = page_scene(out.read_text())
    times = [f["time_s"] for f in scene["frames"]]
    assert len(times) == 8 and np.all(np.diff(times) > 0)
    code, _, stderr = run_cli(capsys, "gait", *walk, "-o", str(tmp_path / "g"))
    assert code == 0, stderr
    rows = json.loads((tmp_path / "g" / "gait.json").read_text())["instants"]
    for frame, row in zip(scene["frames"], rows, strict=True):
        assert frame["time_s"] == pytest.approx(row["time"])
        assert sorted(c["foot"] for c in frame["contacts"]) == sorted(row["support"])
        for c in frame["contacts"]:
            np.testing.assert_allclose(c["force_N"], row["forces_world_N"][c["foot"]], rtol=REL)


#: a gait's view (its options refuse the one-stance ones)
VIEW_GAIT = ["view", "hexapod", "--terrain", "flat", "--gait", "tripod"]


@pytest.mark.parametrize(
    "args, says",
    [
        (["view", "hexapod", "--terrain", "flat", "-o", "scene.txt"], "expected an .html"),
        ([*VIEW_GAIT, "--support", "LF,RF,LH", "-o", "s.html"], "--support: not used with --gait"),
        ([*VIEW_GAIT, "--cone", "exact", "-o", "s.html"], "--cone: not used with --gait"),
        (["view", "hexapodd", "--terrain", "flat", "-o", "s.html"], "hexapodd"),
        (["view", "hexapod", "--terrain", "flat", "--gait", "trot", "-o", "s.html"], "trot"),
    ],
)
def test_view_bad_input_is_one_line(tmp_path, capsys, monkeypatch, args, says):
    monkeypatch.chdir(tmp_path)
    code, _, stderr = run_cli(capsys, *args)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and says in lines[0], stderr
    assert "Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []


def test_view_refuses_to_overwrite_its_input(tmp_path, capsys):
    robot = tmp_path / "robot.html"
    robot.write_text("kind: x\n")
    code, _, stderr = run_cli(capsys, "view", str(robot), "--terrain", "flat", "-o", str(robot))
    assert code == 2, stderr
    assert robot.read_text() == "kind: x\n"


def test_report_links_its_scene(tmp_path, capsys):
    code, _, stderr = run_cli(
        capsys, "report", "hexapod", "--terrain", "flat", "-o", str(tmp_path / "r")
    )
    assert code == 0, stderr
    md = (tmp_path / "r" / "report.md").read_text()
    assert "[scene.html](scene.html)" in md
    scene = page_scene((tmp_path / "r" / "scene.html").read_text())
    assert scene["frames"][0]["label"].startswith("flexibility")
