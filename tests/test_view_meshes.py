"""The 3-D view's URDF visuals (:mod:`legforce.view.meshes`): each visual where the URDF puts
it (Pinocchio's link frame composed with the visual's ``origin``, computed here from the URDF
text), the vertex-clustering thinning's invariants, and the capsule fallback."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import pytest
import trimesh
from helpers import run_cli, run_installed
from hypothesis import given, settings
from hypothesis import strategies as st
from view_fixtures import VISUALS, dress_minipod, meshed_minipod

from legforce import load_robot, load_terrain
from legforce.forces import solve
from legforce.stance.placement import place
from legforce.view import build_scene, frame_input_of_solution
from legforce.view.meshes import cluster_decimate, visual_meshes


@pytest.fixture(scope="module")
def dressed_minipod(tmp_path_factory) -> Path:
    return dress_minipod(tmp_path_factory.mktemp("minipod"))


def test_each_visual_stands_where_the_urdf_puts_it(dressed_minipod):
    robot = load_robot(dressed_minipod)
    placement = place(robot, load_terrain("wavy"))
    frame = frame_input_of_solution(placement, solve(placement, "qp"))
    scene = build_scene(robot, placement.surface, [frame], "minipod")
    meshes, poses = scene["meshes"], scene["frames"][0]["robot"]["mesh_poses"]
    assert len(meshes) == len(VISUALS) == len(poses)
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    for mesh, pose in zip(meshes, poses, strict=True):
        link = next(name for name in VISUALS if mesh["name"].startswith(name))
        geometry, xyz, rpy, _ = VISUALS[link]
        expected = data.oMf[model.getFrameId(link)] * pin.SE3(
            pin.rpy.rpyToMatrix(*rpy), np.array(xyz)
        )
        rotation = pin.Quaternion(np.asarray(pose[3:])).toRotationMatrix()
        world = np.asarray(mesh["vertices"]) @ rotation.T + np.asarray(pose[:3])
        local = (world - expected.translation) @ expected.rotation  # in the visual's frame
        element = ElementTree.fromstring(geometry)
        if element.tag == "box":
            half = 0.5 * np.array([float(v) for v in element.get("size").split()])
            np.testing.assert_allclose(np.abs(local), np.broadcast_to(half, local.shape), atol=2e-5)
        elif element.tag == "cylinder":
            radius, half_length = float(element.get("radius")), 0.5 * float(element.get("length"))
            assert np.abs(local[:, 2]).max() == pytest.approx(half_length, abs=2e-5)
            assert np.hypot(local[:, 0], local[:, 1]).max() == pytest.approx(radius, abs=2e-5)
        else:
            radius = float(element.get("radius"))
            assert np.linalg.norm(local, axis=1).max() == pytest.approx(radius, abs=2e-5)


def test_a_robot_without_visuals_is_drawn_as_capsules():
    robot = load_robot("minipod")  # the shipped URDF has no <visual>
    assert not visual_meshes(robot, 0.3)
    placement = place(robot, load_terrain("flat"))
    scene = build_scene(
        robot, placement.surface, [frame_input_of_solution(placement, solve(placement, "qp"))], "m"
    )
    assert scene["meshes"] == [] and "mesh_poses" not in scene["frames"][0]["robot"]
    assert len(scene["frames"][0]["robot"]["capsules"]) >= len(robot.feet) * 2


def test_modular_robots_have_no_urdf_visuals():
    assert visual_meshes(load_robot("hexapod"), 0.7) is None


def test_thinning_a_fine_sphere():
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.1)
    cell = 0.01
    vertices, triangles = cluster_decimate(sphere.vertices, sphere.faces, cell)
    assert len(triangles) < len(sphere.faces) / 5
    # every new vertex is a mean of old ones in one cell: within its diagonal of the sphere
    radii = np.linalg.norm(vertices, axis=1)
    assert np.abs(radii - 0.1).max() <= np.sqrt(3) * cell
    # the thinned sphere still closes around the centre: its area within 5 % of the sphere's
    area = trimesh.Trimesh(vertices, triangles, process=False).area
    assert area == pytest.approx(sphere.area, rel=0.05)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    seed=st.integers(0, 2**31 - 1),
    n_vertices=st.integers(3, 200),
    n_triangles=st.integers(1, 300),
    cell=st.floats(1e-3, 0.5),
)
def test_thinning_invariants(seed, n_vertices, n_triangles, cell):
    rng = np.random.default_rng(seed)
    vertices = rng.uniform(-1, 1, (n_vertices, 3))
    triangles = np.array([rng.choice(n_vertices, 3, replace=False) for _ in range(n_triangles)])
    out_v, out_t = cluster_decimate(vertices, triangles, cell)
    assert out_t.ndim == 2 and out_t.shape[1] == 3
    if len(out_t):
        assert out_t.min() >= 0 and out_t.max() < len(out_v)
        assert len(np.unique(out_t)) == len(out_v)  # no vertex left unused
    assert np.all(out_t[:, 0] != out_t[:, 1]) and np.all(out_t[:, 1] != out_t[:, 2])
    assert np.all(out_t[:, 0] != out_t[:, 2])
    assert len(np.unique(np.sort(out_t, axis=1), axis=0)) == len(out_t)  # no repeated face
    # each new vertex lies in a cell that held an old vertex
    old_cells = {tuple(k) for k in np.floor(vertices / cell).astype(int)}
    assert all(tuple(k) in old_cells for k in np.floor(out_v / cell).astype(int))


def test_a_readable_mesh_is_drawn(tmp_path):
    meshes = visual_meshes(load_robot(meshed_minipod(tmp_path)), 0.3)
    assert meshes is not None and len(meshes) == 1
    assert np.abs(meshes[0].vertices_m).max() == pytest.approx(0.05, rel=1e-6)


@pytest.mark.parametrize(
    ("scale", "vertex", "needle"),
    [
        ("1 1 1", float("inf"), "non-finite vertex coordinates"),
        ("1 1 1", float("nan"), "non-finite vertex coordinates"),
        ("1 1 1", 3.0e38, "a vertex 3e+38 m from its frame"),  # float32's largest
        ("1e30 1e30 1e30", None, "scale 1e+30 1e+30 1e+30): a vertex 5e+28 m"),
        ("1e300 1 1", None, "scale 1e+300 1 1): a vertex 5e+298 m"),
        ("1e300 1 1", 3.0e38, "non-finite vertex coordinates"),  # the scaling overflows
    ],
)
def test_a_mesh_with_overflowing_vertices_is_drawn_as_capsules(
    capsys, tmp_path, scale, vertex, needle
):
    robot = meshed_minipod(tmp_path, scale, vertex)
    page = tmp_path / "scene.html"
    with warnings.catch_warnings():
        warnings.simplefilter("always")  # an overflow warning would reach stderr
        code, out, err = run_cli(capsys, "view", str(robot), "--terrain", "flat", "-o", str(page))
    assert code == 0 and "wrote" in out, err
    assert len(err.splitlines()) == 1, err  # the warning, nothing else
    assert "URDF visuals not read (visual base_0 (part.stl" in err, err
    assert needle in err and "drawn as capsules" in err
    scene = json.loads(
        re.search(r'id="legforce-scene">(.*?)</script>', page.read_text(), re.S)
        .group(1)
        .replace("<\\/", "</"),
        parse_constant=lambda name: pytest.fail(f"non-finite {name} in the scene"),
    )
    assert scene["meshes"] == [] and scene["frames"][0]["robot"]["capsules"]


def test_what_the_cpp_readers_print_is_not_shown(tmp_path):
    # urdfdom prints "Error: ... at line 93 in /project/urdfdom/..." on stderr for a malformed
    # colour, and reads the URDF all the same: the run succeeds and says nothing of it
    robot = meshed_minipod(tmp_path)
    urdf = tmp_path / "minipod.urdf"
    text = urdf.read_text().replace(
        'scale="1 1 1" />',
        'scale="1 1 1" /></geometry><material name="m"><color rgba="1 x" /></material><geometry>',
    )
    assert 'rgba="1 x"' in text
    urdf.write_text(text.replace("<geometry></geometry>", ""))
    result = run_installed("view", str(robot), "--terrain", "flat", "-o", str(tmp_path / "v.html"))
    assert result.returncode == 0, result.stderr
    assert "Error:" not in result.stderr and "urdfdom" not in result.stderr, result.stderr
    assert "wrote" in result.stdout
