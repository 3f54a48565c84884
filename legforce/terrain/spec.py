"""Keys shared by every terrain description (the kind-specific keys live in each kind's module)."""

from __future__ import annotations

from typing import Annotated

import numpy as np
import pydantic

from legforce.constants import GRAVITY_WORLD
from legforce.description import Strict
from legforce.terrain.surface import FrictionMap, FrictionRegion

__all__ = ["FrictionRegionSpec", "TerrainSpecBase", "Vec3"]

PositiveFloat = Annotated[float, pydantic.Field(gt=0, allow_inf_nan=False)]
Vec3 = tuple[float, float, float]
Range = tuple[float, float]


class FrictionRegionSpec(Strict):
    """A box of the world (bounds left out are unbounded) with its own friction coefficient."""

    mu: PositiveFloat = pydantic.Field(description="Coulomb friction coefficient in the region [-]")
    x: Range | None = pydantic.Field(None, description="[min, max] x bounds [m]")
    y: Range | None = pydantic.Field(None, description="[min, max] y bounds [m]")
    z: Range | None = pydantic.Field(None, description="[min, max] z bounds [m]")


class TerrainSpecBase(Strict):
    """Keys every terrain file may have."""

    kind: str = pydantic.Field(description="terrain kind")
    name: str | None = pydantic.Field(None, description="name (defaults to the file stem)")
    description: str = pydantic.Field("", description="free text")
    provenance: str = pydantic.Field("", description="where the numbers come from")
    mu: PositiveFloat = pydantic.Field(0.6, description="Coulomb friction coefficient [-]")
    friction_regions: list[FrictionRegionSpec] = pydantic.Field(
        default_factory=list, description="regions with their own mu; the first match wins"
    )
    gravity: Vec3 = pydantic.Field(
        tuple(GRAVITY_WORLD.tolist()), description="gravity vector in world coordinates [m/s^2]"
    )

    @pydantic.field_validator("gravity")
    @classmethod
    def _gravity_not_zero(cls, value: Vec3) -> Vec3:
        if float(np.linalg.norm(value)) == 0.0:
            raise ValueError("gravity must not be the zero vector")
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
