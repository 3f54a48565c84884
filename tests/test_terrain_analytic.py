"""Explicit, parametric and implicit terrains: closest points, normals, signs, frames, errors.

Every surface is checked against facts computed independently of its closest-point solver:
finite-difference normals, dense sampling of the surface, and analytic closest points where the
geometry has them (spheres).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.terrain import load_terrain, terrain_from_dict
from legforce.terrain.explicit import ExplicitSurface
from legforce.terrain.implicit import ImplicitSurface
from legforce.terrain.parametric import ParametricSurface, normal_direction
from legforce.terrain.surface import Surface

RNG_SEED = 7321
FD_STEP = 1e-6


# -- the surfaces under test -------------------------------------------------------------------
def _bumps() -> ExplicitSurface:
    return terrain_from_dict(
        {
            "kind": "explicit",
            "z": "0.08*sin(1.3*x + 0.4)*cos(0.9*y) + c*x*y",
            "params": {"c": 0.02},
        }
    )


def _half_pipe() -> ParametricSurface:
    # inside of a horizontal cylinder of radius R along x, lowest line z = 0 (not a graph in y, z)
    return terrain_from_dict(
        {
            "kind": "parametric",
            "xi": "u",
            "eta": "R*sin(v)",
            "zeta": "R - R*cos(v)",
            "params": {"R": 1.5},
            "u": [-3, 3],
            "v": [-1.2, 1.2],
        }
    )


def _dome() -> ImplicitSurface:
    # outside of a sphere of radius 2.5 with its top at the origin; F > 0 inside the solid
    return terrain_from_dict(
        {
            "kind": "implicit",
            "F": "R**2 - x**2 - y**2 - (z + R)**2",
            "air": "negative",
            "params": {"R": 2.5},
        }
    )


_RIPPLE = "0.07*sin(1.7*x)*cos(1.1*y) + 0.04*x*y"


def _ripple_implicit() -> ImplicitSurface:
    # a non-spherical implicit surface (the graph z = ripple(x, y) written as F = z - ripple)
    return terrain_from_dict({"kind": "implicit", "F": f"2*(z - ({_RIPPLE}))"})


def _ripple_graph() -> ExplicitSurface:
    return terrain_from_dict({"kind": "explicit", "z": _RIPPLE})


@dataclass(frozen=True)
class Case:
    """A surface, a box of query points near it and a dense sampler of the surface."""

    surface: Surface
    xy_half_width_m: float
    z_offsets_m: tuple[float, float]
    sample: Callable[[np.ndarray], np.ndarray]  # (3,) query point -> (m, 3) surface points


def _graph_sampler(surface: Surface, half_width_m: float = 0.6, n: int = 241):
    def sample(p: np.ndarray) -> np.ndarray:
        x = np.linspace(p[0] - half_width_m, p[0] + half_width_m, n)
        y = np.linspace(p[1] - half_width_m, p[1] + half_width_m, n)
        xx, yy = np.meshgrid(x, y)
        zz = surface.height_expression.value(xx, yy)
        return np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])

    return sample


def _patch_sampler(surface: ParametricSurface, n: int = 401):
    def sample(p: np.ndarray) -> np.ndarray:
        u = np.linspace(*surface.u_range, n)
        v = np.linspace(*surface.v_range, n)
        uu, vv = np.meshgrid(u, v)
        return surface.positions(uu.ravel(), vv.ravel())

    return sample


def _sphere_sampler(centre: np.ndarray, radius_m: float, n: int = 401):
    def sample(p: np.ndarray) -> np.ndarray:
        # a dense cap of directions around the direction from the centre to p
        axis = (p - centre) / np.linalg.norm(p - centre)
        helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = np.cross(axis, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        a, b = np.meshgrid(np.linspace(-0.4, 0.4, n), np.linspace(-0.4, 0.4, n))
        directions = axis + a.ravel()[:, None] * e1 + b.ravel()[:, None] * e2
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        return centre + radius_m * directions

    return sample


def _cases() -> dict[str, Case]:
    wavy, bumps = load_terrain("wavy"), _bumps()
    saddle, pipe = load_terrain("saddle"), _half_pipe()
    bowl, dome, ripple = load_terrain("bowl"), _dome(), _ripple_implicit()
    return {
        "wavy": Case(wavy, 1.5, (-0.3, 1.2), _graph_sampler(wavy)),
        "bumps": Case(bumps, 1.5, (-0.3, 1.2), _graph_sampler(bumps)),
        "saddle": Case(saddle, 1.5, (-0.3, 1.2), _patch_sampler(saddle)),
        "half-pipe": Case(pipe, 0.8, (-0.3, 0.6), _patch_sampler(pipe)),
        "bowl": Case(bowl, 1.5, (-0.3, 1.2), _sphere_sampler(np.array([0.0, 0.0, 4.0]), 4.0)),
        "dome": Case(dome, 1.0, (-0.3, 1.2), _sphere_sampler(np.array([0.0, 0.0, -2.5]), 2.5)),
        "ripple-implicit": Case(ripple, 1.5, (-0.3, 1.2), _graph_sampler(_ripple_graph())),
    }


CASES = _cases()
NAMES = list(CASES)


def _query_points(case: Case, count: int, seed: int) -> list[np.ndarray]:
    """Points above and below the surface near the origin (seeded)."""
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(count):
        x, y = rng.uniform(-case.xy_half_width_m, case.xy_half_width_m, 2)
        offset = rng.uniform(*case.z_offsets_m)
        if abs(offset) < 0.02:
            offset = 0.05
        z = case.surface.height(x, y) + offset
        points.append(np.array([x, y, z]))
    return points


# -- closest point, normal, sign ---------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_closest_point_lies_on_the_surface(name: str) -> None:
    case = CASES[name]
    for p in _query_points(case, 12, RNG_SEED):
        q = case.surface.query(p)
        assert abs(case.surface.signed_distance(q.point)) <= 1e-9
        # p - c is along the normal, and |p - c| is the distance
        np.testing.assert_allclose(p - q.point, q.signed_distance * q.normal, atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_normal_matches_finite_difference_gradient_of_signed_distance(name: str) -> None:
    case = CASES[name]
    for p in _query_points(case, 8, RNG_SEED + 1):
        normal = case.surface.normal(p)
        gradient = np.array(
            [
                (
                    case.surface.signed_distance(p + FD_STEP * e)
                    - case.surface.signed_distance(p - FD_STEP * e)
                )
                / (2 * FD_STEP)
                for e in np.eye(3)
            ]
        )
        np.testing.assert_allclose(normal, gradient / np.linalg.norm(gradient), atol=1e-6)


def _fd_surface_normal(surface: Surface, p: np.ndarray) -> np.ndarray:
    """Normal at the closest point from the surface's own defining function, by differences."""
    c = surface.closest_point(p)
    h = FD_STEP
    if isinstance(surface, ExplicitSurface):
        hx = (surface.height(c[0] + h, c[1]) - surface.height(c[0] - h, c[1])) / (2 * h)
        hy = (surface.height(c[0], c[1] + h) - surface.height(c[0], c[1] - h)) / (2 * h)
        n = np.array([-hx, -hy, 1.0])
    elif isinstance(surface, ParametricSurface):
        u, v = surface.closest_parameters(p)[0]

        def r(a: float, b: float) -> np.ndarray:
            return surface.positions(np.array(a), np.array(b))

        r_u = (r(u + h, v) - r(u - h, v)) / (2 * h)
        r_v = (r(u, v + h) - r(u, v - h)) / (2 * h)
        n = np.cross(r_u, r_v) * (-1.0 if surface.flip_normal else 1.0)
    else:
        assert isinstance(surface, ImplicitSurface)
        n = np.array(
            [(surface.air_function(c + h * e) - surface.air_function(c - h * e)) for e in np.eye(3)]
        )
    return n / np.linalg.norm(n)


