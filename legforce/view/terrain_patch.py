"""A triangulated patch of a terrain, for the 3-D view.

* A mesh terrain gives its own triangles (those with a vertex over the patch).
* Stairs are sampled on a grid aligned with the climbing direction, fine along it (the risers
  stand within :data:`STAIR_STEP_M` of vertical) and coarse across.
* A parametric patch is sampled on a grid of its parameters ``(u, v)``: every vertex is
  ``r(u, v)``, on the surface by construction.
* A plane is two triangles.
* Any other terrain is sampled on an x-y grid of its height ``z(x, y)`` (an implicit terrain,
  whose height is a root search per point, on a coarser grid of :data:`IMPLICIT_CELLS`); a
  point where the terrain has no height (outside a bowl's rim, say) leaves a hole.

The patch is for looking at, not for computing: contacts and forces always come from the
terrain itself.
"""

from __future__ import annotations

import numpy as np

from legforce.core.errors import LegforceError
from legforce.terrain.implicit import ImplicitSurface
from legforce.terrain.mesh import TriangleMesh
from legforce.terrain.parametric import ParametricSurface
from legforce.terrain.plane import Plane
from legforce.terrain.stairs import Stairs
from legforce.terrain.surface import Surface

__all__ = ["STAIR_STEP_M", "terrain_patch"]

#: Sample spacing along a stair's climbing direction [m].
STAIR_STEP_M = 0.002
#: Most grid nodes of a sampled patch.
MAX_NODES = 40_000
#: Grid cells along the longer side for an implicit terrain (1,600 root searches, about 1 s).
IMPLICIT_CELLS = 40
#: Grid cells along each parameter of a parametric patch (each vertex an expression
#: evaluation with its derivatives, about 0.1 ms).
PARAMETRIC_CELLS = 60


def terrain_patch(
    surface: Surface, lo_xy_m: np.ndarray, hi_xy_m: np.ndarray, cells: int = 110
) -> dict[str, object]:
    """The terrain over the rectangle ``lo_xy_m``..``hi_xy_m`` [m] as triangles.

    Returns
    -------
    dict
        ``positions`` (V, 3) world [m] and ``triangles`` (T, 3) vertex indices, counter-clockwise
        seen from the air.
    """
    lo, hi = np.asarray(lo_xy_m, dtype=float), np.asarray(hi_xy_m, dtype=float)
    if isinstance(surface, TriangleMesh):
        return _mesh_patch(surface, lo, hi)
    if isinstance(surface, Stairs):
        return _stairs_patch(surface, lo, hi)
    if isinstance(surface, ParametricSurface):
        return _parametric_patch(surface, lo, hi, cells)
    if isinstance(surface, Plane):
        cells = 1
    elif isinstance(surface, ImplicitSurface):
        cells = min(cells, IMPLICIT_CELLS)
    n = max(int(cells), 1)
    side = hi - lo
    nx = max(2, round(n * side[0] / side.max()) + 1)
    ny = max(2, round(n * side[1] / side.max()) + 1)
    nx, ny = min(nx, MAX_NODES // ny), ny
    xs, ys = np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    heights = np.array(
        [_height(surface, x, y) for x, y in zip(gx.ravel(), gy.ravel(), strict=True)]
    )
    positions = np.column_stack([gx.ravel(), gy.ravel(), heights])
    return _grid_triangles(positions, nx, ny)


def _height(surface: Surface, x: float, y: float) -> float:
    try:
        return float(surface.height(x, y))
    except (LegforceError, ValueError, ArithmeticError):
        return float("nan")


def _grid_triangles(positions: np.ndarray, n_u: int, n_v: int) -> dict[str, object]:
    """Two triangles per grid cell of ``positions`` ((n_u * n_v, 3), u-major), counter-
    clockwise seen from +z when (u, v) is right-handed; cells with a NaN corner are left out;
    unused vertices are dropped."""
    index = np.arange(n_u * n_v).reshape(n_u, n_v)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    triangles = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    finite = np.isfinite(positions[:, 2])
    triangles = triangles[finite[triangles].all(axis=1)]
    return _compact(positions, triangles)


def _compact(positions: np.ndarray, triangles: np.ndarray) -> dict[str, object]:
    used = np.unique(triangles)
    remap = np.full(len(positions), -1, dtype=int)
    remap[used] = np.arange(len(used))
    return {"positions": positions[used], "triangles": remap[triangles]}


def _mesh_patch(surface: TriangleMesh, lo: np.ndarray, hi: np.ndarray) -> dict[str, object]:
    xy = surface.vertices_m[:, :2]
    inside = np.all((xy >= lo) & (xy <= hi), axis=1)
    faces = surface.faces[inside[surface.faces].any(axis=1)]
    return _compact(surface.vertices_m, faces)


def _stairs_patch(surface: Stairs, lo: np.ndarray, hi: np.ndarray) -> dict[str, object]:
    corners = np.array([[x, y, surface.origin[2]] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    profile = np.array([surface.to_profile(c) for c in corners])
    s_lo, s_hi = profile[:, 0].min(), profile[:, 0].max()
    w_lo, w_hi = profile[:, 1].min(), profile[:, 1].max()
    if np.isfinite(surface.width_m):
        half = 0.5 * surface.width_m
        w_lo, w_hi = max(w_lo, -half), min(w_hi, half)
    s_count = int(min(np.ceil((s_hi - s_lo) / STAIR_STEP_M), MAX_NODES // 8)) + 1
    ss = np.linspace(s_lo, s_hi, s_count)
    ws = np.linspace(w_lo, w_hi, 8)
    zs = np.array([surface.origin[2] + surface.profile.surface_height(s) for s in ss])
    positions = np.array(
        [surface.to_world(s, w, z) for s, z in zip(ss, zs, strict=True) for w in ws]
    )
    # (s, w) is right-handed about +z (w points left of the climbing direction)
    return _grid_triangles(positions, len(ss), len(ws))


def _parametric_patch(
    surface: ParametricSurface, lo: np.ndarray, hi: np.ndarray, cells: int
) -> dict[str, object]:
    """The part of a parametric patch over the rectangle, sampled in ``(u, v)``: a coarse grid
    finds the parameter range whose points fall inside, a fine one covers it."""

    def points(us: np.ndarray, vs: np.ndarray) -> np.ndarray:
        return np.array([surface.evaluate(u, v)[0] for u in us for v in vs])

    cells = min(cells, PARAMETRIC_CELLS)
    coarse_u = np.linspace(*surface.u_range, 26)
    coarse_v = np.linspace(*surface.v_range, 26)
    cloud = points(coarse_u, coarse_v).reshape(len(coarse_u), len(coarse_v), 3)
    inside = np.all((cloud[..., :2] >= lo) & (cloud[..., :2] <= hi), axis=2)
    if not inside.any():
        return {"positions": np.zeros((0, 3)), "triangles": np.zeros((0, 3), dtype=int)}
    iu, iv = np.nonzero(inside)
    u0, u1 = coarse_u[max(iu.min() - 1, 0)], coarse_u[min(iu.max() + 1, len(coarse_u) - 1)]
    v0, v1 = coarse_v[max(iv.min() - 1, 0)], coarse_v[min(iv.max() + 1, len(coarse_v) - 1)]
    us, vs = np.linspace(u0, u1, cells + 1), np.linspace(v0, v1, cells + 1)
    patch = _grid_triangles(points(us, vs), len(us), len(vs))
    if surface.flip_normal:  # the air is on the side of -(r_u x r_v): turn the faces over
        patch["triangles"] = patch["triangles"][:, ::-1]
    return patch
