"""Terrain surfaces behind one protocol (closest point, signed distance, normal, frame, mu)."""

from legforce.terrain.load import KINDS, load_terrain, terrain_from_dict
from legforce.terrain.surface import (
    ContactFrame,
    FrictionMap,
    FrictionRegion,
    Surface,
    SurfaceQuery,
    tangent_frame,
)

__all__ = [
    "KINDS",
    "ContactFrame",
    "FrictionMap",
    "FrictionRegion",
    "Surface",
    "SurfaceQuery",
    "load_terrain",
    "tangent_frame",
    "terrain_from_dict",
]