@pytest.mark.parametrize("name", NAMES)
def test_normal_matches_finite_difference_normal_of_the_surface(name: str) -> None:
    case = CASES[name]
    for p in _query_points(case, 8, RNG_SEED + 2):
        np.testing.assert_allclose(
            case.surface.normal(p), _fd_surface_normal(case.surface, p), atol=1e-6
        )


@pytest.mark.parametrize("name", NAMES)
def test_closest_point_beats_dense_sampling(name: str) -> None:
    case = CASES[name]
    for p in _query_points(case, 5, RNG_SEED + 3):
        distance = abs(case.surface.signed_distance(p))
        sampled = np.min(np.linalg.norm(case.sample(p) - p, axis=1))
        assert distance <= sampled + 1e-12
        assert sampled - distance < 5e-3  # the sampler really covers the closest point


@pytest.mark.parametrize("name", NAMES)
def test_signed_distance_has_the_right_sign_on_both_sides(name: str) -> None:
    case = CASES[name]
    delta = 0.01
    for p in _query_points(case, 6, RNG_SEED + 4):
        q = case.surface.query(p)
        assert case.surface.signed_distance(q.point + delta * q.normal) == pytest.approx(
            delta, abs=1e-9
        )
        assert case.surface.signed_distance(q.point - delta * q.normal) == pytest.approx(
            -delta, abs=1e-9
        )


