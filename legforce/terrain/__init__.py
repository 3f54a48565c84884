"""Terrain surfaces behind one protocol (closest point, signed distance, normal, frame, mu)."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "KINDS": "legforce.terrain.load",
    "ContactFrame": "legforce.terrain.surface",
    "FrictionMap": "legforce.terrain.surface",
    "FrictionRegion": "legforce.terrain.surface",
    "Surface": "legforce.terrain.surface",
    "SurfaceQuery": "legforce.terrain.surface",
    "load_terrain": "legforce.terrain.load",
    "tangent_frame": "legforce.terrain.surface",
    "terrain_from_dict": "legforce.terrain.load",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
