"""The terrain protocol: closest point, signed distance, outward normal, tangent frame, friction.

Every terrain kind (plane, explicit, parametric, implicit, stairs, height map, mesh) derives from
:class:`Surface` and implements :meth:`Surface._query`; everything else is shared. Conventions
(architecture.md): world frame, z up, SI units; the contact frame is ``(t1, t2, n)`` with ``n`` the
outward unit normal (pointing from the solid into the air) and ``t1``, ``t2`` orthonormal.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from legforce.core.constants import GRAVITY_WORLD, HEIGHT_SEARCH_START_Z_M
from legforce.core.errors import TerrainError, TerrainInputError
from legforce.core.roots import bracketed_root
from legforce.core.vec import cross3

__all__ = [
    "ContactFrame",
    "FrictionMap",
    "FrictionRegion",
    "Surface",
    "SurfaceQuery",
    "graph_projection",
    "tangent_frame",
    "tangent_frames",
]


def tangent_frame(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal right-handed contact frame ``(t1, t2, n)`` for an outward unit normal.

    ``t1`` is the world x axis projected onto the tangent plane (the world y axis when the normal
    is within 1e-6 of x), ``t2 = n x t1``. This is never the skewed pair (1, 0, h_x), (0, 1, h_y).

    Parameters
    ----------
    normal
        (3,) outward normal; normalised here.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 1.0 - 1e-6 else np.array([0.0, 1.0, 0.0])
    t1 = ref - ref.dot(n) * n
    t1 /= np.linalg.norm(t1)
    t2 = cross3(n, t1)
    return t1, t2, n


def tangent_frames(normals: np.ndarray) -> np.ndarray:
    """(m, 3, 3) contact frames, columns ``t1, t2, n``: :func:`tangent_frame` of each (m, 3)
    outward normal (normalised here)."""
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    ref = np.zeros_like(n)
    near_x = np.abs(n[:, 0]) >= 1.0 - 1e-6
    ref[~near_x, 0] = 1.0
    ref[near_x, 1] = 1.0
    t1 = ref - np.einsum("mi,mi->m", ref, n)[:, None] * n
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return np.stack([t1, np.cross(n, t1), n], axis=2)


@dataclass(frozen=True)
class FrictionRegion:
    """Axis-aligned box of the world in which the friction coefficient is ``mu``.

    Bounds left as ``None`` are unbounded.
    """

    mu: float
    x: tuple[float, float] | None = None
    y: tuple[float, float] | None = None
    z: tuple[float, float] | None = None

    def contains(self, point: np.ndarray) -> bool:
        for bounds, value in ((self.x, point[0]), (self.y, point[1]), (self.z, point[2])):
            if bounds is not None and not (bounds[0] <= value <= bounds[1]):
                return False
        return True


@dataclass(frozen=True)
class FrictionMap:
    """Friction coefficient per surface (``default``) or per region (first region that matches)."""

    default: float
    regions: tuple[FrictionRegion, ...] = ()

    def mu_at(self, point_world: np.ndarray) -> float:
        for region in self.regions:
            if region.contains(point_world):
                return region.mu
        return self.default


@dataclass(frozen=True)
class SurfaceQuery:
    """What a surface kind returns for one query point (see :meth:`Surface._query`).

    Attributes
    ----------
    point
        (3,) closest point on the surface, world [m].
    normal
        (3,) outward unit normal at ``point``.
    signed_distance
        Distance of the query point from the surface [m], positive on the air side.
    """

    point: np.ndarray
    normal: np.ndarray
    signed_distance: float


@dataclass(frozen=True)
class ContactFrame:
    """A contact on the terrain: point, frame and friction coefficient.

    Attributes
    ----------
    point
        (3,) contact point on the surface, world [m].
    normal, t1, t2
        (3,) outward unit normal and the two unit tangents; ``(t1, t2, normal)`` is right-handed.
    mu
        Coulomb friction coefficient at the contact [-].
    signed_distance
        Signed distance of the queried point (e.g. the foot) from the surface [m].
    """

    point: np.ndarray
    normal: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    mu: float
    signed_distance: float

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) matrix whose columns are ``t1, t2, n`` (contact frame to world)."""
        return np.array((self.t1, self.t2, self.normal)).T

    def to_dict(self) -> dict[str, object]:
        return {
            "point": self.point.tolist(),
            "normal": self.normal.tolist(),
            "t1": self.t1.tolist(),
            "t2": self.t2.tolist(),
            "mu": self.mu,
            "signed_distance": self.signed_distance,
        }