@pytest.mark.parametrize("name", NAMES)
def test_contact_frame_is_orthonormal_and_right_handed(name: str) -> None:
    case = CASES[name]
    for p in _query_points(case, 6, RNG_SEED + 5):
        frame = case.surface.contact(p)
        rotation = frame.rotation
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(np.cross(frame.t1, frame.t2), frame.normal, atol=1e-12)
        assert frame.mu == pytest.approx(0.6)


@pytest.mark.parametrize("name", NAMES)
def test_vertical_projection_lands_on_the_surface(name: str) -> None:
    case = CASES[name]
    rng = np.random.default_rng(RNG_SEED + 6)
    for _ in range(5):
        x, y = rng.uniform(-0.5, 0.5, 2)
        start = np.array([x, y, 1.0 + case.surface.height(x, y)])
        landed = case.surface.project_vertical(start)
        assert landed[:2] == pytest.approx([x, y], abs=0.0)
        assert abs(case.surface.signed_distance(landed)) <= 1e-9
        below = case.surface.project_vertical(landed - np.array([0.0, 0.0, 0.3]))
        np.testing.assert_allclose(below, landed, atol=1e-9)


# -- a property test over random query points --------------------------------------------------
@settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    name=st.sampled_from(NAMES),
    fx=st.floats(-1.0, 1.0),
    fy=st.floats(-1.0, 1.0),
    fz=st.floats(0.0, 1.0),
)
def test_closest_point_invariants_hold_for_random_points(
    name: str, fx: float, fy: float, fz: float
) -> None:
    case = CASES[name]
    x, y = fx * case.xy_half_width_m, fy * case.xy_half_width_m
    low, high = case.z_offsets_m
    p = np.array([x, y, case.surface.height(x, y) + low + fz * (high - low)])
    q = case.surface.query(p)
    assert abs(np.linalg.norm(q.normal) - 1.0) <= 1e-12
    assert abs(case.surface.signed_distance(q.point)) <= 1e-9
    assert abs(abs(q.signed_distance) - np.linalg.norm(p - q.point)) <= 1e-9
    np.testing.assert_allclose(p - q.point, q.signed_distance * q.normal, atol=1e-9)
    # the closest point is no farther than the vertical projection (a point of the surface)
    assert abs(q.signed_distance) <= abs(p[2] - case.surface.height(x, y)) + 1e-12


# -- kind-specific facts -----------------------------------------------------------------------
def test_explicit_height_is_the_expression_and_the_domain_is_enforced() -> None:
    wavy = load_terrain("wavy")
    assert isinstance(wavy, ExplicitSurface)
    x, y = 0.37, -0.21
    assert wavy.height(x, y) == pytest.approx(
        0.03 * np.sin(2 * np.pi * x / 1.2) * np.cos(2 * np.pi * y / 1.2), abs=1e-15
    )
    with pytest.raises(TerrainInputError, match="outside the domain"):
        wavy.query([10.5, 0.0, 0.2])
    with pytest.raises(TerrainInputError, match="outside the domain"):
        wavy.height(0.0, -12.0)


def test_explicit_expression_undefined_at_the_query_raises() -> None:
    surface = terrain_from_dict({"kind": "explicit", "z": "sqrt(1 - x**2 - y**2)"})
    with pytest.raises(TerrainInputError, match="not finite"):
        surface.height(2.0, 0.0)


