"""Stairs terrain: exact closest points, normals, signs, the 2-D profile API, the shipped file.

References used here are independent of the module: a dense sampling of the profile (segments
and arcs written out in the test) for the closest point, a direct inside/outside test of the
solid for the sign, and central finite differences of the signed distance for the normal.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import FD_STEP_M, NORMAL_FD_TOL, ON_SURFACE_TOL_M, fd_normal
from hypothesis import given, settings
from hypothesis import strategies as st

from legforce.core.errors import DescriptionError, InputError
from legforce.terrain import load_terrain, terrain_from_dict
from legforce.terrain.stairs import StairProfile, Stairs

H, T, N, S0, R = 0.15, 0.26, 5, 0.8, 0.005
SAMPLE_SPACING_M = 2e-4


def make_stairs(
    nosing: float = R, azimuth_deg: float = 0.0, origin=(0.0, 0.0, 0.0), width=None
) -> Stairs:
    data = {
        "kind": "stairs",
        "riser_height": H,
        "tread_length": T,
        "steps": N,
        "start": S0,
        "nosing_radius": nosing,
        "uphill_azimuth_deg": azimuth_deg,
        "origin": list(origin),
    }
    if width is not None:
        data["width"] = width
    surface = terrain_from_dict(data)
    assert isinstance(surface, Stairs)
    return surface


# -- independent references ----------------------------------------------------------------------
def reference_inside(s: float, z: float, nosing: float) -> bool:
    """Strictly inside the solid of the profile (written from the geometry, not the module)."""
    risers_passed = int(np.sum(S0 + T * np.arange(N) <= s))
    if z >= risers_passed * H:
        return False
    if risers_passed == 0 or nosing == 0.0:
        return True
    k = risers_passed - 1
    centre = np.array([S0 + k * T + nosing, (k + 1) * H - nosing])
    in_corner_box = s < centre[0] and z > centre[1]
    return not (in_corner_box and np.hypot(s - centre[0], z - centre[1]) > nosing)


def sample_profile(nosing: float, s_range=(-1.0, 3.5)) -> np.ndarray:
    """(m, 2) points densely along the profile (floor and landing cut to ``s_range``)."""
    pieces = []

    def line(a, b):
        n = max(int(np.hypot(*(np.subtract(b, a))) / SAMPLE_SPACING_M), 2)
        return np.linspace(a, b, n)

    pieces.append(line((s_range[0], 0.0), (S0, 0.0)))
    for k in range(N):
        s_k = S0 + k * T
        pieces.append(line((s_k, k * H), (s_k, (k + 1) * H - nosing)))
        if nosing > 0:
            angle = np.linspace(np.pi, np.pi / 2, 200)
            centre = (s_k + nosing, (k + 1) * H - nosing)
            pieces.append(
                np.column_stack(
                    [centre[0] + nosing * np.cos(angle), centre[1] + nosing * np.sin(angle)]
                )
            )
        end = S0 + (k + 1) * T if k < N - 1 else s_range[1]
        pieces.append(line((s_k + nosing, (k + 1) * H), (end, (k + 1) * H)))
    return np.vstack(pieces)


def random_points(rng: np.random.Generator, count: int) -> np.ndarray:
    """(count, 3) points around the stairs, in the air and in the solid."""
    lo, hi = np.array([-0.5, -1.0, -0.3]), np.array([2.5, 1.0, 1.1])
    return lo + (hi - lo) * rng.random((count, 3))


# -- tests ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("nosing", [R, 0.0])
def test_closest_point_minimises_distance_against_dense_sampling(nosing):
    surface = make_stairs(nosing)
    samples = sample_profile(nosing)
    rng = np.random.default_rng(1)
    for p in random_points(rng, 200):
        q = surface.query(p)
        sampled = np.min(np.hypot(samples[:, 0] - p[0], samples[:, 1] - p[2]))
        assert abs(q.signed_distance) <= sampled + 1e-12
        assert abs(q.signed_distance) >= sampled - SAMPLE_SPACING_M
        assert np.linalg.norm(p - q.point) == pytest.approx(abs(q.signed_distance), abs=1e-12)


@pytest.mark.parametrize("nosing", [R, 0.0])
def test_sign_and_on_surface(nosing):
    surface = make_stairs(nosing)
    rng = np.random.default_rng(2)
    for p in random_points(rng, 300):
        q = surface.query(p)
        inside = reference_inside(p[0], p[2], nosing)
        if abs(q.signed_distance) > 1e-12:
            assert (q.signed_distance < 0) == inside, p
        assert abs(surface.signed_distance(q.point)) <= ON_SURFACE_TOL_M


@pytest.mark.parametrize("nosing", [R, 0.0])
def test_normal_matches_finite_difference_away_from_edges(nosing):
    surface = make_stairs(nosing, azimuth_deg=0.0)
    rng = np.random.default_rng(3)
    checked = 0
    for p in random_points(rng, 300):
        q = surface.query(p)
        if abs(q.signed_distance) < 1e-3:
            continue  # FD stencil must not straddle the surface
        # away from the medial axis (where the closest feature switches): check the FD
        # stencil sees one feature, i.e. the closest point moves smoothly
        shifted = [surface.query(p + FD_STEP_M * e).point for e in np.eye(3)]
        if max(np.linalg.norm(c - q.point) for c in shifted) > 10 * FD_STEP_M:
            continue
        assert np.allclose(q.normal, fd_normal(surface, p), atol=NORMAL_FD_TOL), p
        checked += 1
    assert checked > 200


def test_riser_contact_has_horizontal_normal_facing_down_the_stairs():
    for azimuth in (0.0, 35.0, -120.0):
        surface = make_stairs(azimuth_deg=azimuth)
        u = surface.along_unit
        for k in range(N):
            s_k = S0 + k * T
            point = surface.to_world(s_k, 0.3, k * H + 0.5 * (H - R))
            contact = surface.contact(point)
            assert contact.signed_distance == pytest.approx(0.0, abs=1e-12)
            assert contact.normal[2] == pytest.approx(0.0, abs=1e-15)
            assert np.allclose(contact.normal, -u, atol=1e-15)
            # from the air in front of the riser, same face
            q = surface.query(point - 0.01 * u)
            assert np.allclose(q.normal, -u, atol=1e-15)
            assert q.signed_distance == pytest.approx(0.01, abs=1e-12)


def test_tread_normal_is_vertical():
    surface = make_stairs()
    for k in range(N + 1):
        s = S0 + (k - 0.5) * T if k > 0 else S0 - 0.3
        q = surface.query(surface.to_world(s, -0.2, k * H + 0.04))
        assert np.array_equal(q.normal, [0.0, 0.0, 1.0])
        assert q.signed_distance == pytest.approx(0.04, abs=1e-12)


def test_nosing_normals_are_radial():
    surface = make_stairs()
    rng = np.random.default_rng(4)
    for k in range(N):
        centre = surface.profile.nosing_center(k)
        for angle in rng.uniform(np.pi / 2 + 1e-3, np.pi - 1e-3, 5):
            radial = np.array([np.cos(angle), np.sin(angle)])
            for distance in (0.02, 0.5 * R):  # air side, and inside the solid
                s, z = centre + distance * radial
                q = surface.profile_query_2d(s, z)
                assert q.feature == "nosing" and q.index == k
                assert np.allclose(q.normal, radial, atol=1e-12)
                assert np.allclose(q.point, centre + R * radial, atol=1e-12)
                assert q.signed_distance == pytest.approx(distance - R, abs=1e-12)


def test_sharp_edge_normal_is_distance_gradient_and_bisector_on_the_edge():
    surface = make_stairs(nosing=0.0)
    edge = np.array([S0, H])
    offset = np.array([-0.03, 0.04])
    q = surface.profile_query_2d(*(edge + offset))
    assert q.feature == "edge"
    assert np.allclose(q.point, edge)
    assert np.allclose(q.normal, offset / np.linalg.norm(offset), atol=1e-15)
    bisector = np.array([-1.0, 1.0]) / np.sqrt(2.0)
    for k in range(N):
        for corner, feature, sign in (
            (np.array([S0 + k * T, (k + 1) * H]), "edge", 1.0),
            (np.array([S0 + k * T, k * H]), "corner", -1.0),
        ):
            on_vertex = surface.profile_query_2d(*corner)
            assert on_vertex.feature == feature and on_vertex.index == k
            assert on_vertex.signed_distance == 0.0
            assert np.allclose(on_vertex.normal, bisector)
            # off the vertex inside its Voronoi region: the distance gradient
            off = corner + sign * 0.01 * np.array([-0.6, 0.8])
            q = surface.profile_query_2d(*off)
            assert q.feature == feature
            assert np.allclose(q.normal, [-0.6, 0.8], atol=1e-14)
            assert q.signed_distance == pytest.approx(sign * 0.01, abs=1e-15)


def test_contact_frame_orthonormal_right_handed():
    surface = make_stairs(azimuth_deg=30.0)
    rng = np.random.default_rng(5)
    for p in random_points(rng, 50):
        frame = surface.contact(p)
        rotation = frame.rotation
        assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("nosing", [0.0, R])
def test_vertical_projection_lands_on_surface_and_height_is_the_upper_tread(nosing):
    surface = make_stairs(nosing=nosing, azimuth_deg=20.0, origin=(0.3, -0.2, 0.1))
    rng = np.random.default_rng(6)
    near_risers = (S0 + T * rng.integers(0, N, 40) + rng.uniform(0.0, 1.2 * R, 40)).tolist()
    for s in rng.uniform(-0.5, 2.5, 40).tolist() + near_risers:
        for z in (1.5, -0.2):  # from the air and from inside the solid
            p = surface.to_world(s, 0.1, z)
            landed = surface.project_vertical(p)
            assert np.allclose(landed[:2], p[:2])
            assert abs(surface.signed_distance(landed)) <= ON_SURFACE_TOL_M
    # at a riser x the height is the top of the riser: the upper tread for a sharp edge
    x, y, _ = surface.to_world(S0 + 2 * T, 0.0, 0.0)
    assert surface.height(x, y) == pytest.approx(0.1 + 3 * H - nosing, abs=1e-12)


def test_height_follows_the_nosing_and_tread_height_is_the_step_function():
    surface = make_stairs()
    s_k = S0 + 2 * T
    # at the riser x: the top of the riser (start of the arc) vs the upper tread
    assert surface.height(s_k, 0.0) == pytest.approx(3 * H - R, abs=1e-15)
    assert surface.tread_height(s_k, 0.0) == pytest.approx(3 * H, abs=1e-15)
    # on the arc, half a radius ahead of the riser
    expected = 3 * H - R + np.sqrt(R**2 - (0.5 * R) ** 2)
    assert surface.height(s_k + 0.5 * R, 0.0) == pytest.approx(expected, abs=1e-15)
    # mid-tread both agree; before the first riser the floor
    assert surface.height(s_k + 0.5 * T, 0.0) == surface.tread_height(s_k + 0.5 * T, 0.0)
    assert surface.height(S0 - 1e-9, 0.0) == 0.0 and surface.height(S0, 0.0) == H - R


def test_profile_faces_by_index():
    profile = StairProfile(H, T, N, S0, R)
    bottom, top = profile.riser(2)
    assert np.allclose(bottom, [S0 + 2 * T, 2 * H]) and np.allclose(top, [S0 + 2 * T, 3 * H - R])
    start, end = profile.tread(N)
    assert np.allclose(start, [S0 + (N - 1) * T + R, N * H]) and end[0] == np.inf
    assert profile.tread(0)[0][0] == -np.inf
    kinds = [seg[0] for seg in profile.profile_segments()]
    assert kinds == ["tread", "riser"] * N + ["tread"]
    assert len(profile.profile_arcs()) == N
    with pytest.raises(IndexError):
        profile.riser(N)
    for bad in ((H, T, N, S0, H), (0.0, T, N), (H, T, 0), (H, np.nan, N)):
        with pytest.raises(InputError):
            StairProfile(*bad)


@pytest.mark.parametrize(
    "bad", [{"riser_height": 0.0}, {"steps": 0}, {"nosing_radius": 0.15}, {"width": -1.0}]
)
def test_bad_keys_raise_description_error(bad):
    data = {"kind": "stairs", "riser_height": H, "tread_length": T, "steps": N} | bad
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict(data, source="bad.yaml")
    assert next(iter(bad)) in str(info.value)


def test_finite_width_block_sign_and_closest_point():
    width = 1.0
    surface = make_stairs(width=width)
    rng = np.random.default_rng(7)
    lo, hi = np.array([-0.5, -1.2, -0.3]), np.array([2.5, 1.2, 1.0])
    for p in lo + (hi - lo) * rng.random((300, 3)):
        q = surface.query(p)
        inside = p[2] < 0 or (abs(p[1]) <= width / 2 and reference_inside(p[0], p[2], R))
        if abs(q.signed_distance) > 1e-12:
            assert (q.signed_distance < 0) == inside, p
        assert np.linalg.norm(p - q.point) == pytest.approx(abs(q.signed_distance), abs=1e-12)
        assert abs(surface.signed_distance(q.point)) <= ON_SURFACE_TOL_M
        assert np.linalg.norm(q.normal) == pytest.approx(1.0)
    # beside the block the floor continues; against a side wall the normal is across
    assert surface.height(1.5, 0.9) == 0.0
    q = surface.query([1.5, 0.6, 0.3])
    assert np.allclose(q.normal, [0.0, 1.0, 0.0]) and q.signed_distance == pytest.approx(0.1)


def sample_finite_width_surface(p: np.ndarray, half: float, spacing: float) -> np.ndarray:
    """(m, 3) points on floor, stair faces and side walls of the finite stair near ``p``."""
    window = 0.3
    axis = np.arange(-window, window + spacing, spacing)
    s_grid, w_grid, z_grid = p[0] + axis, p[1] + axis, p[2] + axis
    ss, ww = np.meshgrid(s_grid, w_grid)
    in_footprint = (ss > S0) & (np.abs(ww) < half)
    floor = np.column_stack([ss[~in_footprint], ww[~in_footprint], 0 * ss[~in_footprint]])
    profile = sample_profile(R)
    near = np.all(np.abs(profile - p[[0, 2]]) <= window, axis=1)
    profile = profile[near][:: max(int(spacing / SAMPLE_SPACING_M), 1)]
    w_faces = w_grid[np.abs(w_grid) <= half]
    faces = np.array([(a, w, b) for a, b in profile for w in w_faces]).reshape(-1, 3)
    ss, zz = np.meshgrid(s_grid, z_grid)
    block = np.array(
        [
            a >= S0 and b >= 0 and reference_inside(a, b, R)
            for a, b in zip(ss.ravel(), zz.ravel(), strict=True)
        ]
    )
    walls = [
        np.column_stack([ss.ravel()[block], np.full(block.sum(), side * half), zz.ravel()[block]])
        for side in (-1.0, 1.0)
    ]
    return np.vstack([floor, faces, *walls])


def test_finite_width_closest_point_against_dense_sampling():
    width, spacing = 1.0, 4e-3
    surface = make_stairs(width=width)
    rng = np.random.default_rng(8)
    lo, hi = np.array([0.3, 0.2, -0.1]), np.array([1.6, 0.8, 0.6])
    for p in lo + (hi - lo) * rng.random((15, 3)):
        q = surface.query(p)
        samples = sample_finite_width_surface(p, width / 2, spacing)
        sampled = np.min(np.linalg.norm(samples - p, axis=1))
        if sampled > 0.25:
            continue  # the window may not hold the closest point
        assert abs(q.signed_distance) <= sampled + 1e-12
        assert abs(q.signed_distance) >= sampled - spacing


def test_shipped_file_loads():
    surface = load_terrain("stairs")
    assert isinstance(surface, Stairs)
    assert surface.profile.riser_height_m == pytest.approx(0.15)
    assert surface.profile.tread_length_m == pytest.approx(0.26)
    assert surface.profile.steps == 5 and surface.name == "stairs"
    assert surface.profile.nosing_radius_m > 0


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    s=st.floats(-1.0, 3.0),
    w=st.floats(-2.0, 2.0),
    z=st.floats(-0.5, 1.2),
    azimuth=st.floats(-180.0, 180.0),
    nosing=st.sampled_from([0.0, 0.002, R, 0.1]),
)
def test_property_random_points(s, w, z, azimuth, nosing):
    surface = make_stairs(nosing=nosing, azimuth_deg=azimuth, origin=(0.2, -0.4, 0.05))
    p = surface.to_world(s, w, z)
    q = surface.query(p)
    assert abs(surface.signed_distance(q.point)) <= ON_SURFACE_TOL_M
    assert np.linalg.norm(q.normal) == pytest.approx(1.0, abs=1e-12)
    assert np.linalg.norm(p - q.point) == pytest.approx(abs(q.signed_distance), abs=1e-12)
    if abs(q.signed_distance) > 1e-9:
        # p - c is along the normal, and the sign agrees with the reference solid
        assert np.allclose((p - q.point) / q.signed_distance, q.normal, atol=1e-6)
        inside = reference_inside(s, z, nosing)
        assert (q.signed_distance < 0) == inside
    # the closest point is no farther than any profile vertex or face foot
    profile = surface.profile
    for k in range(N):
        for corner in profile.riser(k):
            assert abs(q.signed_distance) <= np.hypot(s - corner[0], z - corner[1]) + 1e-12