@dataclass(frozen=True, kw_only=True)
class Surface(ABC):
    """Base class of every terrain surface.

    Attributes
    ----------
    name
        Terrain name (file stem or ``name:`` key).
    friction
        Friction coefficient per surface or per region.
    gravity
        (3,) gravity vector in world coordinates [m/s^2].
    """

    name: str
    friction: FrictionMap
    gravity: np.ndarray = field(default_factory=lambda: GRAVITY_WORLD.copy())

    # -- what each kind implements -------------------------------------------------------------
    @abstractmethod
    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        """Closest point, outward normal and signed distance for one query point."""

    def _vertical_function(self) -> Callable[[np.ndarray], float] | None:
        """Optional cheap function with the sign of the signed distance and zero on the surface.

        Used by :meth:`project_vertical`; the default (``None``) uses the signed distance.
        """
        return None

    def height(self, x: float, y: float) -> float:
        """Surface height z(x, y) [m] where the surface is a graph over the xy plane.

        The default projects the point ``(x, y, HEIGHT_SEARCH_START_Z_M)`` vertically (the first
        crossing below it if it is in the air); graphs override it with their exact height.
        """
        return float(self.project_vertical(np.array([x, y, HEIGHT_SEARCH_START_Z_M]))[2])

    # -- shared -----------------------------------------------------------------------------------
    def query(self, point_world: Sequence[float] | np.ndarray) -> SurfaceQuery:
        """Closest point, outward normal and signed distance of ``point_world`` (3,) [m]."""
        p = _as_point(point_world)
        return self._query(p)

    def query_many(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`query` of many points at once.

        Parameters
        ----------
        points_world
            (m, 3) query points [m].

        Returns
        -------
        closest, normals, signed_distances
            (m, 3) closest points [m], (m, 3) outward unit normals and (m,) signed distances [m].
            The default queries one point at a time; kinds with a closed form or a vectorised
            closest point override it.
        """
        queries = [self.query(p) for p in np.asarray(points_world, dtype=float)]
        if not queries:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        return (
            np.array([q.point for q in queries]),
            np.array([q.normal for q in queries]),
            np.array([q.signed_distance for q in queries]),
        )

    def mu_many(self, points_world: np.ndarray) -> np.ndarray:
        """(m,) friction coefficients at (m, 3) points (:meth:`mu_at` of each)."""
        points = np.asarray(points_world, dtype=float)
        if not self.friction.regions:
            return np.full(len(points), self.friction.default)
        return np.array([self.friction.mu_at(p) for p in points])

    def closest_point(self, point_world: Sequence[float] | np.ndarray) -> np.ndarray:
        """(3,) point of the surface closest to ``point_world`` [m]."""
        return self.query(point_world).point

    def signed_distance(self, point_world: Sequence[float] | np.ndarray) -> float:
        """Signed distance [m] of ``point_world`` from the surface, positive in the air."""
        return self.query(point_world).signed_distance

    def normal(self, point_world: Sequence[float] | np.ndarray) -> np.ndarray:
        """(3,) outward unit normal at the surface point closest to ``point_world``."""
        return self.query(point_world).normal

    def tangent_frame(
        self, point_world: Sequence[float] | np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t1, t2, n)`` at the surface point closest to ``point_world``."""
        return tangent_frame(self.normal(point_world))

    def mu_at(self, point_world: Sequence[float] | np.ndarray) -> float:
        """Friction coefficient at ``point_world``."""
        return self.friction.mu_at(_as_point(point_world))

    def contact(self, point_world: Sequence[float] | np.ndarray) -> ContactFrame:
        """The contact frame at the surface point closest to ``point_world``."""
        q = self.query(point_world)
        t1, t2, n = tangent_frame(q.normal)
        return ContactFrame(
            point=q.point,
            normal=n,
            t1=t1,
            t2=t2,
            mu=self.friction.mu_at(q.point),
            signed_distance=q.signed_distance,
        )

    def project_vertical(
        self, point_world: Sequence[float] | np.ndarray, max_travel_m: float = 50.0
    ) -> np.ndarray:
        """Point where the vertical line through ``point_world`` meets the surface.

        Searches downward from a point in the air (upward from a point inside the solid) for the
        first sign change and refines it with Brent's method.

        Raises
        ------
        TerrainInputError
            The vertical line does not meet the surface within ``max_travel_m``.
        """
        p = _as_point(point_world)
        f = self._vertical_function() or self.signed_distance

        def g(z: float) -> float:
            return float(f(np.array([p[0], p[1], z])))

        g0 = g(p[2])
        if g0 == 0.0:
            return p.copy()
        direction = -1.0 if g0 > 0 else 1.0
        step, travelled, z_a, g_a = 0.01, 0.0, p[2], g0
        while travelled < max_travel_m:
            z_b = z_a + direction * step
            g_b = g(z_b)
            if g_b == 0.0:
                return np.array([p[0], p[1], z_b])
            if np.sign(g_b) != np.sign(g_a):
                z = bracketed_root(
                    g, min(z_a, z_b), max(z_a, z_b), xtol=1e-15, rtol=4 * np.finfo(float).eps
                )
                return np.array([p[0], p[1], z])
            travelled += step
            z_a, g_a = z_b, g_b
            step = min(step * 1.5, 0.25)
        raise TerrainInputError(
            f"terrain {self.name}: the vertical line through x={p[0]:.4g}, y={p[1]:.4g} m "
            f"does not meet the surface within {max_travel_m:g} m"
        )


def graph_projection(
    surface: Surface, point_world: Sequence[float] | np.ndarray, max_travel_m: float
) -> np.ndarray:
    """``(x, y, z(x, y))`` for a surface that is a graph over the xy plane (exact projection).

    Raises
    ------
    TerrainInputError
        The surface lies farther than ``max_travel_m`` from the point along the vertical.
    """
    p = _as_point(point_world)
    z = surface.height(float(p[0]), float(p[1]))
    if abs(z - p[2]) > max_travel_m:
        raise TerrainInputError(
            f"terrain {surface.name}: the vertical line through x={p[0]:.4g}, y={p[1]:.4g} m "
            f"does not meet the surface within {max_travel_m:g} m"
        )
    return np.array([p[0], p[1], z])


def _as_point(point_world: Sequence[float] | np.ndarray) -> np.ndarray:
    p = np.asarray(point_world, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise TerrainError(f"a query point must be 3 finite coordinates, got {point_world!r}")
    return p
