"""Straight stairs: treads, risers and (optionally rounded) nosings, exact closest points.

Geometry (profile plane)
------------------------
The stair is described in the vertical plane of the climbing direction by two coordinates,
``s`` (along the climbing direction from ``origin`` [m]) and ``z`` (up from ``origin`` [m]). With
riser height ``h``, tread length ``t``, ``N`` steps, first riser at ``s_0 = start`` and nosing
radius ``r``, riser ``k`` (``k = 0 .. N-1``) stands at ``s_k = s_0 + k t`` from ``z = k h`` to
``z = (k + 1) h``. Tread ``0`` is the lower floor ``z = 0`` for ``s <= s_0``, tread ``k``
(``1 <= k <= N - 1``) is ``z = k h`` for ``s_{k-1} <= s <= s_k`` and tread ``N`` is the top landing
``z = N h`` for ``s >= s_{N-1}``, unbounded. The solid lies below and behind the profile. The
convex edge at the top of each riser is rounded by a quarter circle of radius ``r`` (centre
``(s_k + r, (k + 1) h - r)``) when ``r > 0``; the concave corner at the foot of each riser stays
sharp.

Outward normals (profile plane): treads ``(0, 1)``; risers ``(-1, 0)`` (horizontal, facing down the
stairs); nosing arcs radial; at a sharp convex edge (``r = 0``) the closest point is the edge and
the normal is the gradient of the distance field, the unit vector from the edge to the query
point; at a concave corner approached from inside the solid, the unit vector from the query point
to the corner. A query point on a sharp edge or concave corner itself (within
``EDGE_NORMAL_TOL_M``) gets the bisector ``(-1, 1) / sqrt(2)``.

The exact 2-D closest-point geometry lives in :mod:`legforce.terrain.stair_profile`
(:class:`StairProfile`, usable on its own by planar mechanisms). The stair is extruded across
the climbing direction, infinitely by default, or over
``|w| <= width / 2`` (``w`` across, to the left of the climbing direction), in which case the
floor ``z = 0`` continues beside the block and the block has vertical side walls.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np

from legforce.core import validation
from legforce.core.constants import EDGE_NORMAL_TOL_M
from legforce.core.description import real
from legforce.core.errors import DescriptionError
from legforce.core.limits import STAIRS_MAX_STEPS, TERRAIN_EXTENT_MAX_M
from legforce.terrain.spec import Angle, Coordinate, PositiveLength, TerrainSpecBase, Vec3
from legforce.terrain.stair_profile import ProfileQuery, StairProfile
from legforce.terrain.surface import Surface, SurfaceQuery, graph_projection

__all__ = ["ProfileQuery", "Spec", "StairProfile", "Stairs", "build"]


class Spec(TerrainSpecBase):
    """Keys of a ``stairs`` terrain file."""

    kind: Literal["stairs"]
    riser_height: PositiveLength = validation.Field(description="riser [m]")
    tread_length: PositiveLength = validation.Field(description="tread [m]")
    steps: Annotated[int, validation.Field(strict=True, ge=1, le=STAIRS_MAX_STEPS)] = (
        validation.Field(
            description=f"number of risers (1 to {STAIRS_MAX_STEPS}: every query tests every step)"
        )
    )
    start: Coordinate = validation.Field(
        0.0, description="distance of the first riser from origin [m]"
    )
    nosing_radius: real(ge=0, le=TERRAIN_EXTENT_MAX_M) = validation.Field(
        0.0, description="radius of the rounded edges, 0 = sharp [m]"
    )
    uphill_azimuth_deg: Angle = validation.Field(
        0.0, description="climbing direction, from +x towards +y [deg]"
    )
    origin: Vec3 = validation.Field((0.0, 0.0, 0.0), description="a point of the lower floor [m]")
    width: PositiveLength | None = validation.Field(
        None, description="extent across the climbing direction [m]; none = infinite"
    )

    @validation.model_validator(mode="after")
    def _nosing_fits(self) -> Spec:
        limit = min(self.riser_height, self.tread_length)
        if self.nosing_radius >= limit:
            raise ValueError(
                f"nosing_radius {self.nosing_radius:g} m must be smaller than "
                f"min(riser_height, tread_length) = {limit:g} m"
            )
        return self


@dataclass(frozen=True, kw_only=True)
class Stairs(Surface):
    """Straight stairs extruded across the climbing direction.

    Attributes
    ----------
    profile
        The 2-D profile (riser, tread, steps, start, nosing radius).
    origin
        (3,) world point of the lower floor from which ``s`` and ``z`` are measured [m].
    along_unit
        (3,) horizontal unit vector of the climbing direction (``s`` axis), world.
    width_m
        Extent across [m] (``inf``: infinite), centred on ``origin``.
    """

    profile: StairProfile
    origin: np.ndarray
    along_unit: np.ndarray
    width_m: float = np.inf
    across_unit: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        u = self.along_unit
        object.__setattr__(self, "across_unit", np.array([-u[1], u[0], 0.0]))

    # -- frames ----------------------------------------------------------------------------------
    def to_profile(self, point_world: np.ndarray) -> tuple[float, float, float]:
        """``(s, w, z)`` profile coordinates [m] of a (3,) world point (w across, to the left)."""
        d = np.asarray(point_world, dtype=float) - self.origin
        return float(d.dot(self.along_unit)), float(d.dot(self.across_unit)), float(d[2])

    def to_world(self, s: float, w: float, z: float) -> np.ndarray:
        """(3,) world point of profile coordinates ``(s, w, z)`` [m]."""
        return self.origin + s * self.along_unit + w * self.across_unit + np.array([0, 0, z])

    def normal_to_world(self, normal_sz: np.ndarray, n_w: float = 0.0) -> np.ndarray:
        """(3,) world vector of a profile-plane vector ``(n_s, n_z)`` plus an across part."""
        return (
            normal_sz[0] * self.along_unit + n_w * self.across_unit + np.array([0, 0, normal_sz[1]])
        )

    # -- 2-D API for planar mechanisms -------------------------------------------------------
    def profile_query_2d(self, s: float, z: float) -> ProfileQuery:
        """Closest point in the (s, z) plane (``s`` along the climbing direction, ``z`` up from
        ``origin``, both [m]); see :meth:`StairProfile.query_2d`."""
        return self.profile.query_2d(s, z)

    def profile_segments(self) -> list[tuple[str, int, np.ndarray, np.ndarray, np.ndarray]]:
        """Flat faces of the profile in (s, z); see :meth:`StairProfile.profile_segments`."""
        return self.profile.profile_segments()

    # -- Surface protocol ---------------------------------------------------------------------
    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        s, w, z = self.to_profile(point_world)
        if np.isinf(self.width_m):
            q = self.profile.query_2d(s, z)
            return SurfaceQuery(
                self.to_world(q.point[0], w, q.point[1]),
                self.normal_to_world(q.normal),
                q.signed_distance,
            )
        return self._query_finite(s, w, z)

    def height(self, x: float, y: float) -> float:
        """Top of the surface above ``(x, y)`` [m]; see :meth:`StairProfile.surface_height`.

        Beside a finite-width stair this is the floor height.
        """
        s, w, _ = self.to_profile(np.array([x, y, self.origin[2]]))
        if abs(w) > 0.5 * self.width_m:
            return float(self.origin[2])
        return float(self.origin[2] + self.profile.surface_height(s))

    def tread_height(self, x: float, y: float) -> float:
        """Step-function height [m] above ``(x, y)``: the tread's, ignoring the nosing rounding.

        At a riser ``x`` this is the upper tread. Equal to :meth:`height` except within
        ``nosing_radius`` ahead of a riser, where :meth:`height` follows the arc.
        """
        s, w, _ = self.to_profile(np.array([x, y, self.origin[2]]))
        if abs(w) > 0.5 * self.width_m:
            return float(self.origin[2])
        return float(self.origin[2] + self.profile.tread_height(s))

    def project_vertical(self, point_world, max_travel_m: float = 50.0) -> np.ndarray:
        """Point where the vertical line through ``point_world`` meets the top of the surface.

        A point on a riser (the vertical line runs along it) is returned unchanged.
        """
        p = np.asarray(point_world, dtype=float)
        if abs(self.signed_distance(p)) <= EDGE_NORMAL_TOL_M:
            return p.copy()
        return graph_projection(self, p, max_travel_m)

    # -- finite width -------------------------------------------------------------------------
    def _finite_candidates(
        self, s: float, w: float, z: float
    ) -> list[tuple[np.ndarray, np.ndarray | None]]:
        """Closest points ``(s, w, z)`` on each piece of a finite-width stair's boundary.

        Each candidate carries its face normal in ``(s, w, z)``, or ``None`` on an edge. The
        pieces: the floor outside the block's footprint, the stair faces within the width and
        the two side walls.
        """
        start, half = self.profile.start_m, 0.5 * self.width_m
        side = 1.0 if w >= 0.0 else -1.0
        candidates: list[tuple[np.ndarray, np.ndarray | None]] = []
        if not (s > start and abs(w) < half):  # floor beside and in front of the block
            candidates.append((np.array([s, w, 0.0]), np.array([0.0, 0.0, 1.0])))
        else:  # under the block: the nearest edge of its footprint
            candidates.append((np.array([start, w, 0.0]), None))
            candidates.append((np.array([s, side * half, 0.0]), None))
        q_block = self.profile.query_2d(s, z, include_floor=False)
        face = abs(w) <= half and q_block.feature != "end"
        candidates.append(
            (
                np.array([q_block.point[0], min(max(w, -half), half), q_block.point[1]]),
                np.array([q_block.normal[0], 0.0, q_block.normal[1]]) if face else None,
            )
        )
        in_block_2d = z >= 0.0 and s >= start and self.profile.signed_distance_2d(s, z) <= 0.0
        if in_block_2d:  # the nearer side wall
            candidates.append((np.array([s, side * half, z]), np.array([0.0, side, 0.0])))
        else:  # the wall's boundary: its bottom edge or the stair profile
            candidates.append((np.array([max(s, start), side * half, 0.0]), None))
            candidates.append((np.array([q_block.point[0], side * half, q_block.point[1]]), None))
        return candidates

    def _query_finite(self, s: float, w: float, z: float) -> SurfaceQuery:
        """Closest point on floor, stair faces and side walls of a block of width ``width_m``.

        The nearest candidate wins (a face on an exact tie). On a face the normal is the face's
        and the sign that of ``(p - c) . n``; on an edge the normal is the distance gradient and
        the sign comes from an inside test; on the edge itself, the normalised sum of the tied
        faces' normals.
        """
        inside = z < 0.0 or (
            abs(w) <= 0.5 * self.width_m and self.profile.signed_distance_2d(s, z) < 0.0
        )
        sign = -1.0 if inside else 1.0
        candidates = self._finite_candidates(s, w, z)
        p_swz = np.array([s, w, z])
        dists = [float(np.linalg.norm(p_swz - c)) for c, _ in candidates]
        best = min(range(len(candidates)), key=lambda i: (dists[i], candidates[i][1] is None))
        c_swz, n_face = candidates[best]
        if n_face is not None:
            n_swz = n_face
            dot = float((p_swz - c_swz).dot(n_face))
            sign = 1.0 if dot > 0.0 else (-1.0 if dot < 0.0 else sign)
        elif dists[best] > EDGE_NORMAL_TOL_M:
            n_swz = sign * (p_swz - c_swz) / dists[best]
        else:
            tied = [
                n
                for (_, n), d in zip(candidates, dists, strict=True)
                if n is not None and d <= EDGE_NORMAL_TOL_M
            ]
            n_swz = np.sum(tied, axis=0) if tied else np.array([0.0, np.sign(w) or 1.0, 1.0])
        normal = self.normal_to_world(np.array([n_swz[0], n_swz[2]]), n_swz[1])
        return SurfaceQuery(
            self.to_world(*c_swz), normal / np.linalg.norm(normal), sign * dists[best]
        )


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> Stairs:
    """Build a :class:`Stairs` from a validated ``stairs`` spec."""
    del source_dir
    if spec.width is not None and not np.isfinite(spec.width):
        raise DescriptionError(source, "width", "must be finite (leave it out for infinite)")
    a = np.radians(spec.uphill_azimuth_deg)
    profile = StairProfile(
        riser_height_m=spec.riser_height,
        tread_length_m=spec.tread_length,
        steps=spec.steps,
        start_m=spec.start,
        nosing_radius_m=spec.nosing_radius,
    )
    return Stairs(
        **spec.common(default_name),
        profile=profile,
        origin=np.asarray(spec.origin, dtype=float),
        along_unit=np.array([np.cos(a), np.sin(a), 0.0]),
        width_m=np.inf if spec.width is None else float(spec.width),
    )
