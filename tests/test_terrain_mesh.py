"""Triangle-mesh terrain: exact closest points, face normals and signs, rays, bad files, data."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import NORMAL_FD_TOL, ON_SURFACE_TOL_M, fd_normal, load_terrain_tool, run_cli

from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.core.library import data_dir
from legforce.terrain import load_terrain, terrain_from_dict
from legforce.terrain.mesh import TriangleMesh


@pytest.fixture(scope="module")
def rubble() -> TriangleMesh:
    surface = load_terrain("rubble")
    assert isinstance(surface, TriangleMesh)
    return surface


def write_obj(path: Path, vertices, faces) -> None:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in faces]
    path.write_text("\n".join(lines) + "\n")


def mesh_from_obj(tmp_path: Path, vertices, faces, **keys) -> TriangleMesh:
    write_obj(tmp_path / "m.obj", vertices, faces)
    data = {"kind": "mesh", "file": "m.obj"} | keys
    surface = terrain_from_dict(data, source=str(tmp_path / "m.yaml"), source_dir=tmp_path)
    assert isinstance(surface, TriangleMesh)
    return surface


def roof(tmp_path: Path, **keys) -> TriangleMesh:
    """Two faces meeting at a ridge along y at x = 0, z = 0.5, sloping 45 degrees down."""
    vertices = [
        (-1, -1, -0.5),
        (0, -1, 0.5),
        (0, 1, 0.5),
        (-1, 1, -0.5),
        (1, -1, -0.5),
        (1, 1, -0.5),
    ]
    faces = [(0, 1, 2), (0, 2, 3), (1, 4, 5), (1, 5, 2)]
    return mesh_from_obj(tmp_path, vertices, faces, **keys)


def brute_force(surface: TriangleMesh, p: np.ndarray) -> float:
    """Distance to the mesh by dense barycentric sampling of every triangle near ``p``."""
    u, v = np.meshgrid(np.linspace(0, 1, 41), np.linspace(0, 1, 41))
    keep = u + v <= 1
    weights = np.column_stack([1 - u[keep] - v[keep], u[keep], v[keep]])
    centroids = surface.triangles_m.mean(axis=1)
    near = np.linalg.norm(centroids - p, axis=1) < np.linalg.norm(centroids - p, axis=1).min() + 0.3
    samples = np.einsum("sk,tkd->tsd", weights, surface.triangles_m[near]).reshape(-1, 3)
    return float(np.linalg.norm(samples - p, axis=1).min())


def random_points(rng, count: int) -> np.ndarray:
    return rng.uniform([-1.8, -1.8, -0.1], [1.8, 1.8, 0.3], (count, 3))


def test_closest_point_is_exact_and_minimal(rubble):
    rng = np.random.default_rng(21)
    for p in random_points(rng, 40):
        q = rubble.query(p)
        assert abs(rubble.signed_distance(q.point)) <= ON_SURFACE_TOL_M
        assert np.linalg.norm(p - q.point) == pytest.approx(abs(q.signed_distance), abs=1e-12)
        sampled = brute_force(rubble, p)
        assert abs(q.signed_distance) <= sampled + 1e-12
        assert abs(q.signed_distance) >= sampled - 0.005  # 41 samples per edge of ~0.14 m


def test_sign_from_face_normal_both_sides(rubble):
    rng = np.random.default_rng(22)
    for p in random_points(rng, 100):
        sd = rubble.signed_distance(p)
        # the rubble is a height field, so above the highest hit is air
        above = p[2] > rubble.height(p[0], p[1])
        if abs(sd) > 1e-9:
            assert (sd > 0) == above, p


def test_normal_matches_finite_difference_on_face_interiors(rubble):
    import trimesh

    rng = np.random.default_rng(23)
    checked = 0
    for p in random_points(rng, 150):
        face, point, sd = rubble.closest_face(p)
        barycentric = trimesh.triangles.points_to_barycentric(
            rubble.triangles_m[[face]], point[None, :]
        )[0]
        if barycentric.min() < 1e-3 or abs(sd) < 1e-4:
            continue  # on an edge or vertex, or the stencil would straddle the surface
        assert np.allclose(rubble.normal(p), fd_normal(rubble, p), atol=NORMAL_FD_TOL)
        checked += 1
    assert checked > 50


def test_normals_point_up_and_frame_is_right_handed(rubble):
    assert np.all(rubble.face_normals[:, 2] > 0)
    rng = np.random.default_rng(24)
    for p in random_points(rng, 30):
        rotation = rubble.contact(p).rotation
        assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)


def test_vertical_projection_lands_on_surface(rubble):
    rng = np.random.default_rng(25)
    for p in random_points(rng, 40):
        landed = rubble.project_vertical(p)
        assert np.allclose(landed[:2], p[:2])
        assert abs(rubble.signed_distance(landed)) <= ON_SURFACE_TOL_M
    with pytest.raises(TerrainInputError):
        rubble.project_vertical([3.0, 0.0, 1.0])


def test_ridge_edge_choice_and_signs(tmp_path):
    surface = roof(tmp_path)
    left, right = np.array([-1, 0, 1]) / np.sqrt(2), np.array([1, 0, 1]) / np.sqrt(2)
    # face interiors
    q = surface.query([-0.5, 0.2, 0.5])
    assert np.allclose(q.normal, left) and q.signed_distance == pytest.approx(0.5 / np.sqrt(2))
    q = surface.query([0.5, 0.2, -0.5])
    assert np.allclose(q.normal, right) and q.signed_distance == pytest.approx(-0.5 / np.sqrt(2))
    # above the ridge, slightly to the right: closest point the ridge, the more aligned face
    q = surface.query([0.05, 0.3, 1.5])
    assert np.allclose(q.point, [0, 0.3, 0.5])
    assert np.allclose(q.normal, right) and q.signed_distance == pytest.approx(np.hypot(0.05, 1.0))
    # on the ridge itself: the most upward face; both have n_z equal, so the lowest face index
    q = surface.query([0.0, 0.3, 0.5])
    assert q.signed_distance == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(q.normal, left)


def test_scale_translate_and_downward_winding_is_flipped(tmp_path):
    vertices = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    faces = [(0, 2, 1), (0, 3, 2)]  # clockwise from above: normals down in the file
    surface = mesh_from_obj(tmp_path, vertices, faces, scale=2.0, translate=[1.0, 0.0, 0.25])
    q = surface.query([2.0, 1.0, 1.0])
    assert np.allclose(q.normal, [0, 0, 1])
    assert q.signed_distance == pytest.approx(0.75)
    assert surface.height(2.9, 1.9) == pytest.approx(0.25)
    with pytest.raises(TerrainInputError):
        surface.height(3.1, 1.0)


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("notes.stl", "this is a text file, not a mesh\n", "is not a triangle mesh"),
        ("empty.stl", "", "is not a triangle mesh"),
        ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "is not a triangle mesh (no faces)"),
        ("garbage.ply", "\x00\x01ply?\n", "is not a triangle mesh"),
        ("missing.stl", None, "not found"),
        ("mesh.dae", "x", "expected one of"),
    ],
)
def test_bad_mesh_file_raises_description_error(tmp_path, name, content, message):
    if content is not None:
        (tmp_path / name).write_text(content)
    yaml_path = tmp_path / "bad.yaml"
    yaml_path.write_text(f"kind: mesh\nfile: {name}\n")
    with pytest.raises(DescriptionError) as info:
        load_terrain(yaml_path)
    assert info.value.key_path == "file"
    assert message in info.value.problem
    assert str(yaml_path) in str(info.value)


def test_shipped_mesh_is_reproduced_by_the_generator(tmp_path):
    tool = load_terrain_tool()
    tool.write_rubble_stl(tmp_path / "rubble.stl")
    shipped = data_dir("terrain") / "rubble.stl"
    assert (tmp_path / "rubble.stl").read_bytes() == shipped.read_bytes()
    assert shipped.stat().st_size < 200_000


def test_shipped_rubble_vertices_match_the_generator(rubble):
    tool = load_terrain_tool()
    vertices = tool.rubble_vertices()
    for i, j in [(0, 0), (7, 30), (40, 12), (20, 20), (13, 1)]:
        x, y, z = vertices[i, j]
        assert rubble.height(x, y) == pytest.approx(z, abs=1e-7)  # float32 in the STL


def _binary_stl(path: Path, corner: float) -> None:
    """Two triangles of a unit square, one vertex's z at ``corner`` (float32, as exported)."""
    import trimesh

    vertices = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, corner)], dtype=float)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the exporter's normals of inf
        trimesh.Trimesh(vertices, [(0, 1, 2), (0, 2, 3)], process=False).export(path)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("v 0 0 0\nv 1 0 0\nv 1 1 nan\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", "non-finite vertex"),
        ("v 0 0 0\nv 1 0 0\nv 1 1 inf\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", "non-finite vertex"),
        ("v 0 0 0\nv 1 0 0\nv 1 1 1e300\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", "|coordinate| = 1e+300"),
        ("stl", "non-finite vertex"),
        ("stl 3e38", "|coordinate| = 3e+38"),
    ],
    ids=["obj-nan", "obj-inf", "obj-1e300", "stl-inf", "stl-3e38"],
)
def test_a_mesh_with_non_finite_or_overflowing_vertices_is_one_line(capsys, tmp_path, text, needle):
    # trimesh drops non-finite vertices while merging (a hole in the ground) and rounds
    # overflowing ones to integers (a RuntimeWarning): both are refused before
    if text.startswith("stl"):
        name = "m.stl"
        _binary_stl(tmp_path / name, float(text.split()[1]) if " " in text else math.inf)
    else:
        name = "m.obj"
        (tmp_path / name).write_text(text)
    (tmp_path / "t.yaml").write_text(f"kind: mesh\nfile: {name}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", str(tmp_path / "t.yaml"))
    assert (code, out) == (2, "") and len(err.splitlines()) == 1, err
    assert f"{tmp_path / 't.yaml'}: file: {name}" in err and needle in err, err
    assert "Warning" not in err


@pytest.mark.parametrize(
    ("scale", "needle"), [("1e30", "scale: must be less than"), ("1e6", "scale: the scaled")]
)
def test_a_huge_mesh_scale_is_one_line(capsys, tmp_path, scale, needle):
    write_obj(tmp_path / "m.obj", [(0, 0, 0), (1, 0, 0), (1, 1, 0)], [(0, 1, 2)])
    (tmp_path / "t.yaml").write_text(f"kind: mesh\nfile: m.obj\nscale: {scale}\n")
    code, out, err = run_cli(capsys, "place", "hexapod", "--terrain", str(tmp_path / "t.yaml"))
    assert (code, out) == (2, "") and len(err.splitlines()) == 1 and needle in err, err