def test_parametric_normal_is_seed_math_abc() -> None:
    r_u, r_v = np.array([1.0, 0.2, -0.3]), np.array([0.1, 0.9, 0.4])
    xi_u, eta_u, zeta_u = r_u
    xi_v, eta_v, zeta_v = r_v
    a = eta_u * zeta_v - eta_v * zeta_u
    b = zeta_u * xi_v - zeta_v * xi_u
    c = xi_u * eta_v - xi_v * eta_u
    np.testing.assert_allclose(normal_direction(r_u, r_v), [a, b, c], rtol=1e-15)
    np.testing.assert_allclose(normal_direction(r_u, r_v), np.cross(r_u, r_v), rtol=1e-15)


def _assert_same_queries(
    one: Surface, other: Surface, points: list[np.ndarray], tol: float
) -> None:
    """Two forms of one surface give the same closest point, normal and signed distance."""
    for p in points:
        a, b = one.query(p), other.query(p)
        np.testing.assert_allclose(a.point, b.point, atol=tol)
        np.testing.assert_allclose(a.normal, b.normal, atol=tol)
        assert a.signed_distance == pytest.approx(b.signed_distance, abs=tol)


def test_parametric_saddle_agrees_with_its_graph_form() -> None:
    saddle = load_terrain("saddle")
    graph = terrain_from_dict({"kind": "explicit", "z": "0.03*(x**2 - y**2)"})
    _assert_same_queries(saddle, graph, _query_points(CASES["saddle"], 6, RNG_SEED + 7), 1e-9)


def test_parametric_flip_normal_reverses_the_air_side() -> None:
    data = {
        "kind": "parametric",
        "xi": "u",
        "eta": "v",
        "zeta": "0.1*u*v",
        "u": [-2, 2],
        "v": [-2, 2],
    }
    up, down = terrain_from_dict(data), terrain_from_dict({**data, "flip_normal": True})
    p = np.array([0.3, -0.4, 0.5])
    assert up.signed_distance(p) > 0 and up.normal(p)[2] > 0
    assert down.signed_distance(p) == pytest.approx(-up.signed_distance(p), abs=1e-15)
    np.testing.assert_allclose(down.normal(p), -up.normal(p), atol=1e-15)


def test_parametric_closest_point_on_an_edge_is_clamped() -> None:
    saddle = load_terrain("saddle")
    p = np.array([4.0, 0.5, 0.5])  # beyond the u = 3 edge
    q = saddle.query(p)
    assert q.point[0] == pytest.approx(3.0, abs=1e-12)
    sampled = np.min(np.linalg.norm(CASES["saddle"].sample(p) - p, axis=1))
    assert abs(q.signed_distance) <= sampled + 1e-12
    assert abs(q.signed_distance) == pytest.approx(np.linalg.norm(p - q.point), abs=1e-12)


@pytest.mark.parametrize(
    ("patch", "point"),
    [
        ({"xi": "u**3", "eta": "v", "zeta": 0, "u": [-1, 1], "v": [-1, 1]}, [0.0, 0.3, 0.7]),
        (
            {"xi": "u*cos(v)", "eta": "u*sin(v)", "zeta": "u", "u": [0, 1], "v": [-3, 3]},
            [0.0, 0.0, -0.8],
        ),
    ],
    ids=["u-cubed", "cone-apex"],
)
def test_parametric_vanishing_normal_raises(patch: dict, point: list[float]) -> None:
    surface = terrain_from_dict({"kind": "parametric", "name": "singular", **patch})
    with pytest.raises(TerrainInputError) as info:
        surface.query(point)
    message = str(info.value)
    assert "terrain singular" in message
    assert "the normal vanishes (A = B = C = 0): the surface is singular there" in message


def test_parametric_regular_point_of_a_singular_patch_is_fine() -> None:
    surface = terrain_from_dict(
        {"kind": "parametric", "xi": "u**3", "eta": "v", "zeta": 0, "u": [-1, 1], "v": [-1, 1]}
    )
    q = surface.query([0.3, 0.2, 0.5])
    np.testing.assert_allclose(q.point, [0.3, 0.2, 0.0], atol=1e-12)
    np.testing.assert_allclose(q.normal, [0.0, 0.0, 1.0], atol=1e-12)


def test_implicit_bowl_closest_point_is_the_radial_projection() -> None:
    bowl = load_terrain("bowl")
    centre, radius = np.array([0.0, 0.0, 4.0]), 4.0
    for p in _query_points(CASES["bowl"], 8, RNG_SEED + 8):
        q = bowl.query(p)
        expected = centre + radius * (p - centre) / np.linalg.norm(p - centre)
        np.testing.assert_allclose(q.point, expected, atol=1e-12)
        assert q.signed_distance == pytest.approx(radius - np.linalg.norm(p - centre), abs=1e-12)
        np.testing.assert_allclose(q.normal, (centre - expected) / radius, atol=1e-12)


