"""Height-map terrain: closest points, normals, extent and grid-file errors, provenance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import NORMAL_FD_TOL, ON_SURFACE_TOL_M, fd_normal, load_terrain_tool

from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.core.library import data_dir
from legforce.terrain import load_terrain, terrain_from_dict
from legforce.terrain.heightmap import HeightMap


@pytest.fixture(scope="module")
def bumps() -> HeightMap:
    surface = load_terrain("heightmap")
    assert isinstance(surface, HeightMap)
    return surface


def steep_map(tmp_path: Path) -> HeightMap:
    """A map with real curvature (bumps of 0.3 m over 1 m) so closest points are not trivial."""
    x = np.linspace(-1.0, 1.0, 21)
    xx, yy = np.meshgrid(x, x)
    z = 0.3 * np.sin(2.5 * xx) * np.cos(2.0 * yy)
    np.save(tmp_path / "steep.npy", z)
    data = {"kind": "heightmap", "file": "steep.npy", "x": [-1, 1], "y": [-1, 1]}
    surface = terrain_from_dict(data, source=str(tmp_path / "steep.yaml"), source_dir=tmp_path)
    assert isinstance(surface, HeightMap)
    return surface


def random_points(rng, surface: HeightMap, count: int, margin: float, dz: float) -> np.ndarray:
    (x0, x1), (y0, y1) = surface.x_range_m, surface.y_range_m
    x = rng.uniform(x0 + margin, x1 - margin, count)
    y = rng.uniform(y0 + margin, y1 - margin, count)
    z = np.array([surface.height(a, b) for a, b in zip(x, y, strict=True)]) + rng.uniform(
        -dz, dz, count
    )
    return np.column_stack([x, y, z])


def test_grid_values_are_interpolated(bumps):
    grid = np.loadtxt(data_dir("terrain") / "heightmap_grid.csv", delimiter=",", comments="#")
    x = np.linspace(-2, 2, grid.shape[1])
    y = np.linspace(-2, 2, grid.shape[0])
    for i, j in [(0, 0), (3, 17), (40, 40), (20, 5)]:
        assert bumps.height(x[j], y[i]) == pytest.approx(grid[i, j], abs=1e-12)


@pytest.mark.parametrize("which", ["bumps", "steep"])
def test_closest_point_normal_sign(which, bumps, tmp_path):
    surface = bumps if which == "bumps" else steep_map(tmp_path)
    rng = np.random.default_rng(11)
    for p in random_points(rng, surface, 60, margin=0.3, dz=0.1):
        q = surface.query(p)
        # on the surface and along the normal
        assert abs(surface.signed_distance(q.point)) <= ON_SURFACE_TOL_M
        assert q.point[2] == pytest.approx(surface.height(q.point[0], q.point[1]), abs=1e-12)
        assert np.allclose(p - q.point, q.signed_distance * q.normal, atol=1e-10)
        # sign: above the graph is air
        above = p[2] > surface.height(p[0], p[1])
        assert (q.signed_distance > 0) == above
        # normal = normalised finite-difference gradient of the signed distance
        if abs(q.signed_distance) > 1e-4:
            assert np.allclose(q.normal, fd_normal(surface, p), atol=NORMAL_FD_TOL)
        # normal equals the graph normal from the spline slopes
        assert np.allclose(q.normal, surface.normal_at_xy(q.point[0], q.point[1]), atol=1e-12)


def test_closest_point_minimises_distance_against_dense_sampling(tmp_path):
    surface = steep_map(tmp_path)
    rng = np.random.default_rng(12)
    for p in random_points(rng, surface, 10, margin=0.4, dz=0.2):
        q = surface.query(p)
        xs = np.linspace(p[0] - 0.25, p[0] + 0.25, 251)
        ys = np.linspace(p[1] - 0.25, p[1] + 0.25, 251)
        xx, yy = np.meshgrid(xs, ys)
        zz = surface._spline.ev(xx.ravel(), yy.ravel())
        sampled = np.sqrt((xx.ravel() - p[0]) ** 2 + (yy.ravel() - p[1]) ** 2 + (zz - p[2]) ** 2)
        assert abs(q.signed_distance) <= sampled.min() + 1e-12
        assert abs(q.signed_distance) >= sampled.min() - 2e-3  # sample spacing 2 mm


def test_contact_frame_and_vertical_projection(bumps):
    rng = np.random.default_rng(13)
    for p in random_points(rng, bumps, 30, margin=0.1, dz=0.5):
        frame = bumps.contact(p)
        rotation = frame.rotation
        assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)
        landed = bumps.project_vertical(p)
        assert np.allclose(landed[:2], p[:2])
        assert abs(bumps.signed_distance(landed)) <= ON_SURFACE_TOL_M


def test_point_outside_extent_raises(bumps):
    with pytest.raises(TerrainInputError) as info:
        bumps.query([2.5, 0.0, 0.1])
    text = str(info.value)
    assert "heightmap" in text and "x=2.5" in text and "[-2, 2]" in text
    with pytest.raises(TerrainInputError):
        bumps.height(0.0, -2.01)
    with pytest.raises(TerrainInputError):
        bumps.project_vertical([0.0, 3.0, 1.0])


def test_z_scale_scales_heights(tmp_path):
    grid = np.arange(25, dtype=float).reshape(5, 5) * 0.01
    np.savetxt(tmp_path / "g.csv", grid, delimiter=",")
    base = {"kind": "heightmap", "file": "g.csv", "x": [0, 1], "y": [0, 2]}
    one = terrain_from_dict(base, source=str(tmp_path / "a.yaml"), source_dir=tmp_path)
    two = terrain_from_dict(
        base | {"z_scale": 2.0}, source=str(tmp_path / "a.yaml"), source_dir=tmp_path
    )
    # row i is y, column j is x: grid[i, j] at (x_j, y_i)
    assert one.height(0.25, 1.0) == pytest.approx(grid[2, 1])
    assert two.height(0.25, 1.0) == pytest.approx(2 * grid[2, 1])


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "not found"),
        ("1,2,3,4\n1,2,3\n1,2,3,4\n1,2,3,4\n", "ragged"),
        ("1,2,3,4\n1,x,3,4\n1,2,3,4\n1,2,3,4\n", "'x' is not a number"),
        ("1,2,3\n1,2,3\n1,2,3\n", "at least 4 x 4"),
        ("", "no values"),
        ("1,2,3,4\n1,2,nan,4\n1,2,3,4\n1,2,3,4\n", "non-finite"),
    ],
)
def test_bad_grid_file_raises_description_error(tmp_path, content, message):
    if content is not None:
        (tmp_path / "grid.csv").write_text(content)
    yaml_path = tmp_path / "bad.yaml"
    yaml_path.write_text("kind: heightmap\nfile: grid.csv\nx: [0, 1]\ny: [0, 1]\n")
    with pytest.raises(DescriptionError) as info:
        load_terrain(yaml_path)
    assert info.value.key_path == "file"
    assert message in info.value.problem


def test_bad_extent_raises_description_error():
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict({"kind": "heightmap", "file": "g.csv", "x": [1, 0], "y": [0, 1]})
    assert info.value.key_path == "x"


def test_shipped_grid_is_reproduced_by_the_generator(tmp_path):
    tool = load_terrain_tool()
    tool.write_heightmap_csv(tmp_path / "heightmap_grid.csv")
    shipped = data_dir("terrain") / "heightmap_grid.csv"
    assert (tmp_path / "heightmap_grid.csv").read_bytes() == shipped.read_bytes()


def test_shipped_map_is_gentle(bumps):
    heights = bumps.heights_m
    assert np.ptp(heights) < 0.1  # a few cm
    slopes = np.abs(np.diff(heights, axis=1)) / 0.1
    assert slopes.max() < 0.2
