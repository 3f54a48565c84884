"""Keys shared by every terrain description (the kind-specific keys live in each kind's module)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np

from legforce.core import validation
from legforce.core.constants import GRAVITY_WORLD
from legforce.core.description import Angle, Mu, Name, Strict, real
from legforce.core.errors import DescriptionError
from legforce.core.limits import (
    GRAVITY_MAX_MPS2,
    GRAVITY_MIN_MPS2,
    TERRAIN_EXTENT_MAX_M,
)
from legforce.terrain.surface import FrictionMap, FrictionRegion

__all__ = [
    "Angle",
    "Coordinate",
    "FrictionRegionSpec",
    "Interval",
    "Mu",
    "PositiveLength",
    "TerrainSpecBase",
    "Vec3",
    "check_data_file",
    "check_extent",
]

# Every number of a terrain description: finite, within the ranges of legforce.core.limits (README,
# "Descriptions"); ints are accepted for floats, booleans and strings are not.
#: A world coordinate or offset [m].
Coordinate = real(ge=-TERRAIN_EXTENT_MAX_M, le=TERRAIN_EXTENT_MAX_M)
#: A positive length [m].
PositiveLength = real(gt=0, le=TERRAIN_EXTENT_MAX_M)
Vec3 = tuple[Coordinate, Coordinate, Coordinate]
_GravityComponent = real(ge=-GRAVITY_MAX_MPS2, le=GRAVITY_MAX_MPS2)


def check_extent(values: np.ndarray, source: str, key: str, reached: str) -> None:
    """Check that the coordinates a data file gives (scaled, translated) stay within the
    terrain extent ``TERRAIN_EXTENT_MAX_M`` (legforce.core.limits).

    Parameters
    ----------
    values
        The coordinates [m], any shape.
    source, key
        The description and the key the error names.
    reached
        What reaches the largest ``|value|``, the message's start (``height map F times z_scale
        reaches |z|``).

    Raises
    ------
    DescriptionError
        Some ``|value|`` exceeds ``TERRAIN_EXTENT_MAX_M``.
    """
    highest = float(np.abs(values).max())
    if highest > TERRAIN_EXTENT_MAX_M:
        raise DescriptionError(
            source,
            key,
            f"{reached} = {highest:.6g} m; at most {TERRAIN_EXTENT_MAX_M:g} m expected",
        )


def check_data_file(path: Path, source: str, what: str, max_bytes: int) -> None:
    """Check the data file a description names (key ``file``) before it is read.

    Parameters
    ----------
    path
        The file (resolved against the description's folder).
    source
        The description, as its errors name it.
    what
        The file's role in the not-found message (``height map file``, ``mesh file``).
    max_bytes
        The largest accepted size [bytes].

    Raises
    ------
    DescriptionError
        (key ``file``) the file is missing or larger than ``max_bytes``.
    """
    if not path.is_file():
        raise DescriptionError(source, "file", f"{what} {path} not found")
    size = path.stat().st_size
    if size > max_bytes:
        raise DescriptionError(
            source, "file", f"{path.name}: {size} bytes; at most {max_bytes} expected"
        )


def _check_interval(value: tuple[float, float]) -> tuple[float, float]:
    low, high = value
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"the bounds must be finite, got [{low}, {high}]")
    if not low < high:
        raise ValueError(f"expected [min, max] with min < max, got [{low}, {high}]")
    return value


#: ``[min, max]`` with finite bounds within the terrain extent and ``min < max``.
Interval = Annotated[tuple[Coordinate, Coordinate], validation.AfterValidator(_check_interval)]


class FrictionRegionSpec(Strict):
    """A box of the world (bounds left out are unbounded) with its own friction coefficient."""

    mu: Mu = validation.Field(description="Coulomb friction coefficient in the region [-]")
    x: Interval | None = validation.Field(None, description="[min, max] x bounds [m]")
    y: Interval | None = validation.Field(None, description="[min, max] y bounds [m]")
    z: Interval | None = validation.Field(None, description="[min, max] z bounds [m]")


class TerrainSpecBase(Strict):
    """Keys every terrain file may have."""

    kind: str = validation.Field(description="terrain kind")
    name: Name | None = validation.Field(None, description="name (defaults to the file stem)")
    description: str = validation.Field("", description="free text")
    provenance: str = validation.Field("", description="where the numbers come from")
    mu: Mu = validation.Field(0.6, description="Coulomb friction coefficient [-]")
    friction_regions: list[FrictionRegionSpec] = validation.Field(
        default_factory=list, description="regions with their own mu; the first match wins"
    )
    gravity: tuple[_GravityComponent, _GravityComponent, _GravityComponent] = validation.Field(
        tuple(GRAVITY_WORLD.tolist()), description="gravity vector in world coordinates [m/s^2]"
    )

    @validation.field_validator("gravity")
    @classmethod
    def _gravity_magnitude(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        magnitude = math.hypot(*value)  # no underflow of the squares
        if magnitude == 0.0:
            raise ValueError("gravity must not be the zero vector")
        if not GRAVITY_MIN_MPS2 <= magnitude <= GRAVITY_MAX_MPS2:
            raise ValueError(
                f"gravity has magnitude {magnitude:.6g} m/s^2; expected "
                f"{GRAVITY_MIN_MPS2:g} to {GRAVITY_MAX_MPS2:g} m/s^2"
            )
        return value

    def friction_map(self) -> FrictionMap:
        regions = tuple(FrictionRegion(mu=r.mu, x=r.x, y=r.y, z=r.z) for r in self.friction_regions)
        return FrictionMap(default=self.mu, regions=regions)

    def common(self, default_name: str) -> dict[str, object]:
        """Keyword arguments of :class:`~legforce.terrain.surface.Surface` shared by every kind."""
        return {
            "name": self.name or default_name,
            "friction": self.friction_map(),
            "gravity": np.asarray(self.gravity, dtype=float),
        }