def test_implicit_and_explicit_forms_of_one_graph_agree() -> None:
    # two independent algorithms: Lagrange-Newton on F = 0 and Newton on z = f(x, y)
    implicit, graph = _ripple_implicit(), _ripple_graph()
    points = _query_points(CASES["ripple-implicit"], 8, RNG_SEED + 9)
    _assert_same_queries(implicit, graph, points, 1e-10)


def test_implicit_box_bounds_query_points_and_closest_points() -> None:
    bowl = load_terrain("bowl")
    # inside the box, but its closest point of the sphere, (3.74, 0, 2.58), is not
    with pytest.raises(TerrainInputError, match="the closest point"):
        bowl.query([2.9, 0.0, 2.9])
    with pytest.raises(TerrainInputError, match="the query point"):
        bowl.query([0.0, 0.0, 3.5])


@pytest.mark.parametrize("F", ["z**2", "z**3"])
def test_implicit_vanishing_gradient_raises(F: str) -> None:
    surface = terrain_from_dict({"kind": "implicit", "F": F, "name": "flat-double"})
    with pytest.raises(TerrainInputError, match="grad F vanishes"):
        surface.query([0.1, 0.2, 0.3])


def test_implicit_air_side_flips_with_the_air_key() -> None:
    positive = terrain_from_dict({"kind": "implicit", "F": "z - 0.1*x"})
    negative = terrain_from_dict({"kind": "implicit", "F": "0.1*x - z", "air": "negative"})
    p = np.array([0.5, 0.2, 0.4])
    assert positive.signed_distance(p) > 0
    assert negative.signed_distance(p) == pytest.approx(positive.signed_distance(p), abs=1e-15)
    np.testing.assert_allclose(negative.normal(p), positive.normal(p), atol=1e-15)


# -- shipped files and descriptions ------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "cls"),
    [("wavy", ExplicitSurface), ("saddle", ParametricSurface), ("bowl", ImplicitSurface)],
)
def test_shipped_terrain_loads_and_a_robot_can_stand_near_the_origin(name: str, cls) -> None:
    surface = load_terrain(name)
    assert isinstance(surface, cls) and surface.name == name
    # a vertical line from 1 m above the ground near the origin meets the surface
    for x, y in [(0.0, 0.0), (0.3, 0.25), (-0.3, -0.25)]:
        z = surface.height(x, y)
        landed = surface.project_vertical([x, y, z + 1.0])
        assert landed[2] == pytest.approx(z, abs=1e-9)
        # gentle enough for a 0.5-0.6 m robot: within 20 degrees of level
        assert surface.normal([x, y, z + 0.1])[2] > np.cos(np.radians(20.0))


def test_expression_errors_name_the_key() -> None:
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict({"kind": "explicit", "z": "x.__class__"}, source="w.yaml")
    assert info.value.key_path == "z" and "attribute access" in info.value.problem
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict(
            {"kind": "parametric", "xi": "u", "eta": "v", "zeta": "w", "u": [0, 1], "v": [0, 1]}
        )
    assert info.value.key_path == "zeta" and "unknown name 'w'" in info.value.problem
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict({"kind": "implicit", "F": "open('x')"})
    assert info.value.key_path == "F"


def test_description_keys_are_validated() -> None:
    with pytest.raises(DescriptionError, match="min < max"):
        terrain_from_dict({"kind": "explicit", "z": "0", "x": [1, -1]})
    with pytest.raises(DescriptionError, match="unknown key"):
        terrain_from_dict({"kind": "explicit", "z": "0", "w": [1, 2]})
    with pytest.raises(DescriptionError, match="not finite at u"):
        terrain_from_dict(
            {
                "kind": "parametric",
                "xi": "u",
                "eta": "v",
                "zeta": "log(u)",
                "u": [-1, 1],
                "v": [0, 1],
            }
        )
    with pytest.raises(DescriptionError) as info:
        terrain_from_dict({"kind": "implicit", "F": "z", "air": "above"})
    assert info.value.key_path == "air"
