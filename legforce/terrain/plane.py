"""Plane terrain of any orientation: n . (p - p0) = 0."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from legforce.core import validation
from legforce.core.description import real
from legforce.core.errors import DescriptionError, TerrainInputError
from legforce.terrain.spec import Angle, TerrainSpecBase, Vec3
from legforce.terrain.surface import Surface, SurfaceQuery

__all__ = ["Plane", "Spec", "build"]


class Spec(TerrainSpecBase):
    """A plane through ``point``, oriented by ``normal`` or by ``slope_deg`` and its azimuth."""

    kind: Literal["plane"]
    point: Vec3 = validation.Field((0.0, 0.0, 0.0), description="a point of the plane [m]")
    normal: Vec3 | None = validation.Field(None, description="outward normal (any length)")
    slope_deg: real(ge=0.0, lt=90.0) | None = validation.Field(
        None, description="inclination from horizontal [deg]"
    )
    uphill_azimuth_deg: Angle = validation.Field(
        0.0, description="direction of steepest ascent, from +x towards +y [deg]"
    )


@dataclass(frozen=True, kw_only=True)
class Plane(Surface):
    """Plane ``normal . (p - point) = 0`` with the air on the side the normal points to."""

    point: np.ndarray
    unit_normal: np.ndarray

    def _query(self, point_world: np.ndarray) -> SurfaceQuery:
        d = float(self.unit_normal.dot(point_world - self.point))
        return SurfaceQuery(point_world - d * self.unit_normal, self.unit_normal.copy(), d)

    def query_many(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closed form of :meth:`_query` for (m, 3) points."""
        points = np.asarray(points_world, dtype=float)
        if points.size and not np.all(np.isfinite(points)):
            return super().query_many(points)  # the per-point check names the bad point
        d = (points - self.point) @ self.unit_normal
        normals = np.broadcast_to(self.unit_normal, points.shape).copy()
        return points - d[:, None] * self.unit_normal, normals, d

    def _vertical_function(self):
        return lambda p: float(self.unit_normal.dot(p - self.point))

    def height(self, x: float, y: float) -> float:
        n, p0 = self.unit_normal, self.point
        if abs(n[2]) < 1e-12:
            raise TerrainInputError(f"terrain {self.name}: a vertical plane has no height z(x, y)")
        return float(p0[2] - (n[0] * (x - p0[0]) + n[1] * (y - p0[1])) / n[2])


def normal_from_slope(slope_deg: float, uphill_azimuth_deg: float) -> np.ndarray:
    """Outward unit normal of a plane rising at ``slope_deg`` towards ``uphill_azimuth_deg``."""
    s, a = np.radians(slope_deg), np.radians(uphill_azimuth_deg)
    return np.array([-np.sin(s) * np.cos(a), -np.sin(s) * np.sin(a), np.cos(s)])


def build(spec: Spec, source_dir: Path, default_name: str, source: str) -> Plane:
    if spec.normal is not None and spec.slope_deg is not None:
        raise DescriptionError(source, "normal", "give either normal or slope_deg, not both")
    if spec.normal is not None:
        n = np.asarray(spec.normal, dtype=float)
        if np.linalg.norm(n) == 0.0:
            raise DescriptionError(source, "normal", "must not be the zero vector")
    else:
        n = normal_from_slope(spec.slope_deg or 0.0, spec.uphill_azimuth_deg)
    return Plane(
        **spec.common(default_name),
        point=np.asarray(spec.point, dtype=float),
        unit_normal=n / np.linalg.norm(n),
    )
